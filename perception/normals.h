// Surface normals of a point cloud, consistently oriented.
//
// PCA over a radius neighbourhood (PCL's NormalEstimation) gives each normal
// an arbitrary sign; spin images (their beta axis) and the grasp memory's
// "surface faces the arm" test need a consistent one. engram orients every
// normal by a reference point: towards a given viewpoint (the sensor, as
// PCL does: every surface the sensor sees then faces it, the inside of a
// bowl included; what the grasp memory uses when it knows where the sensor
// was), or else away from the centroid of the cloud (outward on convex
// objects, but inward on the inside of a container). Pure functions:
// thread-safe.
#ifndef ENGRAM_PERCEPTION_NORMALS_H_
#define ENGRAM_PERCEPTION_NORMALS_H_

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "common/status.h"
#include "perception/point_cloud.h"

namespace engram::perception {

struct NormalParams {
  /// Neighbourhood radius of the PCA, metres (the paper's 0.03 m for grasp
  /// features).
  double radius = 0.03;
  /// When set, normals point towards this point (for example the sensor
  /// origin); when empty, away from the centroid of the cloud.
  std::optional<Eigen::Vector3d> viewpoint;
};

/// One unit normal per point of `cloud`, or NaN where fewer than three
/// neighbours lie within the radius (callers skip those points).
/// InvalidArgument if the cloud is empty, has non-finite points, or the
/// radius is not positive and finite.
StatusOr<std::vector<Eigen::Vector3d>> EstimateNormals(
    const PointCloud& cloud, const NormalParams& params = {});

/// As EstimateNormals, but only at `indices` (the whole cloud is still the
/// neighbourhood, and the centroid is still the whole cloud's): one normal
/// per point of `cloud`, NaN everywhere else. Far cheaper when few points
/// need one. InvalidArgument also for an index outside the cloud.
StatusOr<std::vector<Eigen::Vector3d>> EstimateNormalsAt(
    const PointCloud& cloud, const std::vector<int>& indices,
    const NormalParams& params = {});

}  // namespace engram::perception

#endif  // ENGRAM_PERCEPTION_NORMALS_H_
