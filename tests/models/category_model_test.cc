#include "models/category_model.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "common/random.h"
#include "tests/testing/status_matchers.h"

namespace engram::models {
namespace {

using ::engram::testing::StatusIs;
using ::testing::HasSubstr;

// A GOOD-like random histogram: three projections of `bins_per_projection`
// values, each summing to 1, sparse like real views.
std::vector<float> RandomHistogram(Rng& rng, size_t bins_per_projection) {
  std::vector<float> h(3 * bins_per_projection, 0.0f);
  for (size_t p = 0; p < 3; ++p) {
    double sum = 0.0;
    for (size_t i = 0; i < bins_per_projection; ++i) {
      const double v = rng.Uniform() < 0.4 ? rng.Uniform() : 0.0;
      h[p * bins_per_projection + i] = static_cast<float>(v);
      sum += v;
    }
    if (sum == 0.0) {
      h[p * bins_per_projection] = 1.0f;
      sum = 1.0;
    }
    for (size_t i = 0; i < bins_per_projection; ++i) {
      h[p * bins_per_projection + i] =
          static_cast<float>(h[p * bins_per_projection + i] / sum);
    }
  }
  return h;
}

// docs/design.md section 4 by hand. Point-count mode, descriptors of 3 bins, 4
// points each:
//   A1 = (2, 1, 1), A2 = (3, 1, 0)  =>  N_A = 2, a_A = (5, 2, 1)
//   B1 = (0, 1, 3)                  =>  N_B = 1, a_B = (0, 1, 3)
//   N = 3; P(A) = 2/3, P(B) = 1/3
//   P(x_i|A) = (a_Ai + 1) / sum_j (a_Aj + 1) = (6, 3, 2) / 11
//   P(x_i|B) = (1, 2, 4) / 7
// Query (1, 1, 0) (histogram (0.5, 0.5, 0) of 2 points):
//   score_A = log(2/3) + log(6/11) + log(3/11)
//   score_B = log(1/3) + log(1/7) + log(2/7)
//   posterior_A = e^score_A / (e^score_A + e^score_B).
TEST(CategoryModelTest, HandComputedExampleChecksEveryFormula) {
  CategoryModel model({CountMode::kPointCounts});
  ASSERT_OK(model.Teach("A", {0.5f, 0.25f, 0.25f}, 4));
  ASSERT_OK(model.Teach("B", {0.0f, 0.25f, 0.75f}, 4));
  ASSERT_OK(model.Teach("A", {0.75f, 0.25f, 0.0f}, 4));

  EXPECT_EQ(model.TotalViews(), 3u);
  EXPECT_EQ(model.ViewCount("A"), 2u);
  EXPECT_EQ(model.ViewCount("B"), 1u);
  const auto state = model.ExportState();
  ASSERT_EQ(state.size(), 2u);
  EXPECT_EQ(state[0].name, "A");
  EXPECT_EQ(state[0].accumulators, (std::vector<double>{5, 2, 1}));
  EXPECT_EQ(state[1].name, "B");
  EXPECT_EQ(state[1].accumulators, (std::vector<double>{0, 1, 3}));

  auto result = model.Classify({0.5f, 0.5f, 0.0f}, 2);
  ASSERT_OK(result);
  const double score_a =
      std::log(2.0 / 3.0) + std::log(6.0 / 11.0) + std::log(3.0 / 11.0);
  const double score_b =
      std::log(1.0 / 3.0) + std::log(1.0 / 7.0) + std::log(2.0 / 7.0);
  const double posterior_a =
      std::exp(score_a) / (std::exp(score_a) + std::exp(score_b));
  EXPECT_EQ(result->category, "A");  // the argmax
  ASSERT_EQ(result->scores.size(), 2u);
  EXPECT_EQ(result->scores[0].category, "A");
  EXPECT_NEAR(result->scores[0].log_likelihood, score_a, 1e-12);
  EXPECT_NEAR(result->scores[1].log_likelihood, score_b, 1e-12);
  EXPECT_NEAR(result->scores[0].posterior, posterior_a, 1e-12);
  EXPECT_NEAR(result->scores[1].posterior, 1.0 - posterior_a, 1e-12);
  EXPECT_NEAR(result->scores[0].posterior + result->scores[1].posterior, 1.0,
              1e-15);

  // The query (0, 1, 3) of 4 points favours B despite its smaller prior:
  //   score_A = log(2/3) + log(3/11) + 3 log(2/11)
  //   score_B = log(1/3) + log(2/7) + 3 log(4/7).
  auto b = model.Classify({0.0f, 0.25f, 0.75f}, 4);
  ASSERT_OK(b);
  EXPECT_EQ(b->category, "B");
  EXPECT_NEAR(
      b->scores[0].log_likelihood,
      std::log(1.0 / 3.0) + std::log(2.0 / 7.0) + 3.0 * std::log(4.0 / 7.0),
      1e-12);
  EXPECT_NEAR(
      b->scores[1].log_likelihood,
      std::log(2.0 / 3.0) + std::log(3.0 / 11.0) + 3.0 * std::log(2.0 / 11.0),
      1e-12);
}

TEST(CategoryModelTest, CountModesScaleTheContribution) {
  const std::vector<float> h{0.5f, 0.25f, 0.25f};
  CategoryModel counts({CountMode::kPointCounts});
  CategoryModel scaled({CountMode::kScaledMass, 10.0});
  CategoryModel normalized({CountMode::kNormalized});
  ASSERT_OK(counts.Teach("c", h, 8));
  ASSERT_OK(scaled.Teach("c", h, 8));
  ASSERT_OK(normalized.Teach("c", h, 8));
  EXPECT_EQ(counts.ExportState()[0].accumulators,
            (std::vector<double>{4, 2, 2}));
  EXPECT_EQ(scaled.ExportState()[0].accumulators,
            (std::vector<double>{5, 2.5, 2.5}));
  EXPECT_EQ(normalized.ExportState()[0].accumulators,
            (std::vector<double>{0.5, 0.25, 0.25}));
  // Only point counts need the point count.
  EXPECT_THAT(counts.Teach("c", h, 0),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("points_used")));
  EXPECT_OK(normalized.Teach("c", h, 0));
}

TEST(CategoryModelTest, TeachingOneViewUpdatesOnlyItsCategory) {
  Rng rng(7);
  CategoryModel model;
  for (int k = 0; k < 8; ++k) {
    for (int v = 0; v < 3; ++v) {
      ASSERT_OK(model.Teach("cat" + std::to_string(k), RandomHistogram(rng, 25),
                            500 + 10 * k));
    }
  }
  const std::vector<float> query = RandomHistogram(rng, 25);
  auto before_state = model.ExportState();
  auto before = model.Classify(query, 700);
  ASSERT_OK(before);

  ASSERT_OK(model.Teach("cat3", RandomHistogram(rng, 25), 640));
  auto after_state = model.ExportState();
  auto after = model.Classify(query, 700);
  ASSERT_OK(after);

  ASSERT_EQ(before_state.size(), after_state.size());
  for (size_t k = 0; k < before_state.size(); ++k) {
    if (before_state[k].name == "cat3") {
      EXPECT_EQ(after_state[k].views, before_state[k].views + 1);
      EXPECT_NE(after_state[k].accumulators, before_state[k].accumulators);
    } else {
      EXPECT_EQ(after_state[k].views, before_state[k].views);
      EXPECT_EQ(after_state[k].accumulators, before_state[k].accumulators);
    }
  }
  // Every other category's score moves only by its prior: log(N / (N + 1)).
  const double prior_shift = std::log(24.0 / 25.0);
  for (const CategoryScore& a : after->scores) {
    if (a.category == "cat3") continue;
    for (const CategoryScore& b : before->scores) {
      if (b.category != a.category) continue;
      EXPECT_NEAR(a.log_likelihood - b.log_likelihood, prior_shift, 1e-9)
          << a.category;
    }
  }
}

TEST(CategoryModelTest, PosteriorsSumToOneAndAreSorted) {
  Rng rng(11);
  for (CountMode mode : {CountMode::kPointCounts, CountMode::kScaledMass,
                         CountMode::kNormalized}) {
    CategoryModel model({mode});
    for (int k = 0; k < 30; ++k) {
      ASSERT_OK(model.Teach("c" + std::to_string(k % 12),
                            RandomHistogram(rng, 49), 300 + 7 * k));
    }
    for (int q = 0; q < 20; ++q) {
      auto result = model.Classify(RandomHistogram(rng, 49), 800);
      ASSERT_OK(result);
      ASSERT_EQ(result->scores.size(), 12u);
      double sum = 0.0;
      for (size_t i = 0; i < result->scores.size(); ++i) {
        sum += result->scores[i].posterior;
        EXPECT_GE(result->scores[i].posterior, 0.0);
        if (i > 0) {
          EXPECT_GE(result->scores[i - 1].posterior,
                    result->scores[i].posterior);
        }
      }
      EXPECT_NEAR(sum, 1.0, 1e-12) << CountModeName(mode);
      EXPECT_EQ(result->category, result->scores[0].category);
    }
  }
}

TEST(CategoryModelTest, StateRestoredAnswersBitIdentically) {
  Rng rng(3);
  for (CountMode mode : {CountMode::kPointCounts, CountMode::kScaledMass,
                         CountMode::kNormalized}) {
    CategoryModel model({mode, 750.0});
    for (int v = 0; v < 120; ++v) {
      ASSERT_OK(model.Teach("c" + std::to_string(rng.Below(25)),
                            RandomHistogram(rng, 75), 200 + rng.Below(3000)));
    }
    // Forgetting moves rows around inside the model; answers must not care.
    ASSERT_OK(model.Forget("c4"));
    ASSERT_OK(model.Forget("c17"));
    auto restored =
        CategoryModel::FromState(model.params(), model.ExportState());
    ASSERT_OK(restored);
    EXPECT_EQ(restored->Categories(), model.Categories());
    EXPECT_EQ(restored->TotalViews(), model.TotalViews());
    for (int q = 0; q < 100; ++q) {
      const auto query = RandomHistogram(rng, 75);
      const size_t points = 100 + rng.Below(4000);
      auto a = model.Classify(query, points);
      auto b = restored->Classify(query, points);
      ASSERT_OK(a);
      ASSERT_OK(b);
      ASSERT_EQ(a->category, b->category);
      ASSERT_EQ(a->scores.size(), b->scores.size());
      for (size_t i = 0; i < a->scores.size(); ++i) {
        EXPECT_EQ(a->scores[i].category, b->scores[i].category);
        EXPECT_EQ(a->scores[i].posterior, b->scores[i].posterior);
        EXPECT_EQ(a->scores[i].log_likelihood, b->scores[i].log_likelihood);
      }
    }
  }
}

TEST(CategoryModelTest, ForgetRemovesOnlyThatCategory) {
  CategoryModel model;
  ASSERT_OK(model.Teach("mug", {0.5f, 0.5f}, 10));
  ASSERT_OK(model.Teach("bowl", {1.0f, 0.0f}, 10));
  ASSERT_OK(model.Teach("mug", {0.5f, 0.5f}, 10));
  ASSERT_OK(model.Forget("mug"));
  EXPECT_EQ(model.Categories(), std::vector<std::string>{"bowl"});
  EXPECT_EQ(model.TotalViews(), 1u);
  EXPECT_EQ(model.ViewCount("mug"), 0u);
  auto result = model.Classify({0.5f, 0.5f}, 10);
  ASSERT_OK(result);
  EXPECT_EQ(result->category, "bowl");
  EXPECT_EQ(result->scores[0].posterior, 1.0);
  EXPECT_THAT(model.Forget("mug"), StatusIs(StatusCode::kNotFound));
  // Once empty, a new descriptor length is accepted.
  ASSERT_OK(model.Forget("bowl"));
  EXPECT_EQ(model.descriptor_length(), 0u);
  EXPECT_OK(model.Teach("cup", {0.2f, 0.3f, 0.5f}, 10));
}

TEST(CategoryModelTest, BadInputIsAnErrorNamingTheProblem) {
  CategoryModel model;
  EXPECT_THAT(model.Classify({1.0f}, 1),
              StatusIs(StatusCode::kFailedPrecondition));
  EXPECT_THAT(model.Teach("", {1.0f}, 1),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("name")));
  EXPECT_THAT(model.Teach("a", {}, 1),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("empty")));
  EXPECT_THAT(model.Teach("a", {0.5f, NAN}, 1),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("[1]")));
  EXPECT_THAT(model.Teach("a", {0.5f, -0.5f}, 1),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("[1]")));
  ASSERT_OK(model.Teach("a", {0.5f, 0.5f}, 2));
  EXPECT_THAT(model.Teach("a", {1.0f}, 2),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("2")));
  EXPECT_THAT(model.Classify({1.0f, 0.0f, 0.0f}, 2),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("3 values")));
  // A failed teach changes nothing.
  EXPECT_EQ(model.TotalViews(), 1u);
  EXPECT_EQ(model.Categories(), std::vector<std::string>{"a"});
}

