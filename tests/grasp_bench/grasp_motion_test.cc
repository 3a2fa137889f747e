#include "tools/grasp_bench/grasp_motion.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "tests/testing/status_matchers.h"

namespace engram::grasp_bench {
namespace {

using Eigen::Quaterniond;
using Eigen::Vector3d;
using ::engram::testing::StatusIs;
using ::testing::HasSubstr;

constexpr double kPi = 3.14159265358979323846;

// X_WG at p_WG with the approach axis z_G turned from pointing down (-z_W)
// by `tilt` radians about x_W.
perception::Pose Tilted(const Vector3d& p_WG, double tilt) {
  perception::Pose X_WG;
  X_WG.position = p_WG;
  X_WG.orientation =
      Quaterniond(Eigen::AngleAxisd(kPi - tilt, Vector3d::UnitX()));
  return X_WG;
}

TEST(GraspMotionTest, TopAndSideGraspsNearTheArmAreReachable) {
  const GraspMotion motion;
  EXPECT_FALSE(UnreachableReason(Tilted({0.0, 0.0, 0.1}, 0.0), motion));
  EXPECT_FALSE(UnreachableReason(Tilted({0.0, 0.0, 0.1}, kPi / 2), motion));
}

TEST(GraspMotionTest, FromUnderTheTableIsUnreachable) {
  const GraspMotion motion;
  const auto reason = UnreachableReason(Tilted({0.0, 0.0, 0.1}, kPi), motion);
  ASSERT_TRUE(reason);
  EXPECT_THAT(*reason, HasSubstr("from under the table"));
}

TEST(GraspMotionTest, BeyondTheReachIsUnreachable) {
  GraspMotion motion;
  motion.arm_reach = 0.5;
  const auto reason = UnreachableReason(Tilted({0.1, 0.0, 0.1}, 0.0), motion);
  ASSERT_TRUE(reason);
  EXPECT_EQ(*reason, "out of the arm's reach");
}

TEST(GraspMotionTest, SmoothStepStartsAndEndsAtRest) {
  EXPECT_EQ(SmoothStep(-1.0), 0.0);
  EXPECT_EQ(SmoothStep(0.0), 0.0);
  EXPECT_DOUBLE_EQ(SmoothStep(0.5), 0.5);
  EXPECT_EQ(SmoothStep(1.0), 1.0);
  EXPECT_EQ(SmoothStep(2.0), 1.0);
  // Zero slope at both ends.
  EXPECT_LT(SmoothStep(1e-4), 1e-7);
  EXPECT_GT(SmoothStep(1.0 - 1e-4), 1.0 - 1e-7);
}

TEST(GraspMotionTest, BadMotionNamesTheField) {
  EXPECT_OK(ValidateMotion(GraspMotion{}));
  GraspMotion motion;
  motion.lift_time = -1.0;
  EXPECT_THAT(ValidateMotion(motion),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("lift_time")));
  motion = GraspMotion{};
  motion.carry_W.x() = std::nan("");
  EXPECT_THAT(ValidateMotion(motion), StatusIs(StatusCode::kInvalidArgument));
}

}  // namespace
}  // namespace engram::grasp_bench
