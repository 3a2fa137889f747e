// The household catalogue: parametric triangle meshes of everyday objects,
// each in the stable poses it can rest in on a table, with the grasp
// affordance of every pose.
//
// Why: every test and the evaluation need labelled data that any machine
// can make (docs/design.md section 10). Each
// category draws its instances from ranges of sizes and proportions (so
// that, for example, a mug and a cup, or a bowl and a plate, differ only in
// proportion), and each stable pose carries an affordance class, because a
// grasp depends on the pose (an upright bottle is grasped from the side, a
// toppled one from the top). docs/datagen.md lists every category, its
// ranges, poses and affordances. Each builder names the parts of its mesh
// (a bottle's body, label and cap) so that PaintObject can colour them; the
// geometry draws never depend on colour (PaintObject, object_parts.h).
// Object frame O: z up, the base on z = 0, handles (if any) towards +x.
// Pure functions of the Rng; thread-compatible.
#ifndef ENGRAM_TOOLS_DATAGEN_HOUSEHOLD_H_
#define ENGRAM_TOOLS_DATAGEN_HOUSEHOLD_H_

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <utility>
#include <vector>

#include "common/random.h"
#include "common/status.h"
#include "tools/datagen/colour_palette.h"
#include "tools/datagen/mesh.h"

namespace engram::datagen {

/// The grasp affordance classes of the generated data.
inline constexpr const char* kSideWrap = "side_wrap";    // around the body
inline constexpr const char* kHandle = "handle";         // by its handle
inline constexpr const char* kRimPinch = "rim_pinch";    // pinch the rim
inline constexpr const char* kTopAcross = "top_across";  // from above, across
                                                         // a lying long axis
inline constexpr const char* kFlatEdge = "flat_edge";    // a flat thing's edge
inline constexpr const char* kBoxTop = "box_top";        // an upright box from
                                                         // above
inline constexpr const char* kTopPinch = "top_pinch";    // a small round thing

/// A way the object rests on the table: R_TO rotates the object frame into
/// the table frame (before it is lowered onto the table, see RestingPose).
struct StablePose {
  std::string name;
  Eigen::Matrix3d R_TO = Eigen::Matrix3d::Identity();
  std::string affordance;
};

struct ObjectModel {
  std::string category;
  /// "parametric", or the mesh file it was loaded from.
  std::string source = "parametric";
  /// In the object frame O.
  TriangleMesh mesh;
  std::vector<StablePose> poses;
  /// The shape parameters drawn for this instance (metres), for the ground
  /// truth.
  std::vector<std::pair<std::string, double>> parameters;
  /// The part a grasp should go to (handle, rim, body), in frame O.
  Eigen::AlignedBox3d grasp_region_O;
  /// The mesh's named parts, for colouring: triangle t belongs to
  /// parts[triangle_part[t]]; a triangle past the end of triangle_part (all
  /// of them when parts is empty) to the base part of its palette. The
  /// names are those of the category's palette (colour_palette.h).
  std::vector<std::string> parts;
  std::vector<uint8_t> triangle_part;
  /// The colour drawn for each part of the palette, empty until PaintObject.
  std::vector<PartColour> colours;
};

/// The parametric categories, sorted by name (26 of them).
const std::vector<std::string>& HouseholdCategories();

/// Draws one instance of `category` from `rng`. NotFound for a category not
/// in HouseholdCategories().
StatusOr<ObjectModel> MakeHouseholdObject(const std::string& category,
                                          Rng& rng);

/// X_TO for `mesh_O` rotated by R_TO and lowered onto the table plane z = 0
/// of frame T, the centre of its bounds above the origin.
Eigen::Isometry3d RestingPose(const TriangleMesh& mesh_O,
                              const Eigen::Matrix3d& R_TO);

/// Rotation by `degrees` about the unit axis `axis`.
Eigen::Matrix3d AxisAngle(const Eigen::Vector3d& axis, double degrees);

}  // namespace engram::datagen

#endif  // ENGRAM_TOOLS_DATAGEN_HOUSEHOLD_H_
