#include "models/grasp_checks.h"

#include <gtest/gtest.h>

#include <cmath>

#include "tests/testing/grasp_test_names.h"

namespace engram::models {
namespace {

const Eigen::Vector3d kX = Eigen::Vector3d::UnitX();

// The table at z = 0.
TablePlane Table() { return TablePlane{kUp, 0.0}; }

// Straight down at height z, closing along y.
Pose TopGrasp(double z) { return Gripper({0.0, 0.0, z}, -kUp, kX); }

// Horizontal approach along +x at height z, closing horizontally (the
// fingers' width vertical, 1.1 cm either side of G).
Pose SideGrasp(double z) { return Gripper({0.0, 0.0, z}, kX, kUp); }

TEST(TablePlaneTest, PassesThroughTheLowestPointAlongTheNormal) {
  PointCloud cloud;
  cloud.points = {{0.0, 0.0, 0.3}, {1.0, 0.0, -0.2}, {0.0, 1.0, 0.1}};
  const TablePlane flat = TablePlaneUnder(cloud, 2.0 * kUp);
  EXPECT_EQ(flat.up, kUp);
  EXPECT_DOUBLE_EQ(flat.height, -0.2);
  const Eigen::Vector3d tilted(0.0, 1.0, 1.0);
  const TablePlane slope = TablePlaneUnder(cloud, tilted);
  EXPECT_NEAR(slope.up.norm(), 1.0, 1e-15);
  EXPECT_NEAR(slope.height, -0.2 / std::sqrt(2.0), 1e-15);
}

TEST(LowestFingerHeightTest, TopAndSideGraspsOfA2F85) {
  const FingerGeometry f;  // tips 1.5 cm ahead of G, 5.5 cm long
  // Straight down: the fingertips are lowest, 1.5 cm below G.
  EXPECT_NEAR(LowestFingerHeight(TopGrasp(0.10), Table(), f), 0.085, 1e-12);
  // Straight up: the finger roots are lowest, 4 cm below G.
  const Pose up = Gripper({0.0, 0.0, 0.10}, kUp, kX);
  EXPECT_NEAR(LowestFingerHeight(up, Table(), f), 0.06, 1e-12);
  // Horizontal, closing horizontally (x_G vertical): half the finger width
  // below G.
  const Pose flat = Gripper({0.0, 0.0, 0.10}, kX, kUp);
  EXPECT_NEAR(LowestFingerHeight(flat, Table(), f), 0.10 - f.half_width, 1e-12);
  // Horizontal, closing vertically: the lower finger's outer face, half the
  // open span below G.
  const Pose vertical_closing =
      Gripper({0.0, 0.0, 0.10}, kX, Eigen::Vector3d::UnitY());
  EXPECT_NEAR(LowestFingerHeight(vertical_closing, Table(), f),
              0.10 - f.half_span, 1e-12);
  // Relative to the plane's height.
  EXPECT_NEAR(LowestFingerHeight(TopGrasp(0.10), TablePlane{kUp, 0.05}, f),
              0.035, 1e-12);
}

TEST(CheckTableTest, AGraspClearOfTheTableIsKept) {
  const GraspParams params;
  const Pose above = TopGrasp(0.05);
  const TableCheckResult r = CheckTable(above, Table(), params);
  EXPECT_EQ(r.check, TableCheck::kClear);
  EXPECT_EQ(r.X_WG.position, above.position);
}

TEST(CheckTableTest, ATopGraspThroughTheTableIsMovedBackAlongItsApproach) {
  const GraspParams params;
  // Fingertips 1 cm below the table.
  const Pose through = TopGrasp(0.005);
  const TableCheckResult r = CheckTable(through, Table(), params);
  ASSERT_EQ(r.check, TableCheck::kBackedOff);
  // Straight up, by just enough to leave the clearance.
  EXPECT_NEAR(r.X_WG.position.z(), 0.015 + params.table_clearance, 1e-12);
  EXPECT_NEAR((r.X_WG.position - through.position).head<2>().norm(), 0.0,
              1e-15);
  EXPECT_NEAR(LowestFingerHeight(r.X_WG, Table(), params.fingers),
              params.table_clearance, 1e-12);
  EXPECT_EQ(r.X_WG.orientation.coeffs(), through.orientation.coeffs());
}

TEST(CheckTableTest, AGraspTooFarThroughTheTableIsRejected) {
  const GraspParams params;  // backs off at most 2 cm
  // Fingertips 3 cm below the table.
  EXPECT_EQ(CheckTable(TopGrasp(-0.015), Table(), params).check,
            TableCheck::kBelowTable);
  // A horizontal approach cannot be lifted by backing off, however little
  // it reaches through (1 mm here).
  EXPECT_EQ(CheckTable(SideGrasp(0.01), Table(), params).check,
            TableCheck::kBelowTable);
  EXPECT_EQ(CheckTable(SideGrasp(0.02), Table(), params).check,
            TableCheck::kClear);
  // Tilted 45 degrees down: backing off lifts by cos(45) per metre.
  const Pose tilted =
      Gripper({0.0, 0.0, 0.012}, Eigen::Vector3d(1.0, 0.0, -1.0), kUp);
  const TableCheckResult r = CheckTable(tilted, Table(), params);
  ASSERT_EQ(r.check, TableCheck::kBackedOff);
  EXPECT_NEAR(LowestFingerHeight(r.X_WG, Table(), params.fingers),
              params.table_clearance, 1e-12);
}

TEST(WorkspaceTest, APoseOutsideTheReachOrTheBoxIsRejected) {
  Workspace reach;
  reach.base_position = Eigen::Vector3d(-0.45, 0.0, 0.0);
  reach.max_reach = 0.9;
  EXPECT_TRUE(reach.Contains({0.4, 0.0, 0.1}));
  EXPECT_FALSE(reach.Contains({0.5, 0.0, 0.1}));
  Workspace box;
  box.box_min = Eigen::Vector3d(-0.1, -0.1, 0.0);
  box.box_max = Eigen::Vector3d(0.1, 0.1, 0.3);
  EXPECT_TRUE(box.Contains({0.0, 0.1, 0.3}));
  EXPECT_FALSE(box.Contains({0.0, 0.0, -0.01}));
  EXPECT_FALSE(box.Contains({0.0, 0.11, 0.1}));
  Workspace both = reach;
  both.box_min = box.box_min;
  both.box_max = box.box_max;
  EXPECT_TRUE(both.Contains({0.0, 0.0, 0.1}));
  reach.max_reach = 0.3;
  both.max_reach = 0.3;
  EXPECT_FALSE(both.Contains({0.0, 0.0, 0.1}));  // in the box, out of reach
  EXPECT_TRUE(Workspace{}.Contains({1e3, -1e3, 1e3}));

  EXPECT_OK(ValidateWorkspace(both));
  Workspace half;
  half.box_min = Eigen::Vector3d::Zero();
  EXPECT_THAT(ValidateWorkspace(half), StatusIs(StatusCode::kInvalidArgument));
  Workspace inverted = box;
  std::swap(inverted.box_min, inverted.box_max);
  EXPECT_THAT(ValidateWorkspace(inverted),
              StatusIs(StatusCode::kInvalidArgument));
  Workspace negative = reach;
  negative.max_reach = -1.0;
  EXPECT_THAT(ValidateWorkspace(negative),
              StatusIs(StatusCode::kInvalidArgument));
}

TEST(CheckGraspTest, RunsTheTableCheckThenTheWorkspace) {
  const GraspParams params;
  Workspace reach;
  reach.base_position = Eigen::Vector3d(0.0, 0.0, 0.5);
  reach.max_reach = 0.49;

  const CheckedGrasp clear = CheckGrasp(TopGrasp(0.05), Table(), reach, params);
  EXPECT_EQ(clear.verdict, GraspVerdict::kAccepted);
  EXPECT_FALSE(clear.backed_off);

  // Through the table: rejected before the workspace is looked at.
  const CheckedGrasp below =
      CheckGrasp(SideGrasp(0.0), Table(), std::nullopt, params);
  EXPECT_EQ(below.verdict, GraspVerdict::kBelowTable);
  EXPECT_FALSE(below.backed_off);

  // Outside the reach before backing off (0.495 m from the base), inside it
  // after (moved up to z = 0.017, 0.483 m): the moved pose is what is
  // checked.
  const CheckedGrasp moved =
      CheckGrasp(TopGrasp(0.005), Table(), reach, params);
  EXPECT_EQ(moved.verdict, GraspVerdict::kAccepted);
  EXPECT_TRUE(moved.backed_off);
  EXPECT_NEAR(moved.X_WG.position.z(), 0.017, 1e-12);

  // Backed off, and still out of a shorter reach: both are reported.
  reach.max_reach = 0.45;
  const CheckedGrasp out = CheckGrasp(TopGrasp(0.005), Table(), reach, params);
  EXPECT_EQ(out.verdict, GraspVerdict::kOutsideWorkspace);
  EXPECT_TRUE(out.backed_off);

  // Without the table check the pose is taken as it is.
  GraspParams no_table;
  no_table.check_table = false;
  const CheckedGrasp unchecked =
      CheckGrasp(SideGrasp(0.0), Table(), std::nullopt, no_table);
  EXPECT_EQ(unchecked.verdict, GraspVerdict::kAccepted);
  EXPECT_FALSE(unchecked.backed_off);
  EXPECT_EQ(unchecked.X_WG.position, SideGrasp(0.0).position);
}

}  // namespace
}  // namespace engram::models
