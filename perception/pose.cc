#include "perception/pose.h"

#include <cmath>
#include <sstream>

namespace engram::perception {
namespace {

// One sign for the double cover, so that equal rotations print equally.
Eigen::Quaterniond Canonical(Eigen::Quaterniond q) {
  q.normalize();
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();
  return q;
}

}  // namespace

Eigen::Isometry3d Pose::ToIsometry() const {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = orientation.normalized().toRotationMatrix();
  X.translation() = position;
  return X;
}

Pose Pose::FromIsometry(const Eigen::Isometry3d& X) {
  Pose pose;
  pose.position = X.translation();
  pose.orientation = Canonical(Eigen::Quaterniond(X.linear()));
  return pose;
}

Pose Compose(const Pose& X_AB, const Pose& X_BC) {
  Pose X_AC;
  X_AC.orientation = Canonical(X_AB.orientation * X_BC.orientation);
  X_AC.position = X_AB.position + X_AB.orientation * X_BC.position;
  return X_AC;
}

Pose Inverse(const Pose& X_AB) {
  Pose X_BA;
  X_BA.orientation = Canonical(X_AB.orientation.conjugate());
  X_BA.position = -(X_BA.orientation * X_AB.position);
  return X_BA;
}

std::array<double, 4> QuaternionXyzw(const Eigen::Quaterniond& q) {
  return {q.x(), q.y(), q.z(), q.w()};
}

StatusOr<Eigen::Quaterniond> QuaternionFromXyzw(
    const std::array<double, 4>& xyzw) {
  for (double v : xyzw) {
    if (!std::isfinite(v)) {
      return InvalidArgumentError(
          "quaternion (x, y, z, w) has a non-finite value");
    }
  }
  // Eigen's constructor takes w first.
  Eigen::Quaterniond q(xyzw[3], xyzw[0], xyzw[1], xyzw[2]);
  const double norm = q.norm();
  if (std::abs(norm - 1.0) > kUnitQuaternionTolerance) {
    std::ostringstream msg;
    msg << "quaternion (x, y, z, w) must be unit, its norm is " << norm;
    return InvalidArgumentError(msg.str());
  }
  return Canonical(q);
}

std::array<double, 7> PoseToArray(const Pose& pose) {
  return {pose.position.x(),    pose.position.y(),    pose.position.z(),
          pose.orientation.x(), pose.orientation.y(), pose.orientation.z(),
          pose.orientation.w()};
}

StatusOr<Pose> PoseFromArray(const std::vector<double>& values) {
  if (values.size() != 7) {
    return InvalidArgumentError(
        "a pose is 7 numbers x, y, z, qx, qy, qz, qw; got " +
        std::to_string(values.size()));
  }
  Pose pose;
  pose.position = Eigen::Vector3d(values[0], values[1], values[2]);
  if (!pose.position.allFinite()) {
    return InvalidArgumentError("pose position has a non-finite value");
  }
  ASSIGN_OR_RETURN(
      pose.orientation,
      QuaternionFromXyzw({values[3], values[4], values[5], values[6]}));
  return pose;
}

Status ValidatePose(const Pose& pose, const std::string& field) {
  if (!pose.position.allFinite()) {
    return InvalidArgumentError(field + ".position has a non-finite value");
  }
  auto q = QuaternionFromXyzw(QuaternionXyzw(pose.orientation));
  if (!q.ok()) return q.status().WithContext(field + ".orientation");
  return OkStatus();
}

double AngleBetween(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return a.normalized().angularDistance(b.normalized());
}

}  // namespace engram::perception