TEST(CategoryModelTest, FromStateRejectsInconsistentState) {
  const CategoryModelParams params;
  using State = CategoryModel::CategoryState;
  EXPECT_THAT(CategoryModel::FromState(
                  params, {State{"a", 1, {1, 2}}, State{"a", 1, {1, 2}}}),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("twice")));
  EXPECT_THAT(CategoryModel::FromState(params, {State{"a", 0, {1, 2}}}),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("no views")));
  EXPECT_THAT(CategoryModel::FromState(
                  params, {State{"a", 1, {1, 2}}, State{"b", 1, {1}}}),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("'b'")));
  EXPECT_THAT(CategoryModel::FromState(params, {State{"a", 1, {1, -2}}}),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("negative")));
  EXPECT_THAT(CategoryModel::FromState({CountMode::kScaledMass, 0.0}, {}),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("scaled_mass")));
  auto empty = CategoryModel::FromState(params, {});
  ASSERT_OK(empty);
  EXPECT_EQ(empty->TotalViews(), 0u);
}

TEST(CategoryModelTest, CountModeNamesRoundTrip) {
  for (CountMode mode : {CountMode::kPointCounts, CountMode::kScaledMass,
                         CountMode::kNormalized}) {
    auto parsed = ParseCountMode(CountModeName(mode));
    ASSERT_OK(parsed);
    EXPECT_EQ(*parsed, mode);
  }
  EXPECT_THAT(ParseCountMode("counts"),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("counts")));
}

}  // namespace
}  // namespace engram::models
