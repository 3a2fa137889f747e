// RayCaster: closest-hit ray queries against triangle meshes (Embree 3).
//
// The simulated depth camera's only geometric primitive. Meshes are added
// with a caller-chosen id, the scene is committed once, then any number of
// rays may be cast. Embree runs with one thread so that the BVH, and hence
// every hit, is identical from run to run (the dataset must be the same byte
// for byte for a seed). Not copyable; Cast is const and safe to call from
// several threads after Commit, AddMesh is not.
#ifndef ENGRAM_TOOLS_DATAGEN_RAY_CASTER_H_
#define ENGRAM_TOOLS_DATAGEN_RAY_CASTER_H_

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <optional>

#include "common/status.h"
#include "tools/datagen/mesh.h"

namespace engram::datagen {

struct RayHit {
  /// Ray parameter of the hit: distance in units of the direction's length.
  double t = 0;
  /// The id the hit mesh was added with.
  uint32_t mesh_id = 0;
  /// Unit geometric normal of the hit triangle (either side).
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  /// The hit triangle (an index into the mesh's triangles) and the
  /// barycentric coordinates of the hit in it: the point is
  /// (1 - u - v) a + u b + v c for the triangle's corners a, b, c.
  uint32_t triangle = 0;
  double u = 0;
  double v = 0;
  /// The hit triangle's surface colour (TriangleColour of its mesh).
  perception::Rgb colour = kUnpaintedColour;
};

class RayCaster {
 public:
  /// Creates an empty scene. Internal error if Embree cannot start.
  static StatusOr<std::unique_ptr<RayCaster>> Create();
  ~RayCaster();
  RayCaster(const RayCaster&) = delete;
  RayCaster& operator=(const RayCaster&) = delete;

  /// Adds `mesh` (vertices in the scene's frame, and its triangle colours)
  /// under `mesh_id`. InvalidArgument for an empty mesh, an index out of
  /// range, a non-finite vertex or a colour count other than 0 or the
  /// triangle count; FailedPrecondition after Commit.
  Status AddMesh(const TriangleMesh& mesh, uint32_t mesh_id);

  /// Builds the acceleration structure. Internal error if Embree fails.
  Status Commit();

  /// The closest hit of the ray origin + t * direction, t in (t_min, t_max),
  /// or nothing. @pre Commit() succeeded.
  std::optional<RayHit> Cast(const Eigen::Vector3d& origin,
                             const Eigen::Vector3d& direction,
                             double t_min = 0.0, double t_max = 1e30) const;

 private:
  struct Impl;
  explicit RayCaster(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace engram::datagen

#endif  // ENGRAM_TOOLS_DATAGEN_RAY_CASTER_H_
