#include "perception/oriented_box.h"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <limits>

namespace engram::perception {
namespace {

template <typename PointAt>
StatusOr<OrientedBox> UprightBoxOf(size_t count, PointAt point_at,
                                   const Eigen::Vector3d& up) {
  if (!up.allFinite() || up.norm() < 1e-12) {
    return InvalidArgumentError("up: must be a finite non-zero vector");
  }
  const Eigen::Vector3d z = up.normalized();
  const Eigen::Vector3d u = AnyOrthogonal(z);
  const Eigen::Vector3d v = z.cross(u);
  // 2-D covariance of the points in the plane (u, v).
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  size_t n = 0;
  for (size_t i = 0; i < count; ++i) {
    const Point& p = point_at(i);
    if (!IsFinite(p)) continue;
    sum += Eigen::Vector2d(p.dot(u), p.dot(v));
    ++n;
  }
  if (n == 0) return InvalidArgumentError("points: no finite point");
  const Eigen::Vector2d mean = sum / static_cast<double>(n);
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  for (size_t i = 0; i < count; ++i) {
    const Point& p = point_at(i);
    if (!IsFinite(p)) continue;
    const Eigen::Vector2d q = Eigen::Vector2d(p.dot(u), p.dot(v)) - mean;
    cov += q * q.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> solver(cov);
  Eigen::Vector2d major = solver.eigenvectors().col(1);
  // Third moment along the major axis fixes its sign, so the frame does not
  // depend on the eigen-solver.
  double third = 0.0;
  for (size_t i = 0; i < count; ++i) {
    const Point& p = point_at(i);
    if (!IsFinite(p)) continue;
    const double a = (Eigen::Vector2d(p.dot(u), p.dot(v)) - mean).dot(major);
    third += a * a * a;
  }
  if (third < 0.0) major = -major;
  Eigen::Vector3d x = (major.x() * u + major.y() * v).normalized();
  Eigen::Vector3d y = z.cross(x);
  Eigen::Matrix3d R;
  R.col(0) = x;
  R.col(1) = y;
  R.col(2) = z;
  Eigen::Vector3d lo =
      Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo;
  for (size_t i = 0; i < count; ++i) {
    const Point& p = point_at(i);
    if (!IsFinite(p)) continue;
    const Eigen::Vector3d q = R.transpose() * p;
    lo = lo.cwiseMin(q);
    hi = hi.cwiseMax(q);
  }
  OrientedBox box;
  box.pose.linear() = R;
  box.pose.translation() = R * (0.5 * (lo + hi));
  box.dimensions = hi - lo;
  return box;
}

}  // namespace

Eigen::Vector3d AnyOrthogonal(const Eigen::Vector3d& n) {
  // Cross with the axis least aligned with n: never degenerate.
  Eigen::Index axis = 0;
  n.cwiseAbs().minCoeff(&axis);
  return n.cross(Eigen::Vector3d::Unit(axis)).normalized();
}

StatusOr<OrientedBox> ComputeUprightBox(const std::vector<Point>& points,
                                        const Eigen::Vector3d& up) {
  return UprightBoxOf(
      points.size(), [&](size_t i) -> const Point& { return points[i]; }, up);
}

StatusOr<OrientedBox> ComputeUprightBox(const PointCloud& cloud,
                                        const std::vector<int>& indices,
                                        const Eigen::Vector3d& up) {
  return UprightBoxOf(
      indices.size(),
      [&](size_t i) -> const Point& {
        return cloud.points[static_cast<size_t>(indices[i])];
      },
      up);
}

}  // namespace engram::perception
