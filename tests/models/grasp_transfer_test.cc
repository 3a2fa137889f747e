#include "models/grasp_transfer.h"

#include <gtest/gtest.h>

#include <cmath>

#include "common/random.h"
#include "tests/testing/grasp_test_names.h"
#include "tools/synthetic_shapes.h"

namespace engram::models {
namespace {

// Frobenius norm of the difference of the rotation matrices (about the
// angle between them, in radians, for small angles; exact near zero where
// an angle from acos is not).
double RotationError(const Pose& a, const Pose& b) {
  return (a.orientation.toRotationMatrix() - b.orientation.toRotationMatrix())
      .norm();
}

class GraspTransferTest : public ::testing::Test {
 protected:
  GraspTransferTest() : rng_(21) {
    // No symmetry, so that the table frame is unique.
    object_ = synthetic::SampleAsymmetric(5000, rng_);
    // Side grasp on the tower's +x face, approaching along -x.
    grasp_ = Gripper({0.12, -0.01, 0.065}, -Eigen::Vector3d::UnitX(), kUp);
  }
  Rng rng_;
  PointCloud object_;
  Pose grasp_;
};

TEST_F(GraspTransferTest, TableFrameIsARigidFrameAndItsInverse) {
  auto frame = ComputeObjectTableFrame(object_, kUp, {});
  ASSERT_OK(frame);
  EXPECT_TRUE((frame->X_WT * frame->X_TW).matrix().isIdentity(1e-12));
  EXPECT_TRUE(frame->X_WT.linear().isUnitary(1e-12));
  // T's z axis is the table normal.
  EXPECT_GT((frame->X_WT.linear() * Eigen::Vector3d::UnitZ()).dot(kUp),
            1.0 - 1e-9);
  EXPECT_THAT(ComputeObjectTableFrame(PointCloud{}, kUp, {}),
              StatusIs(StatusCode::kInvalidArgument));
}

TEST_F(GraspTransferTest, OntoTheSameObjectGivesBackTheTaughtPose) {
  auto t = MakeGraspTemplate(object_, kUp, grasp_, "side");
  ASSERT_OK(t);
  auto frame = ComputeObjectTableFrame(object_, kUp, {});
  ASSERT_OK(frame);
  // The template's own key point and normal, seen in W.
  const Eigen::Vector3d p_WK = frame->X_WT * t->key_point_T;
  const Eigen::Vector3d n_WK = frame->X_WT.linear() * t->key_normal_T;
  for (bool align : {false, true}) {
    const Pose X_WG = TransferGrasp(*t, *frame, p_WK, n_WK, align);
    EXPECT_LT((X_WG.position - grasp_.position).norm(), 1e-9) << align;
    EXPECT_LT(RotationError(X_WG, grasp_), 1e-9) << align;
  }
}

TEST_F(GraspTransferTest, OntoTheMovedObjectGivesTheMovedPose) {
  auto t = MakeGraspTemplate(object_, kUp, grasp_, "side");
  ASSERT_OK(t);
  auto frame = ComputeObjectTableFrame(object_, kUp, {});
  ASSERT_OK(frame);
  Eigen::Isometry3d motion = Eigen::Isometry3d::Identity();
  motion.linear() = Eigen::AngleAxisd(2.1, kUp).toRotationMatrix();
  motion.translation() = Eigen::Vector3d(0.4, -0.25, 0.0);
  const PointCloud moved =
      synthetic::Transformed(object_, motion.linear(), motion.translation());
  auto moved_frame = ComputeObjectTableFrame(moved, kUp, {});
  ASSERT_OK(moved_frame);
  const Eigen::Vector3d p_WK = motion * (frame->X_WT * t->key_point_T);
  const Eigen::Vector3d n_WK =
      motion.linear() * (frame->X_WT.linear() * t->key_normal_T);
  const Pose X_WG = TransferGrasp(*t, *moved_frame, p_WK, n_WK, true);
  const Pose expected = Pose::FromIsometry(motion * grasp_.ToIsometry());
  // The same points, moved: the frames agree to rounding.
  EXPECT_LT((X_WG.position - expected.position).norm(), 1e-6);
  EXPECT_LT(RotationError(X_WG, expected), 1e-6);
}

TEST(AzimuthTurnTest, TurnsTheTemplateNormalOntoTheTargetsAboutVertical) {
  const Eigen::Vector3d x = Eigen::Vector3d::UnitX();
  const Eigen::Vector3d y = Eigen::Vector3d::UnitY();
  const Eigen::Matrix3d R = AzimuthTurn(x, y);
  EXPECT_LT((R * x - y).norm(), 1e-12);
  EXPECT_LT((R * kUp - kUp).norm(), 1e-12);
  // Tilted normals: only their horizontal parts count.
  const Eigen::Vector3d tilted_x = Eigen::Vector3d(1, 0, 1).normalized();
  const Eigen::Vector3d tilted_y = Eigen::Vector3d(0, -1, 2).normalized();
  EXPECT_LT((AzimuthTurn(tilted_x, tilted_y) * x + y).norm(), 1e-12);
  // 10 degrees from vertical: no usable azimuth, no turn.
  const double a = 10.0 * M_PI / 180.0;
  const Eigen::Vector3d steep(std::sin(a), 0.0, std::cos(a));
  EXPECT_TRUE(AzimuthTurn(steep, y).isIdentity(0.0));
  EXPECT_TRUE(AzimuthTurn(y, steep).isIdentity(0.0));
}

TEST(TransferGraspTest, ReanchorsTheOffsetAtTheMatchedPoint) {
  // A template taught 5 cm out from a key point at T's origin on a +x
  // facing side, approaching along -x.
  GraspTemplate t;
  t.key_point_T = Eigen::Vector3d::Zero();
  t.key_normal_T = Eigen::Vector3d::UnitX();
  t.X_TG = Gripper({0.05, 0.0, 0.0}, -Eigen::Vector3d::UnitX(), kUp);
  // The target's T is W shifted by (1, 2, 0); its key point faces +y.
  ObjectTableFrame target;
  target.X_WT.translation() = Eigen::Vector3d(1.0, 2.0, 0.0);
  target.X_TW = target.X_WT.inverse(Eigen::Isometry);
  const Eigen::Vector3d p_WK(1.0, 2.1, 0.3);
  const Eigen::Vector3d n_WK = Eigen::Vector3d::UnitY();

  const Pose aligned = TransferGrasp(t, target, p_WK, n_WK, true);
  EXPECT_LT((aligned.position - Eigen::Vector3d(1.0, 2.15, 0.3)).norm(), 1e-12);
  const Eigen::Vector3d approach_aligned =
      aligned.orientation * Eigen::Vector3d::UnitZ();
  EXPECT_LT((approach_aligned + Eigen::Vector3d::UnitY()).norm(), 1e-12);

  const Pose kept = TransferGrasp(t, target, p_WK, n_WK, false);
  EXPECT_LT((kept.position - Eigen::Vector3d(1.05, 2.1, 0.3)).norm(), 1e-12);
  EXPECT_LT(RotationError(kept, t.X_TG), 1e-12);
}

}  // namespace
}  // namespace engram::models
