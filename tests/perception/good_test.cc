#include "perception/good.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "common/random.h"
#include "tests/testing/status_matchers.h"
#include "tools/synthetic_shapes.h"

namespace engram::perception {
namespace {

using synthetic::RandomRotation;
using synthetic::SampleAsymmetric;
using synthetic::Transformed;

double MaxL1UnderRigidMotions(const PointCloud& cloud, const GoodParams& params,
                              int trials, uint64_t seed) {
  const auto base = ComputeGood(cloud, params);
  KS_CHECK(base.ok());
  Rng rng(seed);
  double worst = 0.0;
  for (int i = 0; i < trials; ++i) {
    const Eigen::Matrix3d R = RandomRotation(rng);
    const Eigen::Vector3d t(rng.Uniform(-2, 2), rng.Uniform(-2, 2),
                            rng.Uniform(-2, 2));
    const auto moved = ComputeGood(Transformed(cloud, R, t), params);
    KS_CHECK(moved.ok());
    worst = std::max(worst, L1Distance(base->histogram, moved->histogram));
  }
  return worst;
}

TEST(GoodTest, HasThreeNormalisedProjections) {
  Rng rng(1);
  const PointCloud cloud = SampleAsymmetric(4000, rng);
  auto d = ComputeGood(cloud);
  ASSERT_OK(d);
  ASSERT_EQ(d->histogram.size(), 3u * 15 * 15);
  for (int p = 0; p < 3; ++p) {
    const double sum =
        std::accumulate(d->histogram.begin() + p * 225,
                        d->histogram.begin() + (p + 1) * 225, 0.0);
    EXPECT_NEAR(sum, 1.0, 1e-6) << "projection " << p;
  }
  // The grid is centred on the centroid, so the far end of a skewed object
  // can fall outside it (as published); most points must remain.
  EXPECT_GT(d->points_used, cloud.size() * 9 / 10);
  EXPECT_LE(d->points_used, cloud.size());
}

TEST(GoodTest, BinsIsAParameter) {
  Rng rng(2);
  GoodParams params;
  params.bins = 8;
  auto d = ComputeGood(SampleAsymmetric(2000, rng), params);
  ASSERT_OK(d);
  EXPECT_EQ(d->histogram.size(), 3u * 8 * 8);
  EXPECT_EQ(d->bins, 8);
}

TEST(GoodTest, InvariantUnderRotationAndTranslation) {
  for (uint64_t seed : {11u, 12u, 13u}) {
    Rng rng(seed);
    const double scale = rng.Uniform(0.5, 2.0);
    const PointCloud cloud = SampleAsymmetric(5000, rng, scale);
    EXPECT_LT(MaxL1UnderRigidMotions(cloud, {}, 50, seed + 100), 1e-4)
        << "seed " << seed;
  }
}

TEST(GoodTest, InvariantUnderRotationOnAPartialView) {
  Rng rng(21);
  const PointCloud view = synthetic::FacingPoints(
      synthetic::SampleMug(0.04, 0.1, 8000, rng), {0.5, 0.3, 0.4});
  EXPECT_LT(MaxL1UnderRigidMotions(view, {}, 50, 22), 1e-4);
}

TEST(GoodTest, BoxAndFrameMoveWithTheObject) {
  Rng rng(3);
  const PointCloud cloud = SampleAsymmetric(3000, rng);
  auto base = ComputeGood(cloud);
  ASSERT_OK(base);
  const Eigen::Matrix3d R = RandomRotation(rng);
  const Eigen::Vector3d t(0.3, -1.2, 0.8);
  auto moved = ComputeGood(Transformed(cloud, R, t));
  ASSERT_OK(moved);
  EXPECT_LT((base->box_dimensions - moved->box_dimensions).norm(), 1e-9);
  EXPECT_LT((R * base->box_center + t - moved->box_center).norm(), 1e-9);
  EXPECT_EQ(base->projection_order, moved->projection_order);
  // transform maps the moved cloud's points to the same object coordinates.
  for (size_t i = 0; i < cloud.size(); i += 97) {
    const Eigen::Vector3d a =
        (base->transform * cloud.points[i].homogeneous()).head<3>();
    const Eigen::Vector3d b =
        (moved->transform * (R * cloud.points[i] + t).homogeneous()).head<3>();
    EXPECT_LT((a - b).norm(), 1e-9);
  }
  // The frame is a proper rotation (right-handed).
  const double det = base->transform.topLeftCorner<3, 3>().determinant();
  EXPECT_NEAR(det, 1.0, 1e-9);
}

TEST(GoodTest, InvariantUnderPointOrder) {
  Rng rng(4);
  PointCloud cloud = SampleAsymmetric(5000, rng);
  auto base = ComputeGood(cloud);
  ASSERT_OK(base);
  for (int i = 0; i < 10; ++i) {
    rng.Shuffle(cloud.points);
    auto shuffled = ComputeGood(cloud);
    ASSERT_OK(shuffled);
    EXPECT_LT(L1Distance(base->histogram, shuffled->histogram), 1e-4);
  }
}

TEST(GoodTest, CloseUnderVoxelDownsampling) {
  Rng rng(5);
  const PointCloud dense = SampleAsymmetric(40000, rng);
  auto base = ComputeGood(dense);
  ASSERT_OK(base);
  // A different object, for scale: the mug.
  auto other = ComputeGood(synthetic::SampleMug(0.04, 0.1, 40000, rng));
  ASSERT_OK(other);
  const double between = L1Distance(base->histogram, other->histogram);
  for (double leaf : {0.003, 0.005}) {
    const PointCloud sparse = VoxelDownsample(dense, leaf);
    ASSERT_LT(sparse.size(), dense.size() / 3);
    auto d = ComputeGood(sparse);
    ASSERT_OK(d);
    const double l1 = L1Distance(base->histogram, d->histogram);
    // Measured 0.43 (3 mm leaf, 6,000 points) and 0.46 (5 mm, 2,100
    // points), mostly the sampling noise of the sparser histograms; the mug
    // is more than 5 times farther.
    EXPECT_LT(l1, 0.6) << "leaf " << leaf;
    EXPECT_LT(l1, between / 5) << "leaf " << leaf;
  }
}

TEST(GoodTest, ProjectionOrderFollowsEntropyThenVariance) {
  Rng rng(6);
  auto d = ComputeGood(SampleAsymmetric(5000, rng));
  ASSERT_OK(d);
  const int plane = 225;
  auto slot = [&](int s) { return d->histogram.data() + s * plane; };
  auto entropy = [&](const float* m) {
    double h = 0;
    for (int i = 0; i < plane; ++i) {
      if (m[i] > 0) h -= m[i] * std::log2(static_cast<double>(m[i]));
    }
    return h;
  };
  auto variance = [&](const float* m) {
    double mu = 0, var = 0;
    for (int i = 0; i < plane; ++i) mu += (i + 1) * static_cast<double>(m[i]);
    for (int i = 0; i < plane; ++i) {
      var += ((i + 1) - mu) * ((i + 1) - mu) * static_cast<double>(m[i]);
    }
    return var;
  };
  EXPECT_GE(entropy(slot(0)), entropy(slot(1)));
  EXPECT_GE(entropy(slot(0)), entropy(slot(2)));
  EXPECT_LE(variance(slot(1)), variance(slot(2)));
}

// The published rule (s_x * s_y on both x and y, z never signed) lets the
// eigen-solver's arbitrary sign through. This documents the measured damage
// next to the default rule on the same shapes and motions.
TEST(GoodTest, PublishedSignRuleIsVisiblyNotInvariant) {
  double published_worst = 0, per_axis_worst = 0, moment_worst = 0;
  for (uint64_t seed : {31u, 32u, 33u}) {
    Rng rng(seed);
    const PointCloud cloud = SampleAsymmetric(5000, rng);
    GoodParams published;
    published.sign_rule = SignRule::kPublished;
    GoodParams per_axis;
    per_axis.sign_rule = SignRule::kPerAxisCount;
    published_worst = std::max(
        published_worst, MaxL1UnderRigidMotions(cloud, published, 50, seed));
    per_axis_worst = std::max(
        per_axis_worst, MaxL1UnderRigidMotions(cloud, per_axis, 50, seed));
    moment_worst =
        std::max(moment_worst, MaxL1UnderRigidMotions(cloud, {}, 50, seed));
  }
  RecordProperty("published_max_l1", std::to_string(published_worst));
  RecordProperty("per_axis_count_max_l1", std::to_string(per_axis_worst));
  RecordProperty("third_moment_max_l1", std::to_string(moment_worst));
  std::printf(
      "max L1 over 150 rigid motions: published %.3f, per-axis count "
      "%.3f, third moment %.6f\n",
      published_worst, per_axis_worst, moment_worst);
  EXPECT_GT(published_worst, 0.5);
  EXPECT_LT(moment_worst, 1e-4);
}

TEST(GoodTest, RejectsBadParams) {
  Rng rng(7);
  const PointCloud cloud = SampleAsymmetric(100, rng);
  GoodParams p;
  p.bins = 0;
  EXPECT_THAT(ComputeGood(cloud, p),
              testing::StatusIs(StatusCode::kInvalidArgument,
                                ::testing::HasSubstr("bins")));
  p.bins = 15;
  p.sign_threshold = -1;
  EXPECT_THAT(ComputeGood(cloud, p),
              testing::StatusIs(StatusCode::kInvalidArgument));
}

TEST(GoodTest, SignRuleNamesRoundTrip) {
  for (SignRule r : {SignRule::kThirdMoment, SignRule::kPerAxisCount,
                     SignRule::kPublished}) {
    EXPECT_EQ(*ParseSignRule(SignRuleName(r)), r);
  }
  EXPECT_THAT(ParseSignRule("maybe"),
              testing::StatusIs(StatusCode::kInvalidArgument));
}

}  // namespace
}  // namespace engram::perception
