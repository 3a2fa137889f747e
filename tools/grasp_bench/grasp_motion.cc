#include "tools/grasp_bench/grasp_motion.h"

#include <algorithm>
#include <cmath>
#include <iterator>

namespace engram::grasp_bench {
namespace {

constexpr double kPi = 3.14159265358979323846;

}  // namespace

Status ValidateMotion(const GraspMotion& m) {
  const double values[] = {
      m.pregrasp_distance, m.approach_time, m.close_time, m.lift_height,
      m.lift_time,         m.carry_time,    m.hold_time,  m.table_force_limit,
      m.blocked_distance,  m.arm_reach,     m.min_rise};
  const char* names[] = {
      "pregrasp_distance", "approach_time", "close_time", "lift_height",
      "lift_time",         "carry_time",    "hold_time",  "table_force_limit",
      "blocked_distance",  "arm_reach",     "min_rise"};
  for (size_t i = 0; i < std::size(values); ++i) {
    if (!std::isfinite(values[i]) || values[i] < 0.0) {
      return InvalidArgumentError(std::string("motion.") + names[i] +
                                  " must be finite and >= 0");
    }
  }
  if (!m.carry_W.allFinite() || !m.arm_base_W.allFinite() ||
      !std::isfinite(m.max_upward_approach)) {
    return InvalidArgumentError(
        "motion.carry_W, arm_base_W and max_upward_approach must be finite");
  }
  return OkStatus();
}

std::optional<std::string> UnreachableReason(const perception::Pose& X_WG,
                                             const GraspMotion& motion) {
  const Eigen::Vector3d approach =
      X_WG.orientation.normalized() * Eigen::Vector3d::UnitZ();
  const double upward = std::asin(std::clamp(approach.z(), -1.0, 1.0));
  if (upward > motion.max_upward_approach) {
    return "approach axis points " + std::to_string(upward * 180.0 / kPi) +
           " degrees upwards (from under the table)";
  }
  if ((X_WG.position - motion.arm_base_W).norm() > motion.arm_reach) {
    return std::string("out of the arm's reach");
  }
  return std::nullopt;
}

double SmoothStep(double s) {
  s = std::clamp(s, 0.0, 1.0);
  return s * s * (3.0 - 2.0 * s);
}

}  // namespace engram::grasp_bench
