#include "models/grasp_scoring.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "common/random.h"
#include "models/grasp_key_points.h"
#include "models/grasp_transfer.h"
#include "tests/testing/gripper_pose.h"
#include "tests/testing/status_matchers.h"
#include "tools/synthetic_shapes.h"

namespace engram::models {
namespace {

using ::engram::testing::Gripper;
using perception::PointCloud;

const Eigen::Vector3d kUp = Eigen::Vector3d::UnitZ();

GraspTemplate WithVariance(std::vector<double> variance) {
  GraspTemplate t;
  t.feature_variance = std::move(variance);
  return t;
}

TEST(KeyPointFeaturesTest, SpinImageThenRadius) {
  EXPECT_EQ(KeyPointFeatures({0.25f, 0.5f}, 0.07),
            (std::vector<double>{0.25, 0.5, 0.07}));
}

TEST(ElevationTest, AngleFromTheTableNormal) {
  EXPECT_DOUBLE_EQ(Elevation(kUp), 0.0);
  EXPECT_DOUBLE_EQ(Elevation(Eigen::Vector3d::UnitX()), M_PI / 2);
  EXPECT_DOUBLE_EQ(Elevation(-kUp), M_PI);
  // Rounding past 1 is clamped, not NaN.
  EXPECT_DOUBLE_EQ(Elevation(Eigen::Vector3d(0.0, 0.0, 1.0 + 1e-15)), 0.0);
}

TEST(FeatureMetricTest, PooledVarianceShrunkTowardsItsMean) {
  const GraspTemplate a = WithVariance({1.0, 3.0});
  const GraspTemplate b = WithVariance({3.0, 9.0});
  const std::vector<std::pair<int64_t, const GraspTemplate*>> both = {{1, &a},
                                                                      {2, &b}};
  // Pooled: (2, 6), mean 4. Half-way shrunk: (3, 5), plus the floor.
  const FeatureMetric metric(both, 0.5, 1.0);
  ASSERT_EQ(metric.dims(), 2u);
  EXPECT_DOUBLE_EQ(metric.inverse_variance()[0], 1.0 / 4.0);
  EXPECT_DOUBLE_EQ(metric.inverse_variance()[1], 1.0 / 6.0);
  // Unshrunk and fully shrunk.
  const FeatureMetric raw(both, 0.0, 1e-8);
  EXPECT_DOUBLE_EQ(raw.inverse_variance()[0], 1.0 / (2.0 + 1e-8));
  EXPECT_DOUBLE_EQ(raw.inverse_variance()[1], 1.0 / (6.0 + 1e-8));
  const FeatureMetric identity(both, 1.0, 0.0);
  EXPECT_DOUBLE_EQ(identity.inverse_variance()[0], 0.25);
  EXPECT_DOUBLE_EQ(identity.inverse_variance()[1], 0.25);
  // sqrt(2^2 / 4 + 3^2 / 6).
  EXPECT_DOUBLE_EQ(metric.Distance({3.0, 4.0}, {1.0, 1.0}), std::sqrt(2.5));
  EXPECT_DOUBLE_EQ(metric.Distance({1.0, 1.0}, {1.0, 1.0}), 0.0);
  // A feature with a larger variance weighs less: the same difference
  // scores better there.
  EXPECT_LT(metric.Distance({1.0, 2.0}, {1.0, 1.0}),
            metric.Distance({2.0, 1.0}, {1.0, 1.0}));
}

TEST(MatchBeforeTest, ScoreThenTemplateThenPoint) {
  EXPECT_TRUE(MatchBefore({0.1, 9, 9}, {0.2, 1, 1}));
  EXPECT_TRUE(MatchBefore({0.1, 1, 9}, {0.1, 2, 1}));
  EXPECT_TRUE(MatchBefore({0.1, 1, 1}, {0.1, 1, 2}));
  EXPECT_FALSE(MatchBefore({0.1, 1, 1}, {0.1, 1, 1}));
}

class KeyPointScorerTest : public ::testing::Test {
 protected:
  KeyPointScorerTest() : rng_(21) {
    object_ = synthetic::SampleAsymmetric(5000, rng_);
  }
  // The cloud index of the point nearest p_W.
  int Nearest(const Eigen::Vector3d& p_W) const {
    int best = 0;
    for (size_t i = 0; i < object_.size(); ++i) {
      if ((object_.points[i] - p_W).norm() <
          (object_.points[static_cast<size_t>(best)] - p_W).norm()) {
        best = static_cast<int>(i);
      }
    }
    return best;
  }
  Rng rng_;
  PointCloud object_;
};

TEST_F(KeyPointScorerTest, TheTaughtKeyPointScoresBestAndSidesNeverMatchTops) {
  // Side grasp on the tower's +x face, approaching along -x.
  const perception::Pose grasp =
      Gripper({0.12, -0.01, 0.065}, -Eigen::Vector3d::UnitX(), kUp);
  auto t = MakeGraspTemplate(object_, kUp, grasp, "side");
  ASSERT_OK(t);
  auto frame = ComputeObjectTableFrame(object_, kUp, {});
  ASSERT_OK(frame);
  const Eigen::Vector3d p_WK = frame->X_WT * t->key_point_T;
  const int key = Nearest(p_WK);
  ASSERT_LT((object_.points[static_cast<size_t>(key)] - p_WK).norm(), 1e-9);
  // The base's -x end: a side as well, but another shape around it.
  const int far_side = Nearest({-0.08, 0.0, 0.02});

  const GraspParams params;
  const std::vector<std::pair<int64_t, const GraspTemplate*>> templates = {
      {7, &*t}};
  KeyPointScorer scorer(object_, frame->X_TW, frame->good.box_center, templates,
                        params);
  std::vector<int> all(object_.size());
  for (size_t i = 0; i < all.size(); ++i) all[i] = static_cast<int>(i);
  std::vector<int> points = CoarseKeyPoints(object_, all, 0.01);
  points.push_back(key);
  points.push_back(far_side);
  ASSERT_OK(scorer.Score(points));
  scorer.SortMatches();
  ASSERT_FALSE(scorer.matches().empty());
  EXPECT_EQ(scorer.candidates_scored(), scorer.matches().size());
  // The gate kept the points whose normals are about as far from vertical
  // as the template's (a side): no top face, fewer than were given.
  EXPECT_LT(scorer.candidates_scored(), points.size());
  const double template_elevation = Elevation(t->key_normal_T);
  for (const KeyPointMatch& m : scorer.matches()) {
    EXPECT_EQ(m.template_id, 7);
    const Eigen::Vector3d n_T =
        frame->X_TW.linear() * scorer.normals()[static_cast<size_t>(m.point)];
    EXPECT_LE(std::abs(Elevation(n_T) - template_elevation),
              params.max_elevation_difference + 1e-12);
  }
  for (int p : points) EXPECT_TRUE(scorer.tried()[static_cast<size_t>(p)]);
  // Normals are estimated only where asked.
  for (size_t i = 0; i < object_.size(); ++i) {
    if (!scorer.tried()[i]) {
      EXPECT_FALSE(scorer.normals()[i].allFinite());
    }
  }

  // The best match lies at the taught key point (within the 1 cm coarse
  // spacing), and the key point itself scores better than the far side.
  const KeyPointMatch& best = scorer.matches().front();
  EXPECT_LT((object_.points[static_cast<size_t>(best.point)] - p_WK).norm(),
            0.01);
  auto score_of = [&](int point) {
    for (const KeyPointMatch& m : scorer.matches()) {
      if (m.point == point) return m.score;
    }
    return std::numeric_limits<double>::infinity();
  };
  const double at_key = score_of(key);
  ASSERT_TRUE(std::isfinite(at_key));
  EXPECT_LT(at_key, score_of(far_side));
  EXPECT_TRUE(std::is_sorted(scorer.matches().begin(), scorer.matches().end(),
                             MatchBefore));
}

TEST_F(KeyPointScorerTest, ATopTemplateFindsNoSideOnlyPoints) {
  // A top grasp onto the tower (its top at z = 0.09), straight down.
  const perception::Pose top =
      Gripper({0.05, -0.01, 0.12}, -kUp, Eigen::Vector3d::UnitX());
  auto t = MakeGraspTemplate(object_, kUp, top, "top");
  ASSERT_OK(t);
  auto frame = ComputeObjectTableFrame(object_, kUp, {});
  ASSERT_OK(frame);
  const std::vector<std::pair<int64_t, const GraspTemplate*>> templates = {
      {3, &*t}};
  KeyPointScorer scorer(object_, frame->X_TW, frame->good.box_center, templates,
                        GraspParams{});
  // The tower's +x face and the base's -x end: sides only.
  ASSERT_OK(scorer.Score(
      {Nearest({0.08, -0.01, 0.065}), Nearest({-0.08, 0.0, 0.02})}));
  EXPECT_TRUE(scorer.matches().empty());
  EXPECT_EQ(scorer.candidates_scored(), 0u);
}

}  // namespace
}  // namespace engram::models
