#include "tools/grasp_bench/demonstration.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <map>

namespace engram::grasp_bench {
namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;
using perception::Pose;

constexpr double kPi = 3.14159265358979323846;

Vector3d Horizontal(const Vector2d& v) { return Vector3d(v.x(), v.y(), 0.0); }

Vector2d Rotated(const Vector2d& v, double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  return Vector2d(c * v.x() - s * v.y(), s * v.x() + c * v.y());
}

// The value below which `fraction` of `values` lie.
double Quantile(std::vector<double> values, double fraction) {
  const size_t k = static_cast<size_t>(std::clamp(fraction, 0.0, 1.0) *
                                       static_cast<double>(values.size() - 1));
  std::nth_element(values.begin(), values.begin() + static_cast<long>(k),
                   values.end());
  return values[k];
}

}  // namespace

Pose GripperPose(const Vector3d& p_WG, const Vector3d& approach,
                 const Vector3d& closing) {
  const Vector3d z = approach.normalized();
  Vector3d y = closing - closing.dot(z) * z;
  KS_CHECK(y.norm() > 1e-9) << "closing axis parallel to the approach";
  y.normalize();
  Eigen::Matrix3d R;
  R.col(0) = y.cross(z);
  R.col(1) = y;
  R.col(2) = z;
  Pose pose;
  pose.position = p_WG;
  pose.orientation = Eigen::Quaterniond(R).normalized();
  return pose;
}

