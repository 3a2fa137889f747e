// BenchObject: one object of the grasp benchmark, as collision geometry.
//
// The grasp benchmark (docs/grasp_bench.md) reproduces the paper's 40-object
// pick-and-place experiment in MuJoCo. Each object is a rigid body made of
// convex collision parts: primitives (boxes, cylinders, spheres, capsules,
// ellipsoids) for the generated household shapes, and convex hulls for the
// YCB objects (their V-HACD decomposition, collision_vhacd.obj, one hull per
// OBJ object). The same parts are what the simulated depth camera sees, so
// the partial view sent to engram is exactly the simulated geometry.
//
// Each object also lists the orientations it is dropped in to find its
// stable poses on the table (upright, lying, ...): a pose name plus R_WO.
// Objects are expressed in their own frame O, z up in the first seed pose,
// base near z = 0. Plain value types; the functions are pure and
// thread-safe (LoadYcbObject reads files).
#ifndef ENGRAM_TOOLS_GRASP_BENCH_BENCH_OBJECT_H_
#define ENGRAM_TOOLS_GRASP_BENCH_BENCH_OBJECT_H_

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "common/status.h"

namespace engram::grasp_bench {

enum class PartShape {
  kBox,
  kCylinder,
  kSphere,
  kCapsule,
  kEllipsoid,
  /// The convex hull of `hull_vertices_O`.
  kConvexHull,
};

struct CollisionPart {
  PartShape shape = PartShape::kBox;
  /// MuJoCo's size convention: box half extents; cylinder and capsule
  /// (radius, half length along the part's z, unused); sphere (radius, -, -);
  /// ellipsoid (semi-axes). Unused for kConvexHull.
  Eigen::Vector3d size = Eigen::Vector3d::Zero();
  /// X_OP: the part's frame in the object frame (unused for kConvexHull).
  Eigen::Isometry3d X_OP = Eigen::Isometry3d::Identity();
  /// kConvexHull only: at least 4 non-coplanar vertices, in O.
  std::vector<Eigen::Vector3d> hull_vertices_O;
};

/// An orientation the object is dropped in; where it comes to rest is one
/// of its stable poses.
struct PoseSeed {
  /// "upright", "lying", ...: part of the taught affordance label.
  std::string name;
  /// R_WO at the moment of the drop.
  Eigen::Quaterniond R_WO = Eigen::Quaterniond::Identity();
};

struct BenchObject {
  /// 1..40, as the paper numbers its objects; 1 to 8 are the taught ones.
  int number = 0;
  std::string name;
  /// "generated" or "ycb".
  std::string source;
  std::vector<CollisionPart> parts;
  /// Kilograms; the parts' inertia is scaled to it.
  double mass = 0.1;
  /// At least one.
  std::vector<PoseSeed> pose_seeds;
};

/// OK, or InvalidArgument naming the first bad field ("parts[3].size", ...):
/// no parts, non-finite or non-positive sizes, a hull with fewer than 4
/// vertices, a non-positive mass, no pose seed, a non-unit seed rotation.
Status ValidateObject(const BenchObject& object);

/// The 24 generated household objects, numbered 1 to 24: mugs, cups,
/// bottles, cans, boxes, bowls, plates, a basket, a spoon, a knife, a
/// marker, toy pieces and fruit. Sizes and masses are those of real
/// household items. Deterministic.
std::vector<BenchObject> GeneratedObjects();

/// Loads one YCB object from `directory` (holding collision_vhacd.obj and
/// model.urdf, as in ../shared/data/meshes/ycb/<Name>/): one convex part
/// per OBJ object, scaled by the URDF's collision mesh scale, with the
/// URDF's mass. NotFound when a file is missing; InvalidArgument when the
/// OBJ has no usable part or the URDF no mass (the message names the file).
StatusOr<BenchObject> LoadYcbObject(const std::string& directory, int number);

/// The YCB objects the benchmark uses, in order (16 names).
const std::vector<std::string>& YcbObjectNames();

/// The 40 objects: GeneratedObjects() then the YCB objects of `ycb_root`
/// numbered 25 to 40. Errors of LoadYcbObject are returned.
StatusOr<std::vector<BenchObject>> BenchmarkObjects(
    const std::string& ycb_root);

/// Axis-aligned bounds of the object's parts in O (each part's bounding
/// box, so slightly loose for rotated primitives).
Eigen::AlignedBox3d PartBounds(const BenchObject& object);

}  // namespace engram::grasp_bench

#endif  // ENGRAM_TOOLS_GRASP_BENCH_BENCH_OBJECT_H_
