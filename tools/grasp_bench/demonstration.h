// Demonstrations: the grasps a teacher would show by moving the arm.
//
// In the paper a person teaches a grasp kinesthetically: they move the
// robot's gripper to a pose that grasps the object, and the robot stores it
// (teach-grasp). The benchmark stands in for the person with a search in
// the simulator: candidate end-effector poses around the object as seen by
// the camera (top-down grasps across and along it, rim grasps on its upper
// edge, side grasps from the arm's side), in the order a person would try
// them (side grasps first for tall objects, top grasps first otherwise),
// each simulated as a full pick-and-place; the first that succeeds is the
// demonstration. Candidates come from the view only (what the robot sees),
// not from the simulator's ground truth.
//
// CandidateGrasps is pure and thread-safe; FindDemonstration drives a
// simulator, so it has that simulator's thread-compatibility.
#ifndef ENGRAM_TOOLS_GRASP_BENCH_DEMONSTRATION_H_
#define ENGRAM_TOOLS_GRASP_BENCH_DEMONSTRATION_H_

#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

#include "common/status.h"
#include "perception/point_cloud.h"
#include "perception/pose.h"
#include "tools/grasp_bench/grasp_sim.h"

namespace engram::grasp_bench {

struct CandidateGrasp {
  /// "top", "rim" or "side".
  std::string kind;
  /// The end-effector pose (frame G of grasp_sim.h) in W.
  perception::Pose X_WG;
};

struct DemonstrationParams {
  GraspMotion motion;
  /// At most this many candidates are simulated.
  int max_attempts = 80;
  /// Lowest fingertip height above the table a candidate may command,
  /// metres.
  double tip_clearance = 0.003;
  /// A person shows a grasp with some margin, not one that works only to
  /// the millimetre: a candidate counts only if it also succeeds shifted by
  /// each of these offsets along its closing axis y_G, metres.
  std::vector<double> robustness_offsets = {0.008, -0.008};
};

/// The end-effector pose whose approach axis (z_G) is `approach` and whose
/// closing axis (y_G) is `closing` (made perpendicular to it), at `p_WG`.
/// @pre approach and closing are not parallel.
perception::Pose GripperPose(const Eigen::Vector3d& p_WG,
                             const Eigen::Vector3d& approach,
                             const Eigen::Vector3d& closing);

/// Candidate grasps of the object seen in `view` (points in W, table top at
/// z = 0, z up), in the order a teacher would try them, for `gripper` with
/// the arm's base at `arm_base_W`. Empty if the view has fewer than 10
/// points.
std::vector<CandidateGrasp> CandidateGrasps(
    const perception::PointCloud& view, const GripperParams& gripper,
    const Eigen::Vector3d& arm_base_W, const DemonstrationParams& params = {});

struct Demonstration {
  CandidateGrasp grasp;
  GraspExecution execution;
  /// Candidates simulated, this one included (robustness runs not
  /// counted).
  int attempts = 0;
};

/// Simulates the candidates of `view` in `sim` (whose scene is the object
/// the view shows) and returns the first that succeeds, also when shifted by
/// each robustness offset, and that `accept` (if given; it is asked before
/// simulating) accepts. NotFound if none does within params.max_attempts;
/// the message counts the outcomes.
StatusOr<Demonstration> FindDemonstration(
    GraspSimulator& sim, const perception::PointCloud& view,
    const DemonstrationParams& params = {},
    const std::function<bool(const perception::Pose&)>& accept = nullptr);

}  // namespace engram::grasp_bench

#endif  // ENGRAM_TOOLS_GRASP_BENCH_DEMONSTRATION_H_
