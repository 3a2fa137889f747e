// The named parts of an ObjectModel's mesh (a bottle's body, label and cap)
// and painting them from the category's palette.
//
// Parts follow whole triangles, so that naming and painting them never
// changes a vertex or a triangle: a view's points are the same with colour
// and without. Pure functions; thread-compatible.
#ifndef ENGRAM_TOOLS_DATAGEN_OBJECT_PARTS_H_
#define ENGRAM_TOOLS_DATAGEN_OBJECT_PARTS_H_

#include <Eigen/Core>
#include <cstddef>
#include <functional>
#include <string>

#include "common/random.h"
#include "tools/datagen/household.h"
#include "tools/datagen/mesh.h"

namespace engram::datagen {

/// Appends `mesh` to `model.mesh` as (a piece of) part `part`.
void AddPart(ObjectModel& model, const std::string& part,
             const TriangleMesh& mesh);

/// Moves the triangles [first, end) of `model.mesh` to part `part` (end is
/// clipped to the triangle count).
void MarkTriangles(ObjectModel& model, const std::string& part, size_t first,
                   size_t end);

/// Moves every triangle whose centroid c and unit normal n (by its winding,
/// outwards for the primitives of mesh.h) satisfy where(c, n) to part
/// `part`.
void MarkPart(ObjectModel& model, const std::string& part,
              const std::function<bool(const Eigen::Vector3d& c,
                                       const Eigen::Vector3d& n)>& where);

/// Draws the colour of every part of `model` from its category's palette
/// (DrawPartColours, from `rng` only) into model.colours and paints the
/// mesh's triangles with them; a triangle of a part the palette does not
/// name gets the base part's colour.
void PaintObject(ObjectModel& model, Rng& rng);

}  // namespace engram::datagen

#endif  // ENGRAM_TOOLS_DATAGEN_OBJECT_PARTS_H_
