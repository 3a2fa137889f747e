// The table plane: the supporting surface objects stand on.
//
// Organized clouds grow planar regions over the node grid (the idea of PCL's
// OrganizedMultiPlaneSegmentation); unorganized ones run RANSAC on the voxel
// nodes. The largest plane (or, when params.up is given, the largest one
// facing up) is refined by least squares on every node near it; its convex
// hull bounds where objects may be. Detection (perception/detection.h) finds
// the table first and clusters only what lies above it.
//
// Pure functions of their input; thread-safe.
#ifndef ENGRAM_PERCEPTION_TABLE_PLANE_H_
#define ENGRAM_PERCEPTION_TABLE_PLANE_H_

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstddef>
#include <vector>

#include "common/status.h"
#include "perception/detection_params.h"

namespace engram::perception {

/// The supporting plane: n . p + offset = 0, n of unit length.
struct TablePlane {
  /// The plane's normal in the cloud's frame, pointing up: away from the
  /// table, towards the side the sensor sees it from.
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  double offset = 0.0;
  /// X_ST: the table frame T in the cloud's frame S. Origin at the centroid
  /// of the table points (on the plane), z = normal.
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  /// The convex hull of the table points in T's xy plane, counter-clockwise.
  std::vector<Eigen::Vector2d> hull;
  /// Input points on the table (organized clouds: in the table's nodes).
  size_t inliers = 0;

  /// Signed height of `p` above the plane.
  double Height(const Eigen::Vector3d& p) const {
    return normal.dot(p) + offset;
  }
};

namespace detection {

struct NodeSet;

/// The table and which nodes are its surface.
struct TableFit {
  /// Its `inliers` is left 0: detection counts input points, not nodes.
  TablePlane table;
  /// One per node of the NodeSet: 1 for a node of the table surface.
  /// Organized: plane inliers connected to the seed region, so that a node
  /// near the plane but not connected to the table (a pot's bottom inside
  /// its walls) is not table. Unorganized: every plane inlier.
  std::vector<char> on_table;
};

/// Finds the table among `set`'s nodes (see the file comment).
/// Errors: NotFound ("no table: ...") when the largest plane has fewer than
/// min_table_nodes nodes, is degenerate, or after refinement no longer has
/// enough nodes or faces up.
/// @pre params valid (ValidateDetectionParams); `set` from ComputeNodes.
StatusOr<TableFit> FindTable(const NodeSet& set, const DetectionParams& params);

/// Distance from the plane within which a point at `range` metres is on
/// it: plane_distance, growing with the depth noise beyond 1 m.
double PlaneTolerance(const DetectionParams& params, double range);

/// The convex hull of `pts` (Andrew's monotone chain): counter-clockwise, no
/// repeated end point; fewer than 3 distinct points come back sorted.
std::vector<Eigen::Vector2d> ConvexHull(std::vector<Eigen::Vector2d> pts);

/// True if `q` is inside the counter-clockwise convex polygon `hull` grown
/// by `margin`; false for a hull of fewer than 3 points.
bool InsideHull(const std::vector<Eigen::Vector2d>& hull,
                const Eigen::Vector2d& q, double margin);

}  // namespace detection
}  // namespace engram::perception

#endif  // ENGRAM_PERCEPTION_TABLE_PLANE_H_
