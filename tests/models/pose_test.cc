#include "perception/pose.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "common/random.h"
#include "tests/testing/status_matchers.h"
#include "tools/synthetic_shapes.h"

namespace engram::perception {
namespace {

using ::engram::testing::StatusIs;
using ::testing::HasSubstr;

TEST(PoseTest, QuaternionsAreWrittenInRosOrder) {
  // 90 degrees about z: (x, y, z, w) = (0, 0, sin 45, cos 45).
  const Eigen::Quaterniond q(
      Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()));
  const auto xyzw = QuaternionXyzw(q);
  EXPECT_NEAR(xyzw[0], 0.0, 1e-15);
  EXPECT_NEAR(xyzw[1], 0.0, 1e-15);
  EXPECT_NEAR(xyzw[2], std::sqrt(0.5), 1e-15);
  EXPECT_NEAR(xyzw[3], std::sqrt(0.5), 1e-15);
  auto back = QuaternionFromXyzw(xyzw);
  ASSERT_OK(back);
  EXPECT_NEAR(AngleBetween(*back, q), 0.0, 1e-12);
  EXPECT_NEAR(
      (*back * Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitY()).norm(), 0.0,
      1e-12);
}

TEST(PoseTest, NonUnitOrNonFiniteQuaternionsAreRejected) {
  EXPECT_THAT(QuaternionFromXyzw({0, 0, 0, 2}),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("norm is 2")));
  EXPECT_THAT(QuaternionFromXyzw({0, 0, 0, 0}),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("unit")));
  EXPECT_THAT(QuaternionFromXyzw({NAN, 0, 0, 1}),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("non-finite")));
  // Nearly unit (printed with 4 decimals) is normalised.
  auto q = QuaternionFromXyzw({0, 0, 0.7071, 0.7071});
  ASSERT_OK(q);
  EXPECT_NEAR(q->norm(), 1.0, 1e-15);
  EXPECT_THAT(PoseFromArray({1, 2, 3}),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("got 3")));
  EXPECT_THAT(PoseFromArray({1, 2, INFINITY, 0, 0, 0, 1}),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("position")));
  Pose bad;
  bad.orientation.coeffs() << 0, 0, 0, 3;
  EXPECT_THAT(ValidatePose(bad, "X_WG"),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("X_WG")));
}

TEST(PoseTest, ComposeInverseAndIsometryAgree) {
  Rng rng(2);
  for (int i = 0; i < 50; ++i) {
    Pose X_AB, X_BC;
    X_AB.orientation = Eigen::Quaterniond(synthetic::RandomRotation(rng));
    X_AB.position = Eigen::Vector3d(rng.Normal(), rng.Normal(), rng.Normal());
    X_BC.orientation = Eigen::Quaterniond(synthetic::RandomRotation(rng));
    X_BC.position = Eigen::Vector3d(rng.Normal(), rng.Normal(), rng.Normal());
    const Pose X_AC = Compose(X_AB, X_BC);
    const Eigen::Isometry3d expected = X_AB.ToIsometry() * X_BC.ToIsometry();
    EXPECT_TRUE(X_AC.ToIsometry().isApprox(expected, 1e-12));
    const Pose identity = Compose(X_AC, Inverse(X_AC));
    EXPECT_NEAR(identity.position.norm(), 0.0, 1e-12);
    EXPECT_NEAR(
        AngleBetween(identity.orientation, Eigen::Quaterniond::Identity()), 0.0,
        1e-7);
    const Pose round = Pose::FromIsometry(X_AC.ToIsometry());
    EXPECT_GE(round.orientation.w(), 0.0);
    EXPECT_NEAR((round.position - X_AC.position).norm(), 0.0, 1e-12);
    EXPECT_NEAR(AngleBetween(round.orientation, X_AC.orientation), 0.0, 1e-7);
    const auto values = PoseToArray(X_AC);
    auto parsed = PoseFromArray({values.begin(), values.end()});
    ASSERT_OK(parsed);
    EXPECT_NEAR(AngleBetween(parsed->orientation, X_AC.orientation), 0.0, 1e-7);
  }
}

}  // namespace
}  // namespace engram::perception
