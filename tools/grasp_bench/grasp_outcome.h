// GraspOutcome: what a simulated grasp came to (success or which failure),
// the record of one execution, and the rule that classifies the state at the
// end of the pick-and-place.
//
// The benchmark's reports count trials by these outcomes; the rule is kept
// apart from the simulator so that it can be read and tested without
// MuJoCo.
//
// Plain values and pure functions: thread-safe.
#ifndef ENGRAM_TOOLS_GRASP_BENCH_GRASP_OUTCOME_H_
#define ENGRAM_TOOLS_GRASP_BENCH_GRASP_OUTCOME_H_

#include <string>
#include <string_view>
#include <vector>

#include "perception/pose.h"

namespace engram::grasp_bench {

enum class GraspOutcome {
  kSuccess,
  /// No template to plan from (engram said so).
  kNoTemplate,
  /// The affordance was recognised as Unknown.
  kUnknownAffordance,
  /// Out of the arm's reach, from under the table, or the pre-grasp pose is
  /// in collision.
  kUnreachable,
  /// The gripper hit the table (force above the limit) or was blocked on
  /// its way to the grasp pose.
  kCollision,
  /// The fingers closed without holding the object (on air, or pushed it
  /// away).
  kMissed,
  /// Held after closing, lost during the lift, the carry or the hold.
  kSlipped,
};

/// "success", "no_template", "unknown_affordance", "unreachable",
/// "collision", "missed", "slipped".
std::string_view GraspOutcomeName(GraspOutcome outcome);

/// A key frame of a simulated grasp.
struct GraspFrame {
  std::string phase;
  double time = 0.0;
  perception::Pose X_WG;
  perception::Pose X_WO;
  /// Distance between the pads, metres.
  double opening = 0.0;
};

struct GraspExecution {
  GraspOutcome outcome = GraspOutcome::kMissed;
  /// Why, in words ("table force 41.2 N during approach", ...).
  std::string detail;
  /// Both pads touched the object at the end of closing.
  bool held_after_close = false;
  double max_table_force = 0.0;
  /// Rise of the object's centre of mass at the end, metres.
  double object_rise = 0.0;
  /// Distance between the pads at the end, metres.
  double final_opening = 0.0;
  /// Simulated seconds.
  double simulated_time = 0.0;
  /// Filled when GraspMotion::record.
  std::vector<GraspFrame> frames;
};

/// The contacts that matter at the end of the hold.
struct GraspEndContacts {
  /// Both pads touch the object: it is between the fingers.
  bool both_pads_touch_object = false;
  /// Any part of the gripper touches the object.
  bool gripper_touches_object = false;
};

/// Sets execution->outcome and ->detail from the end of a pick-and-place
/// that got past the approach and the close: kSuccess when the object is
/// between the pads and rose by at least `min_rise`; else kSlipped when it
/// was held after closing; else kMissed. Reads execution->held_after_close,
/// object_rise and final_opening. @pre execution is not null.
void ClassifyGraspEnd(const GraspEndContacts& end, double min_rise,
                      GraspExecution* execution);

}  // namespace engram::grasp_bench

#endif  // ENGRAM_TOOLS_GRASP_BENCH_GRASP_OUTCOME_H_
