// The grasp memory's sensor-facing normals (GraspParams::viewpoint) and its
// table check (GraspParams::check_table).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

#include "common/random.h"
#include "models/grasp_memory.h"
#include "tests/testing/grasp_test_names.h"
#include "tools/synthetic_shapes.h"

namespace engram::models {
namespace {

using ::testing::HasSubstr;

// A robot's head camera: 0.75 m away, 50 degrees down, on the -x side.
const Eigen::Vector3d kEye(-0.5, -0.1, 0.55);

GraspParams SensorParams() {
  GraspParams params;
  params.viewpoint = kEye;
  return params;
}

// The lowest point of the open fingers above z = table_z (the geometry of
// GraspParams::fingers, computed corner by corner).
double LowestFinger(const Pose& X_WG, const FingerGeometry& f, double table_z) {
  const Eigen::Matrix3d R = X_WG.orientation.toRotationMatrix();
  double lowest = std::numeric_limits<double>::infinity();
  for (double depth :
       {f.fingertip_depth, f.fingertip_depth - f.finger_length}) {
    for (double sx : {-1.0, 1.0}) {
      for (double sy : {-1.0, 1.0}) {
        const Eigen::Vector3d p = X_WG.position + depth * R.col(2) +
                                  sx * f.half_width * R.col(0) +
                                  sy * f.half_span * R.col(1);
        lowest = std::min(lowest, p.z() - table_z);
      }
    }
  }
  return lowest;
}

TEST(GraspSensorNormalsTest, TheInsideOfABowlGetsAKeyPointFacingADownwardArm) {
  Rng rng(3);
  // An open bowl 16 cm wide, 6 cm deep, on the table.
  const PointCloud bowl = synthetic::SampleCylinder(0.08, 0.06, 6000, rng,
                                                    /*open_top=*/true);
  // Straight down into the bowl at its centre: the grasp line meets the
  // inside of the bottom, which faces up, towards the sensor and the arm.
  const Pose down = Gripper({0.0, 0.0, 0.04}, -kUp, Eigen::Vector3d::UnitX());
  auto with_sensor = MakeGraspTemplate(bowl, kUp, down, "bowl", SensorParams());
  ASSERT_OK(with_sensor);
  EXPECT_GT(with_sensor->key_normal_T.z(), 0.9);  // up, out of the bottom
  // Away from the centroid (which is above the bottom), the bottom's normals
  // point down, away from the arm: no key point.
  EXPECT_THAT(MakeGraspTemplate(bowl, kUp, down, "bowl"),
              StatusIs(StatusCode::kFailedPrecondition,
                       HasSubstr("faces the end effector")));
  // And the template plans on another bowl, moved, with the same rule.
  GraspMemory memory;
  ASSERT_OK(memory.Add(1, *with_sensor));
  Rng other_rng(4);
  PointCloud other = synthetic::SampleCylinder(0.08, 0.06, 6000, other_rng,
                                               /*open_top=*/true);
  for (auto& p : other.points) p += Eigen::Vector3d(0.05, -0.03, 0.0);
  auto plan = memory.Plan(other, kUp, "bowl", std::nullopt, SensorParams());
  ASSERT_OK(plan);
  ASSERT_TRUE(plan->found) << plan->reason;
  EXPECT_LT(plan->best.X_WG.position.z(), 0.06);  // inside the bowl
}

TEST(GraspSensorNormalsTest, ABadViewpointIsAnError) {
  GraspParams params;
  params.viewpoint = Eigen::Vector3d(0, NAN, 0);
  EXPECT_THAT(ValidateParams(params),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("viewpoint")));
  GraspParams fingers;
  fingers.fingers.half_span = -1;
  EXPECT_THAT(
      ValidateParams(fingers),
      StatusIs(StatusCode::kInvalidArgument, HasSubstr("fingers.half_span")));
}

class GraspTableCheckTest : public ::testing::Test {
 protected:
  GraspTableCheckTest() : rng_(7) {
    tall_ = Visible(synthetic::SampleBox({0.06, 0.06, 0.10}, 5000, rng_));
    flat_ = Visible(synthetic::SampleBox({0.06, 0.06, 0.02}, 3000, rng_));
    cube_ = Visible(synthetic::SampleBox({0.06, 0.06, 0.06}, 4000, rng_));
  }
  // A camera never sees the face a box stands on.
  static PointCloud Visible(const PointCloud& box) {
    PointCloud out;
    for (const auto& p : box.points) {
      if (p.z() > 1e-9) out.points.push_back(p);
    }
    return out;
  }
  Rng rng_;
  PointCloud tall_, flat_, cube_;
};

TEST_F(GraspTableCheckTest,
       ADeepTopGraspOnAFlatObjectIsMovedUpToClearTheTable) {
  // Taught on the tall box: straight down, fingertips 3 cm below its top.
  const GraspParams params = SensorParams();
  const double tip = params.fingers.fingertip_depth;
  const Pose top =
      Gripper({0.0, 0.0, 0.10 - 0.03 + tip}, -kUp, Eigen::Vector3d::UnitX());
  auto t = MakeGraspTemplate(tall_, kUp, top, "top", params);
  ASSERT_OK(t);
  GraspMemory memory;
  ASSERT_OK(memory.Add(1, *t));
  // Re-anchored on the 2 cm box the fingertips would be 1 cm under the
  // table: the plan moves the pose back along its approach (up) instead.
  auto plan = memory.Plan(flat_, kUp, "top", std::nullopt, params);
  ASSERT_OK(plan);
  ASSERT_TRUE(plan->found) << plan->reason;
  EXPECT_GE(plan->backed_off, 1u);
  EXPECT_GE(LowestFinger(plan->best.X_WG, params.fingers, 0.0),
            params.table_clearance - 1e-6);
  for (const GraspCandidate& c : plan->alternatives) {
    EXPECT_GE(LowestFinger(c.X_WG, params.fingers, 0.0),
              params.table_clearance - 1e-6);
  }
  // Without the check, the same plan goes under the table.
  GraspParams unchecked = params;
  unchecked.check_table = false;
  auto raw = memory.Plan(flat_, kUp, "top", std::nullopt, unchecked);
  ASSERT_OK(raw);
  ASSERT_TRUE(raw->found);
  EXPECT_LT(LowestFinger(raw->best.X_WG, params.fingers, 0.0), 0.0);
}

TEST_F(GraspTableCheckTest, ASideGraspThatCannotClearTheTableIsDropped) {
  // A gripper with 14 cm wide fingers, held with their width vertical: a
  // side grasp taught 8.5 cm up the tall box clears the table by 1.5 cm.
  GraspParams params = SensorParams();
  params.fingers.half_width = 0.07;
  const Pose side =
      Gripper({-0.03 - 0.01, 0.0, 0.085}, Eigen::Vector3d::UnitX(), kUp);
  auto t = MakeGraspTemplate(tall_, kUp, side, "side", params);
  ASSERT_OK(t);
  GraspMemory memory;
  ASSERT_OK(memory.Add(1, *t));
  // On a 6 cm cube every side key point is at most 6 cm high: the fingers
  // would reach below the table, and backing off along a horizontal
  // approach cannot lift them. Not an error: no plan, a plain reason.
  auto plan = memory.Plan(cube_, kUp, "side", std::nullopt, params);
  ASSERT_OK(plan);
  EXPECT_FALSE(plan->found);
  EXPECT_GT(plan->below_table, 0u);
  EXPECT_EQ(plan->backed_off, 0u);
  EXPECT_THAT(plan->reason, HasSubstr("below the table plane"));
  // Without the check the same plan is found, under the table.
  GraspParams unchecked = params;
  unchecked.check_table = false;
  auto raw = memory.Plan(cube_, kUp, "side", std::nullopt, unchecked);
  ASSERT_OK(raw);
  ASSERT_TRUE(raw->found) << raw->reason;
  EXPECT_LT(LowestFinger(raw->best.X_WG, params.fingers, 0.0), 0.0);
  // On the tall box itself the taught grasp is found again.
  auto again = memory.Plan(tall_, kUp, "side", std::nullopt, params);
  ASSERT_OK(again);
  ASSERT_TRUE(again->found) << again->reason;
  EXPECT_GE(LowestFinger(again->best.X_WG, params.fingers, 0.0),
            params.table_clearance - 1e-6);
}

}  // namespace
}  // namespace engram::models