std::vector<CandidateGrasp> CandidateGrasps(const perception::PointCloud& view,
                                            const GripperParams& gripper,
                                            const Vector3d& arm_base_W,
                                            const DemonstrationParams& params) {
  std::vector<CandidateGrasp> out;
  std::vector<Vector3d> points;
  for (const Vector3d& p : view.points) {
    if (p.allFinite()) points.push_back(p);
  }
  if (points.size() < 10) return out;

  // The view's footprint on the table: principal axes of the points
  // projected on it, and their extent.
  Vector2d mean = Vector2d::Zero();
  for (const Vector3d& p : points) mean += p.head<2>();
  mean /= static_cast<double>(points.size());
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  for (const Vector3d& p : points) {
    const Vector2d d = p.head<2>() - mean;
    cov += d * d.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> solver(cov);
  const Vector2d e1 = solver.eigenvectors().col(1).normalized();
  const Vector2d e2(-e1.y(), e1.x());
  double min1 = 1e9, max1 = -1e9, min2 = 1e9, max2 = -1e9;
  std::vector<double> heights;
  for (const Vector3d& p : points) {
    const Vector2d d = p.head<2>() - mean;
    min1 = std::min(min1, d.dot(e1));
    max1 = std::max(max1, d.dot(e1));
    min2 = std::min(min2, d.dot(e2));
    max2 = std::max(max2, d.dot(e2));
    heights.push_back(p.z());
  }
  const double length = max1 - min1;
  const double width = max2 - min2;
  const Vector2d centre =
      mean + 0.5 * (min1 + max1) * e1 + 0.5 * (min2 + max2) * e2;
  const double top = Quantile(heights, 0.98);
  const bool tall = top > 1.2 * std::max(length, width);

  const double lowest_top_tcp = gripper.tcp_to_tip + params.tip_clearance;
  const Vector3d down(0.0, 0.0, -1.0);

  std::vector<CandidateGrasp> top_grasps;
  {
    std::vector<double> offsets = {0.0};
    if (length > 0.06) {
      for (double f : {0.25, -0.25, 0.4, -0.4}) offsets.push_back(f * length);
    }
    std::vector<double> tcp_heights;
    for (double depth : {0.025, 0.045}) {
      const double z = std::max(top - depth, lowest_top_tcp);
      if (tcp_heights.empty() || std::abs(z - tcp_heights.back()) > 1e-3) {
        tcp_heights.push_back(z);
      }
    }
    const std::vector<Vector2d> closings = {e2, e1, Rotated(e2, 0.25 * kPi),
                                            Rotated(e2, -0.25 * kPi)};
    for (const Vector2d& closing : closings) {
      for (double offset : offsets) {
        for (double z : tcp_heights) {
          const Vector2d xy = centre + offset * e1;
          top_grasps.push_back({"top", GripperPose(Vector3d(xy.x(), xy.y(), z),
                                                   down, Horizontal(closing))});
        }
      }
    }
  }

  std::vector<CandidateGrasp> rim_grasps;
  {
    const double rim_band = 0.008;
    for (int k = 0; k < 8; ++k) {
      const Vector2d dir = Rotated(e1, k * 0.25 * kPi);
      const Vector3d* rim = nullptr;
      double reach = -1e9;
      for (const Vector3d& p : points) {
        if (p.z() < top - rim_band) continue;
        const double r = (p.head<2>() - centre).dot(dir);
        if (r > reach) {
          reach = r;
          rim = &p;
        }
      }
      if (rim == nullptr || reach < 0.015) continue;
      const Vector2d xy = centre + (reach - 0.003) * dir;
      const double z = std::max(top - 0.02, lowest_top_tcp);
      rim_grasps.push_back({"rim", GripperPose(Vector3d(xy.x(), xy.y(), z),
                                               down, Horizontal(dir))});
    }
  }

  std::vector<CandidateGrasp> side_grasps;
  {
    Vector2d toward = centre - arm_base_W.head<2>();
    if (toward.norm() < 1e-6) toward = Vector2d::UnitX();
    toward.normalize();
    const double lowest_side_tcp =
        0.5 * gripper.finger_width + params.tip_clearance + 0.002;
    std::vector<double> tcp_heights;
    for (double f : {0.5, 0.3, 0.7}) {
      const double z = std::clamp(f * top, lowest_side_tcp,
                                  std::max(lowest_side_tcp, top - 0.01));
      bool seen = false;
      for (double h : tcp_heights) seen = seen || std::abs(h - z) < 1e-3;
      if (!seen) tcp_heights.push_back(z);
    }
    for (double angle : {0.0, 0.6, -0.6, 1.2, -1.2}) {
      const Vector2d a = Rotated(toward, angle);
      const Vector2d closing(-a.y(), a.x());
      for (double z : tcp_heights) {
        side_grasps.push_back(
            {"side", GripperPose(Vector3d(centre.x(), centre.y(), z),
                                 Horizontal(a), Horizontal(closing))});
      }
    }
  }

  auto append = [&](const std::vector<CandidateGrasp>& v) {
    out.insert(out.end(), v.begin(), v.end());
  };
  if (tall) {
    append(side_grasps);
    append(top_grasps);
    append(rim_grasps);
  } else {
    append(top_grasps);
    append(rim_grasps);
    append(side_grasps);
  }
  return out;
}

StatusOr<Demonstration> FindDemonstration(
    GraspSimulator& sim, const perception::PointCloud& view,
    const DemonstrationParams& params,
    const std::function<bool(const Pose&)>& accept) {
  const std::vector<CandidateGrasp> candidates = CandidateGrasps(
      view, sim.params().gripper, params.motion.arm_base_W, params);
  std::map<std::string, int> outcomes;
  int attempts = 0;
  int rejected = 0;
  for (const CandidateGrasp& c : candidates) {
    if (attempts >= params.max_attempts) break;
    if (accept && !accept(c.X_WG)) {
      ++rejected;
      continue;
    }
    ++attempts;
    ASSIGN_OR_RETURN(GraspExecution run,
                     sim.ExecuteGrasp(c.X_WG, params.motion));
    bool robust = run.outcome == GraspOutcome::kSuccess;
    const Vector3d y_G = c.X_WG.orientation * Vector3d::UnitY();
    for (size_t k = 0; robust && k < params.robustness_offsets.size(); ++k) {
      Pose shifted = c.X_WG;
      shifted.position += params.robustness_offsets[k] * y_G;
      ASSIGN_OR_RETURN(GraspExecution check,
                       sim.ExecuteGrasp(shifted, params.motion));
      robust = check.outcome == GraspOutcome::kSuccess;
      if (!robust) ++outcomes["not robust"];
    }
    if (robust) {
      Demonstration d;
      d.grasp = c;
      d.execution = std::move(run);
      d.attempts = attempts;
      return d;
    }
    if (run.outcome != GraspOutcome::kSuccess) {
      ++outcomes[std::string(GraspOutcomeName(run.outcome))];
    }
  }
  std::string counts;
  for (const auto& [name, n] : outcomes) {
    counts += (counts.empty() ? "" : ", ") + name + " " + std::to_string(n);
  }
  return NotFoundError("no successful grasp of " + sim.object().name +
                       " among " + std::to_string(candidates.size()) +
                       " candidates (" + std::to_string(attempts) +
                       " simulated: " + (counts.empty() ? "none" : counts) +
                       "; " + std::to_string(rejected) + " rejected)");
}

}  // namespace engram::grasp_bench
