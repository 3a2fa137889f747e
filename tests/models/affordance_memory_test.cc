#include "models/affordance_memory.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "common/random.h"
#include "tests/testing/status_matchers.h"

namespace engram::models {
namespace {

using ::engram::testing::StatusIs;
using ::testing::HasSubstr;

std::vector<float> RandomVector(Rng& rng, size_t n, double scale = 0.1) {
  std::vector<float> v(n);
  for (float& x : v) x = static_cast<float>(scale * rng.Uniform());
  return v;
}

// The plain loop the memory's matrix arithmetic must agree with.
std::pair<int64_t, double> BruteForceNearest(
    const std::vector<std::pair<int64_t, std::vector<float>>>& stored,
    const std::vector<float>& q) {
  int64_t best_id = -1;
  double best = std::numeric_limits<double>::infinity();
  for (const auto& [id, v] : stored) {
    double d = 0.0;
    for (size_t i = 0; i < q.size(); ++i) {
      const double diff = static_cast<double>(v[i]) - q[i];
      d += diff * diff;
    }
    if (d < best || (d == best && id < best_id)) {
      best = d;
      best_id = id;
    }
  }
  return {best_id, std::sqrt(best)};
}

// Both scans (half precision and float) must give the plain loop's answer.
class NearestTest : public ::testing::TestWithParam<bool> {};

TEST_P(NearestTest, NearestIsTheTrueNearestOnRandomData) {
  Rng rng(5);
  AffordanceParams params;
  params.unknown_threshold = 1e9;
  params.half_precision_scan = GetParam();
  AffordanceMemory memory(params);
  std::vector<std::pair<int64_t, std::vector<float>>> stored;
  for (int i = 0; i < 3000; ++i) {
    const int64_t id = 1000 + 7 * i;
    stored.emplace_back(id, RandomVector(rng, 675));
    ASSERT_OK(
        memory.Teach(id, "a" + std::to_string(i % 5), stored.back().second));
  }
  // Near-duplicates whose distances differ by less than the approximate
  // scan's error: the exact re-scoring must decide.
  const std::vector<float> base = RandomVector(rng, 675);
  for (int j = 0; j < 20; ++j) {
    std::vector<float> v = base;
    v[static_cast<size_t>(j)] += static_cast<float>(1e-6 * (j + 1));
    stored.emplace_back(900000 + j, v);
    ASSERT_OK(memory.Teach(900000 + j, "dup", v));
  }
  // Rows that do not fit a half are always re-scored.
  std::vector<float> huge = RandomVector(rng, 675);
  huge[3] = 1e5f;
  stored.emplace_back(5, huge);
  ASSERT_OK(memory.Teach(5, "huge", huge));
  size_t checks = 0;
  for (int q = 0; q < 200; ++q) {
    std::vector<float> query = q < 150 ? RandomVector(rng, 675) : base;
    if (q >= 150) query[static_cast<size_t>(q - 150) % 20] += 2e-6f;
    if (q == 199) query = huge;
    auto answer = memory.Recognize(query);
    ASSERT_OK(answer);
    const auto [id, distance] = BruteForceNearest(stored, query);
    EXPECT_EQ(answer->nearest_instance, id) << "query " << q;
    EXPECT_NEAR(answer->distance, distance, 1e-12) << "query " << q;
    checks += answer->exact_checks;
  }
  // The approximate pass must rule out nearly every row.
  EXPECT_LT(checks, 200u * 100u);
}

INSTANTIATE_TEST_SUITE_P(Scans, NearestTest, ::testing::Bool(),
                         [](const auto& param_info) {
                           return param_info.param ? "HalfPrecision" : "Float";
                         });

TEST(AffordanceMemoryTest, UnknownWhenFarFromEverything) {
  AffordanceMemory memory({0.25, UnknownRule::kAbsolute});
  ASSERT_OK(memory.Teach(1, "side_grasp", {1.0f, 0.0f, 0.0f, 0.0f}));
  ASSERT_OK(memory.Teach(2, "top_grasp", {0.0f, 1.0f, 0.0f, 0.0f}));

  auto near = memory.Recognize({0.9f, 0.1f, 0.0f, 0.0f});
  ASSERT_OK(near);
  EXPECT_TRUE(near->known);
  EXPECT_EQ(near->affordance, "side_grasp");
  EXPECT_EQ(near->nearest_instance, 1);
  EXPECT_NEAR(near->distance, std::sqrt(0.02), 1e-7);

  auto far = memory.Recognize({0.0f, 0.0f, 1.0f, 0.0f});
  ASSERT_OK(far);
  EXPECT_FALSE(far->known);
  EXPECT_EQ(far->affordance, kUnknownAffordance);
  EXPECT_NEAR(far->distance, std::sqrt(2.0), 1e-7);
  EXPECT_EQ(far->nearest_affordance, "side_grasp");  // tie: smallest id

  // Exactly at the threshold still counts as known.
  AffordanceMemory edge({0.5, UnknownRule::kAbsolute});
  ASSERT_OK(edge.Teach(1, "x", {0.0f, 0.0f}));
  auto at = edge.Recognize({0.5f, 0.0f});
  ASSERT_OK(at);
  EXPECT_TRUE(at->known);
}

TEST(AffordanceMemoryTest, RelativeThresholdScalesWithTheSpreadOfTheMemory) {
  AffordanceParams params;
  params.unknown_rule = UnknownRule::kRelativeToSpread;
  params.relative_threshold = 1.5;
  params.unknown_threshold = 0.25;
  AffordanceMemory memory(params);
  // One affordance only: no spread, the absolute threshold applies.
  ASSERT_OK(memory.Teach(1, "a", {0.0f, 0.0f}));
  EXPECT_EQ(memory.spread(), 0.0);
  EXPECT_EQ(memory.current_threshold(), 0.25);
  // Instances 1 apart from the nearest of another affordance: spread 1.
  ASSERT_OK(memory.Teach(2, "b", {1.0f, 0.0f}));
  ASSERT_OK(memory.Teach(3, "c", {0.0f, 1.0f}));
  EXPECT_DOUBLE_EQ(memory.spread(), 1.0);
  EXPECT_DOUBLE_EQ(memory.current_threshold(), 1.5);
  auto answer = memory.Recognize({-1.2f, 0.0f});
  ASSERT_OK(answer);
  EXPECT_TRUE(answer->known);
  EXPECT_EQ(answer->affordance, "a");
  EXPECT_DOUBLE_EQ(answer->threshold, 1.5);
  auto far = memory.Recognize({-2.0f, -0.5f});
  ASSERT_OK(far);
  EXPECT_FALSE(far->known);

  // The same layout shrunk tenfold gets a tenfold smaller threshold: the
  // rule does not depend on the scale of what has been taught.
  AffordanceMemory small(params);
  ASSERT_OK(small.Teach(1, "a", {0.0f, 0.0f}));
  ASSERT_OK(small.Teach(2, "b", {0.1f, 0.0f}));
  ASSERT_OK(small.Teach(3, "c", {0.0f, 0.1f}));
  EXPECT_NEAR(small.current_threshold(), 0.15, 1e-7);
  auto small_far = small.Recognize({-0.2f, 0.0f});
  ASSERT_OK(small_far);
  EXPECT_FALSE(small_far->known);

  // Another view of an affordance, no nearer to the others than its first
  // one, leaves the spread (a median) where it was.
  ASSERT_OK(memory.Teach(4, "a", {0.0f, -0.05f}));
  EXPECT_DOUBLE_EQ(memory.spread(), 1.0);
  EXPECT_THAT(ValidateParams(
                  AffordanceParams{0.2, UnknownRule::kRelativeToSpread, 0.0}),
              StatusIs(StatusCode::kInvalidArgument,
                       ::testing::HasSubstr("relative_threshold")));
}

TEST(AffordanceMemoryTest, RelativeSpreadIsRepairedWhenInstancesAreForgotten) {
  AffordanceParams params;
  params.unknown_rule = UnknownRule::kRelativeToSpread;
  AffordanceMemory memory(params);
  Rng rng(5);
  std::vector<std::vector<float>> rows;
  for (int64_t id = 1; id <= 30; ++id) {
    std::vector<float> v(8);
    for (float& x : v) x = static_cast<float>(rng.Uniform());
    rows.push_back(v);
    ASSERT_OK(memory.Teach(id, "aff" + std::to_string(id % 4), v));
  }
  ASSERT_OK(memory.ForgetInstance(7));
  EXPECT_EQ(memory.ForgetAffordance("aff2"), 8u);
  // A memory built from scratch with what is left has the same spread.
  AffordanceMemory fresh(params);
  for (int64_t id = 1; id <= 30; ++id) {
    if (id == 7 || id % 4 == 2) continue;
    ASSERT_OK(fresh.Teach(id, "aff" + std::to_string(id % 4),
                          rows[static_cast<size_t>(id - 1)]));
  }
  EXPECT_GT(fresh.spread(), 0.0);
  EXPECT_DOUBLE_EQ(memory.spread(), fresh.spread());
  EXPECT_DOUBLE_EQ(memory.current_threshold(), fresh.current_threshold());
}

TEST(AffordanceMemoryTest, SpreadIsTheMedianOverTheSampleOfStoredInstances) {
  AffordanceParams params;
  params.unknown_rule = UnknownRule::kRelativeToSpread;
  params.spread_sample = 5;
  AffordanceMemory memory(params);
  Rng rng(9);
  std::map<int64_t, std::pair<std::string, std::vector<float>>> rows;
  for (int64_t id = 1; id <= 40; ++id) {
    std::vector<float> v(6);
    for (float& x : v) x = static_cast<float>(rng.Uniform());
    rows[id] = {"aff" + std::to_string(id % 3), v};
    ASSERT_OK(memory.Teach(id, rows[id].first, v));
  }
  // Storage order is teaching order until a removal swaps the last row in.
  ASSERT_OK(memory.ForgetInstance(2));
  std::vector<int64_t> order;
  for (int64_t id = 1; id <= 40; ++id) order.push_back(id);
  order[1] = 40;  // row 1 now holds the last instance
  order.pop_back();
  // The expected spread: the lower median, over the first 5 rows, of each
  // one's nearest instance of another affordance among all 39.
  std::vector<double> nearest;
  for (size_t r = 0; r < 5; ++r) {
    const auto& [label, v] = rows[order[r]];
    double best = std::numeric_limits<double>::infinity();
    for (int64_t other : order) {
      if (rows[other].first == label) continue;
      double d = 0;
      for (size_t j = 0; j < v.size(); ++j) {
        const double e = static_cast<double>(v[j]) - rows[other].second[j];
        d += e * e;
      }
      best = std::min(best, d);
    }
    nearest.push_back(std::sqrt(best));
  }
  std::sort(nearest.begin(), nearest.end());
  EXPECT_NEAR(memory.spread(), nearest[2], 1e-9);
  EXPECT_NEAR(memory.current_threshold(), nearest[2], 1e-9);
}

TEST(AffordanceMemoryTest, ListAndForget) {
  AffordanceMemory memory;
  ASSERT_OK(memory.Teach(10, "top", {1.0f, 0.0f}));
  ASSERT_OK(memory.Teach(11, "side", {0.0f, 1.0f}));
  ASSERT_OK(memory.Teach(12, "top", {0.9f, 0.1f}));
  ASSERT_OK(memory.Teach(13, "handle", {0.5f, 0.5f}));
  EXPECT_EQ(memory.Affordances(), (std::vector<std::pair<std::string, size_t>>{
                                      {"handle", 1}, {"side", 1}, {"top", 2}}));
  ASSERT_OK(memory.ForgetInstance(11));
  EXPECT_THAT(memory.ForgetInstance(11), StatusIs(StatusCode::kNotFound));
  EXPECT_EQ(memory.ForgetAffordance("top"), 2u);
  EXPECT_EQ(memory.ForgetAffordance("top"), 0u);
  EXPECT_EQ(memory.size(), 1u);
  EXPECT_EQ(memory.Instances(),
            (std::vector<std::pair<int64_t, std::string>>{{13, "handle"}}));
  auto answer = memory.Recognize({1.0f, 0.0f});
  ASSERT_OK(answer);
  EXPECT_EQ(answer->nearest_instance, 13);
  // Ids of forgotten instances may be reused.
  EXPECT_OK(memory.Teach(11, "side", {0.0f, 1.0f}));
}

TEST(AffordanceMemoryTest, BadInputIsAnErrorNamingTheProblem) {
  AffordanceMemory memory;
  EXPECT_THAT(memory.Recognize({1.0f}),
              StatusIs(StatusCode::kFailedPrecondition));
  EXPECT_THAT(memory.Teach(1, "", {1.0f}),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("empty")));
  EXPECT_THAT(memory.Teach(1, "Unknown", {1.0f}),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("reserved")));
  EXPECT_THAT(memory.Teach(1, "a", {}),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("empty")));
  EXPECT_THAT(memory.Teach(1, "a", {INFINITY}),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("[0]")));
  ASSERT_OK(memory.Teach(1, "a", {1.0f, 2.0f}));
  EXPECT_THAT(memory.Teach(1, "b", {1.0f, 2.0f}),
              StatusIs(StatusCode::kAlreadyExists, HasSubstr("1")));
  EXPECT_THAT(memory.Teach(2, "b", {1.0f}),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("2")));
  EXPECT_THAT(memory.Recognize({1.0f, NAN}),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("[1]")));
  EXPECT_EQ(memory.size(), 1u);
  EXPECT_THAT(
      ValidateParams(AffordanceParams{-1.0}),
      StatusIs(StatusCode::kInvalidArgument, HasSubstr("unknown_threshold")));
}

}  // namespace
}  // namespace engram::models
