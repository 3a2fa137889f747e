#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "common/random.h"
#include "perception/good.h"
#include "tests/testing/status_matchers.h"
#include "tools/synthetic_shapes.h"

namespace engram::perception {
namespace {

using synthetic::Transformed;

// The object stands on a table whose normal is `up` in the sensor frame.
struct Placement {
  Eigen::Matrix3d R_WT;  // table frame in the sensor frame; column 2 = normal
  Eigen::Vector3d p_WT;
};

Placement RandomTable(Rng& rng) {
  Placement t;
  t.R_WT = synthetic::RandomRotation(rng);
  t.p_WT = Eigen::Vector3d(rng.Uniform(-1, 1), rng.Uniform(-1, 1),
                           rng.Uniform(0.5, 2));
  return t;
}

PointCloud OnTable(const PointCloud& object_T, const Placement& table,
                   double yaw, const Eigen::Vector2d& shift) {
  const Eigen::Matrix3d R_TO =
      Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector3d p_TO(shift.x(), shift.y(), 0.0);
  return Transformed(object_T, table.R_WT * R_TO,
                     table.R_WT * p_TO + table.p_WT);
}

TEST(TableGoodTest, InvariantUnderRotationAboutTheNormalAndTranslation) {
  for (uint64_t seed : {1u, 2u, 3u}) {
    Rng rng(seed);
    const PointCloud object = synthetic::SampleAsymmetric(5000, rng);
    const Placement table = RandomTable(rng);
    const Eigen::Vector3d normal = table.R_WT.col(2);
    auto base = ComputeTableGood(OnTable(object, table, 0.0, {0, 0}), normal);
    ASSERT_OK(base);
    for (int i = 0; i < 50; ++i) {
      const double yaw = rng.Uniform(-M_PI, M_PI);
      const Eigen::Vector2d shift(rng.Uniform(-0.5, 0.5),
                                  rng.Uniform(-0.5, 0.5));
      auto moved = ComputeTableGood(OnTable(object, table, yaw, shift), normal);
      ASSERT_OK(moved);
      EXPECT_LT(L1Distance(base->histogram, moved->histogram), 1e-4)
          << "seed " << seed << " trial " << i;
      EXPECT_LT((base->box_dimensions - moved->box_dimensions).norm(), 1e-9);
    }
  }
}

TEST(TableGoodTest, FrameZIsTheTableNormalAndOrderIsFixed) {
  Rng rng(4);
  const Eigen::Vector3d normal = Eigen::Vector3d(0.1, -0.8, 0.3).normalized();
  auto d = ComputeTableGood(synthetic::SampleAsymmetric(2000, rng), 3 * normal);
  ASSERT_OK(d);
  const Eigen::Matrix3d R = d->transform.topLeftCorner<3, 3>();
  EXPECT_LT((R.row(2).transpose() - normal).norm(), 1e-12);
  EXPECT_NEAR(R.determinant(), 1.0, 1e-12);
  EXPECT_EQ(d->projection_order[0], Projection::kYoZ);
  EXPECT_EQ(d->projection_order[1], Projection::kXoZ);
  EXPECT_EQ(d->projection_order[2], Projection::kXoY);
}

TEST(TableGoodTest, ChangesWhenToppled) {
  Rng rng(5);
  // A bottle-like can: tall cylinder, upright then lying on its side.
  const PointCloud upright = synthetic::SampleCylinder(0.035, 0.22, 6000, rng);
  const Eigen::Matrix3d topple =
      Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const PointCloud lying =
      Transformed(upright, topple, Eigen::Vector3d(0, 0.035, 0));
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  auto a = ComputeTableGood(upright, up);
  auto b = ComputeTableGood(lying, up);
  ASSERT_OK(a);
  ASSERT_OK(b);
  const double toppled = L1Distance(a->histogram, b->histogram);
  EXPECT_GT(toppled, 1.0) << "toppled L1 " << toppled;
  // Plain GOOD, rotation invariant, barely sees the difference.
  auto ga = ComputeGood(upright);
  auto gb = ComputeGood(lying);
  ASSERT_OK(ga);
  ASSERT_OK(gb);
  EXPECT_LT(L1Distance(ga->histogram, gb->histogram), toppled / 4);
}

TEST(TableGoodTest, RejectsZeroOrNonFiniteNormal) {
  Rng rng(6);
  const PointCloud cloud = synthetic::SampleAsymmetric(200, rng);
  EXPECT_THAT(ComputeTableGood(cloud, Eigen::Vector3d::Zero()),
              testing::StatusIs(StatusCode::kInvalidArgument,
                                ::testing::HasSubstr("normal")));
  EXPECT_THAT(ComputeTableGood(cloud, Eigen::Vector3d(NAN, 0, 1)),
              testing::StatusIs(StatusCode::kInvalidArgument));
}

}  // namespace
}  // namespace engram::perception
