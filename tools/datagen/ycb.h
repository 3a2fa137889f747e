// Loading the YCB object meshes (and any Wavefront OBJ) for the simulated
// camera.
//
// ../shared/data/meshes/ycb holds one folder per YCB object (YcbBanana, ...)
// with textured_simple_reoriented.obj where present and collision_vhacd.obj
// for all. Each becomes an ObjectModel of category ycb_<name> (ycb_banana),
// with stable poses and affordances from a table in ycb.cc (objects not in
// the table get "as_scanned" and "toppled" poses and affordance
// "unlabelled"). Thread-safe (no shared state).
#ifndef ENGRAM_TOOLS_DATAGEN_YCB_H_
#define ENGRAM_TOOLS_DATAGEN_YCB_H_

#include <string>
#include <vector>

#include "common/status.h"
#include "tools/datagen/household.h"
#include "tools/datagen/mesh.h"

namespace engram::datagen {

/// Reads the triangles of a Wavefront OBJ file (polygons are fanned;
/// materials and textures ignored). NotFound if the file cannot be read,
/// InvalidArgument (with the path) if it does not parse or has no faces.
StatusOr<TriangleMesh> LoadObjMesh(const std::string& path);

/// The OBJ file engram renders for one YCB object folder:
/// textured_simple_reoriented.obj if present, else collision_vhacd.obj.
/// NotFound if neither exists.
StatusOr<std::string> YcbMeshFile(const std::string& object_dir);

/// Every Ycb* folder under `root` (sorted by name) as an ObjectModel, its
/// mesh re-centred so that the base of its bounds is at z = 0 in frame O.
/// NotFound if `root` is not a directory or holds no YCB object.
StatusOr<std::vector<ObjectModel>> LoadYcbModels(const std::string& root);

}  // namespace engram::datagen

#endif  // ENGRAM_TOOLS_DATAGEN_YCB_H_
