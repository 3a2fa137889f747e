#include "tools/grasp_bench/grasp_outcome.h"

#include <cstdio>

namespace engram::grasp_bench {

std::string_view GraspOutcomeName(GraspOutcome outcome) {
  switch (outcome) {
    case GraspOutcome::kSuccess:
      return "success";
    case GraspOutcome::kNoTemplate:
      return "no_template";
    case GraspOutcome::kUnknownAffordance:
      return "unknown_affordance";
    case GraspOutcome::kUnreachable:
      return "unreachable";
    case GraspOutcome::kCollision:
      return "collision";
    case GraspOutcome::kMissed:
      return "missed";
    case GraspOutcome::kSlipped:
      return "slipped";
  }
  return "?";
}

void ClassifyGraspEnd(const GraspEndContacts& end, double min_rise,
                      GraspExecution* execution) {
  GraspExecution& result = *execution;
  if (end.both_pads_touch_object && result.object_rise >= min_rise) {
    result.outcome = GraspOutcome::kSuccess;
    char text[96];
    std::snprintf(text, sizeof(text), "held %.1f cm up, pads %.1f cm apart",
                  100.0 * result.object_rise, 100.0 * result.final_opening);
    result.detail = text;
  } else if (result.held_after_close) {
    result.outcome = GraspOutcome::kSlipped;
    result.detail = "held after closing, lost while carrying";
  } else {
    result.outcome = GraspOutcome::kMissed;
    result.detail = end.gripper_touches_object || result.object_rise > 0.02
                        ? "closed without holding the object between the pads"
                        : "closed on air";
  }
}

}  // namespace engram::grasp_bench
