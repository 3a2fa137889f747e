// OrientedBox: a box with a pose, the shape summary of a detected object.
//
// Detection, tracking and grasping speak of an object's place and size by
// this box. The upright variant stands on the table: its z axis is the table
// normal and its x axis the direction of largest spread of the points seen
// from above, so a box turned about the normal turns with the object, and a
// toppled object gets a different box. Pure functions; thread-safe.
#ifndef ENGRAM_PERCEPTION_ORIENTED_BOX_H_
#define ENGRAM_PERCEPTION_ORIENTED_BOX_H_

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

#include "common/status.h"
#include "perception/point_cloud.h"

namespace engram::perception {

struct OrientedBox {
  /// X_SB: the pose of the box frame B in the frame S of the points it was
  /// computed from. The origin is the box centre; B's axes are the box's.
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  /// Side lengths along B's x, y and z, metres (x >= y for upright boxes).
  Eigen::Vector3d dimensions = Eigen::Vector3d::Zero();

  Eigen::Vector3d center() const { return pose.translation(); }
  double volume() const { return dimensions.prod(); }
};

/// The upright bounding box of the finite points of `points`: z = `up`
/// (normalised), x = the largest-variance direction of the points projected
/// onto the plane normal to `up`, its sign fixed by the third moment of the
/// points along it (as GOOD does), y = z cross x. The box is the tight
/// extent of the points in that frame. InvalidArgument when no finite point
/// is given or `up` is zero or not finite.
StatusOr<OrientedBox> ComputeUprightBox(const std::vector<Point>& points,
                                        const Eigen::Vector3d& up);

/// The same for the points of `cloud` at `indices`. @pre each index is a
/// valid index of `cloud`.
StatusOr<OrientedBox> ComputeUprightBox(const PointCloud& cloud,
                                        const std::vector<int>& indices,
                                        const Eigen::Vector3d& up);

/// A unit vector orthogonal to unit `n` (deterministic).
Eigen::Vector3d AnyOrthogonal(const Eigen::Vector3d& n);

}  // namespace engram::perception

#endif  // ENGRAM_PERCEPTION_ORIENTED_BOX_H_
