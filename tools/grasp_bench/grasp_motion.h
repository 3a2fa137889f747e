// GraspMotion: the scripted pick-and-place the simulator runs for a grasp
// pose (pre-grasp, approach, close, lift, carry, hold) and the checks made
// before any physics: is the pose within the arm's reach, and not from under
// the table.
//
// Kept apart from the simulator so that the script's parameters and the
// reachability rule can be read and tested without MuJoCo.
//
// Plain values and pure functions: thread-safe.
#ifndef ENGRAM_TOOLS_GRASP_BENCH_GRASP_MOTION_H_
#define ENGRAM_TOOLS_GRASP_BENCH_GRASP_MOTION_H_

#include <Eigen/Core>
#include <optional>
#include <string>

#include "common/status.h"
#include "perception/pose.h"

namespace engram::grasp_bench {

/// The scripted pick-and-place and what counts as which failure.
struct GraspMotion {
  /// The gripper starts this far back along its approach axis, metres.
  double pregrasp_distance = 0.10;
  double approach_time = 0.8;
  double close_time = 0.8;
  double lift_height = 0.10;
  double lift_time = 1.0;
  /// The sideways carry, in W.
  Eigen::Vector3d carry_W{0.0, 0.30, 0.0};
  double carry_time = 1.5;
  double hold_time = 1.0;
  /// A normal force between the gripper and the table above this, newtons,
  /// is a collision (a real arm's collision detection would stop).
  double table_force_limit = 25.0;
  /// The gripper farther than this from its commanded position at the end of
  /// the approach was blocked: a collision, metres.
  double blocked_distance = 0.015;
  /// Approach axes pointing upwards by more than this angle above horizontal
  /// would come from under the table: unreachable, radians.
  double max_upward_approach = 0.35;
  /// The arm's reach: the tool centre point must lie within `arm_reach` of
  /// `arm_base_W` (a Kinova Jaco reaches 0.9 m).
  Eigen::Vector3d arm_base_W{-0.45, 0.0, 0.0};
  double arm_reach = 0.9;
  /// Success: the object's centre of mass rose by at least this, metres,
  /// and it touches both pads at the end.
  double min_rise = 0.05;
  /// Keep key frames (for pictures).
  bool record = false;
};

/// OK, or InvalidArgument naming the field (every duration, distance and
/// force must be finite and >= 0; the vectors and the angle finite).
Status ValidateMotion(const GraspMotion& motion);

/// Why the grasp pose X_WG (frame G, z_G the approach axis) cannot be
/// reached by the arm of `motion`: its approach axis points upwards by more
/// than max_upward_approach, or its tool centre point lies beyond arm_reach
/// from arm_base_W. nullopt when reachable. @pre X_WG is a valid pose.
std::optional<std::string> UnreachableReason(const perception::Pose& X_WG,
                                             const GraspMotion& motion);

/// The smooth-step motion profile: 0 at s <= 0, 1 at s >= 1, 3s^2 - 2s^3
/// between (zero velocity at both ends).
double SmoothStep(double s);

}  // namespace engram::grasp_bench

#endif  // ENGRAM_TOOLS_GRASP_BENCH_GRASP_MOTION_H_
