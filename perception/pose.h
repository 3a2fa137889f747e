// Pose: engram's one convention for rigid transforms.
//
// A Pose named X_AB is frame B expressed in frame A (Drake's monogram
// notation): p_A = X_AB * p_B. Position in metres; orientation a unit
// quaternion. On the wire, in files and on the command line a quaternion is
// written in ROS order (x, y, z, w) and a pose as the seven numbers
// x, y, z, qx, qy, qz, qw; Eigen's own constructor takes (w, x, y, z), so
// code never builds a quaternion from loose numbers except through
// QuaternionFromXyzw. Plain value types and pure functions: thread-safe.
#ifndef ENGRAM_PERCEPTION_POSE_H_
#define ENGRAM_PERCEPTION_POSE_H_

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <string>
#include <vector>

#include "common/status.h"

namespace engram::perception {

/// X_AB: frame B in frame A.
struct Pose {
  /// p_AB: B's origin in A, metres.
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  /// R_AB as a unit quaternion.
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();

  Eigen::Isometry3d ToIsometry() const;
  /// @pre X.linear() is a rotation (orthonormal, det +1); the quaternion is
  /// normalised and its sign fixed so that w >= 0.
  static Pose FromIsometry(const Eigen::Isometry3d& X);
};

/// X_AC = X_AB * X_BC.
Pose Compose(const Pose& X_AB, const Pose& X_BC);
/// X_BA from X_AB.
Pose Inverse(const Pose& X_AB);

/// The quaternion in ROS order (x, y, z, w).
std::array<double, 4> QuaternionXyzw(const Eigen::Quaterniond& q);

/// Relative tolerance on |q| accepted as "unit" from outside; within it the
/// quaternion is normalised, beyond it the input is rejected.
inline constexpr double kUnitQuaternionTolerance = 1e-3;

/// A quaternion from ROS order (x, y, z, w), normalised. InvalidArgument if a
/// value is non-finite or if | |q| - 1 | > kUnitQuaternionTolerance (the
/// message gives the norm).
StatusOr<Eigen::Quaterniond> QuaternionFromXyzw(
    const std::array<double, 4>& xyzw);

/// The seven numbers x, y, z, qx, qy, qz, qw.
std::array<double, 7> PoseToArray(const Pose& pose);

/// A pose from x, y, z, qx, qy, qz, qw. InvalidArgument if there are not
/// exactly seven numbers, a value is non-finite or the quaternion is not
/// unit (see QuaternionFromXyzw).
StatusOr<Pose> PoseFromArray(const std::vector<double>& values);

/// OK if the position is finite and the orientation is a finite unit
/// quaternion (within kUnitQuaternionTolerance); InvalidArgument otherwise,
/// naming `field` in the message.
Status ValidatePose(const Pose& pose, const std::string& field = "pose");

/// The angle of the rotation that takes a to b, radians in [0, pi].
double AngleBetween(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b);

}  // namespace engram::perception

#endif  // ENGRAM_PERCEPTION_POSE_H_
