#include "tools/grasp_bench/grasp_outcome.h"

#include <gtest/gtest.h>

namespace engram::grasp_bench {
namespace {

GraspExecution Closed(bool held, double rise) {
  GraspExecution e;
  e.held_after_close = held;
  e.object_rise = rise;
  e.final_opening = 0.066;
  return e;
}

TEST(GraspOutcomeTest, BetweenThePadsAndRaisedIsSuccess) {
  GraspExecution e = Closed(true, 0.1);
  ClassifyGraspEnd({true, true}, 0.05, &e);
  EXPECT_EQ(e.outcome, GraspOutcome::kSuccess);
  EXPECT_EQ(e.detail, "held 10.0 cm up, pads 6.6 cm apart");
}

TEST(GraspOutcomeTest, BetweenThePadsButNotRaisedEnoughIsNotSuccess) {
  GraspExecution e = Closed(true, 0.04);
  ClassifyGraspEnd({true, true}, 0.05, &e);
  EXPECT_EQ(e.outcome, GraspOutcome::kSlipped);
}

TEST(GraspOutcomeTest, HeldAfterClosingThenLostIsSlipped) {
  GraspExecution e = Closed(true, 0.0);
  ClassifyGraspEnd({false, false}, 0.05, &e);
  EXPECT_EQ(e.outcome, GraspOutcome::kSlipped);
  EXPECT_EQ(e.detail, "held after closing, lost while carrying");
}

TEST(GraspOutcomeTest, NeverHeldIsMissed) {
  GraspExecution air = Closed(false, 0.0);
  ClassifyGraspEnd({false, false}, 0.05, &air);
  EXPECT_EQ(air.outcome, GraspOutcome::kMissed);
  EXPECT_EQ(air.detail, "closed on air");

  GraspExecution touched = Closed(false, 0.0);
  ClassifyGraspEnd({false, true}, 0.05, &touched);
  EXPECT_EQ(touched.outcome, GraspOutcome::kMissed);
  EXPECT_EQ(touched.detail,
            "closed without holding the object between the pads");
}

TEST(GraspOutcomeTest, NamesAreTheReportsWords) {
  EXPECT_EQ(GraspOutcomeName(GraspOutcome::kSuccess), "success");
  EXPECT_EQ(GraspOutcomeName(GraspOutcome::kNoTemplate), "no_template");
  EXPECT_EQ(GraspOutcomeName(GraspOutcome::kUnknownAffordance),
            "unknown_affordance");
  EXPECT_EQ(GraspOutcomeName(GraspOutcome::kUnreachable), "unreachable");
  EXPECT_EQ(GraspOutcomeName(GraspOutcome::kCollision), "collision");
  EXPECT_EQ(GraspOutcomeName(GraspOutcome::kMissed), "missed");
  EXPECT_EQ(GraspOutcomeName(GraspOutcome::kSlipped), "slipped");
}

}  // namespace
}  // namespace engram::grasp_bench
