// The end-effector pose the grasp tests write by hand: where the gripper is,
// where it approaches along, and roughly where its x axis points. Shared so
// that the grasp memory suites build their demonstrations the same way.
// Pure; thread-safe.
#ifndef ENGRAM_TESTS_TESTING_GRIPPER_POSE_H_
#define ENGRAM_TESTS_TESTING_GRIPPER_POSE_H_

#include <Eigen/Geometry>

#include "perception/pose.h"

namespace engram::testing {

/// A pose X_WG at `position` whose approach axis (+z of G) is `approach`,
/// with G's x axis as close to `x_hint` as possible.
/// @pre approach is non-zero and not parallel to x_hint.
inline perception::Pose Gripper(const Eigen::Vector3d& position,
                                const Eigen::Vector3d& approach,
                                const Eigen::Vector3d& x_hint) {
  const Eigen::Vector3d z = approach.normalized();
  const Eigen::Vector3d x = (x_hint - x_hint.dot(z) * z).normalized();
  Eigen::Matrix3d R;
  R.col(0) = x;
  R.col(1) = z.cross(x);
  R.col(2) = z;
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = R;
  X.translation() = position;
  return perception::Pose::FromIsometry(X);
}

}  // namespace engram::testing

#endif  // ENGRAM_TESTS_TESTING_GRIPPER_POSE_H_
