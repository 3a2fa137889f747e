// The simulated teacher (docs/design.md section 9) against scripted fake
// learners: each test pins one rule of the protocol with hand-computed numbers.
#include "tools/eval/simulated_teacher.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <map>
#include <set>

#include "tests/testing/status_matchers.h"

namespace engram::eval {
namespace {

using ::testing::HasSubstr;

// Categories "c0", "c1", ... with `views[i]` views each; view ids are
// consecutive.
TeacherDataset MakeDataset(const std::vector<int>& views) {
  TeacherDataset d;
  ViewId next = 0;
  for (size_t c = 0; c < views.size(); ++c) {
    d.categories.push_back("c" + std::to_string(c));
    d.views.emplace_back();
    for (int v = 0; v < views[c]; ++v) d.views.back().push_back(next++);
  }
  return d;
}

// Answers right or wrong as its script says for the k-th ask (1-based);
// asks past the script's end use `otherwise`.
class ScriptedLearner : public Learner {
 public:
  ScriptedLearner(const TeacherDataset& d, std::vector<bool> script,
                  bool otherwise)
      : script_(std::move(script)), otherwise_(otherwise) {
    for (size_t c = 0; c < d.categories.size(); ++c) {
      for (ViewId v : d.views[c]) truth_[v] = d.categories[c];
    }
  }
  Status Teach(ViewId view, const std::string& category) override {
    EXPECT_EQ(truth_.at(view), category);
    EXPECT_TRUE(seen_.insert(view).second) << "view " << view << " reused";
    taught_categories_.insert(category);
    ++teaches_;
    return OkStatus();
  }
  Status Correct(ViewId view, const std::string& category) override {
    EXPECT_EQ(truth_.at(view), category);
    EXPECT_FALSE(last_answer_right_) << "corrected a right answer";
    ++corrections_;
    return OkStatus();
  }
  StatusOr<std::string> Ask(ViewId view) override {
    EXPECT_TRUE(seen_.insert(view).second) << "view " << view << " reused";
    EXPECT_TRUE(taught_categories_.count(truth_.at(view)))
        << "asked about a category not introduced";
    const size_t k = asks_++;
    last_answer_right_ = k < script_.size() ? script_[k] : otherwise_;
    return last_answer_right_ ? truth_.at(view) : std::string("wrong");
  }
  int teaches_ = 0;
  int corrections_ = 0;
  size_t asks_ = 0;

 private:
  std::map<ViewId, std::string> truth_;
  std::set<ViewId> seen_;
  std::set<std::string> taught_categories_;
  std::vector<bool> script_;
  bool otherwise_;
  bool last_answer_right_ = false;
};

constexpr bool W = false;
constexpr bool C = true;

TEST(SimulatedTeacherTest, WindowIsThreeNAndEveryMetricMatchesHandComputation) {
  // Three categories. Block n = 2 (window 6): W W W W C C C C C. Over the
  // window the accuracy first exceeds 0.67 at k = 9 (5/6); k = 8 gives
  // 4/6 = 0.667, not above; over all answers it would take k = 13. Block
  // n = 3: all right, k = 3 breaks (every category asked once).
  const TeacherDataset d = MakeDataset({50, 50, 50});
  ScriptedLearner learner(d, {W, W, W, W, C, C, C, C, C}, C);
  auto r = RunSimulatedTeacher(d, learner, TeacherParams{});
  ASSERT_OK(r);
  ASSERT_EQ(r->introductions.size(), 3u);
  EXPECT_EQ(r->introductions[0].after_asks, 0);
  EXPECT_EQ(r->introductions[1].after_asks, 0);
  EXPECT_EQ(r->introductions[2].after_asks, 9);
  EXPECT_NEAR(r->iterations[7].protocol_accuracy, 4.0 / 6, 1e-12);
  EXPECT_NEAR(r->iterations[8].protocol_accuracy, 5.0 / 6, 1e-12);
  // k < 3n: the accuracy is over all answers since the introduction.
  EXPECT_NEAR(r->iterations[4].protocol_accuracy, 1.0 / 5, 1e-12);
  EXPECT_EQ(r->stop, StopReason::kLackOfData);
  EXPECT_TRUE(r->all_learned);
  EXPECT_EQ(r->qci, 12);
  EXPECT_EQ(r->tlc, 3);
  EXPECT_EQ(r->corrections, 4);
  EXPECT_EQ(learner.corrections_, 4);
  EXPECT_EQ(r->stored_views, 13);
  EXPECT_NEAR(r->aic, 13.0 / 3, 1e-12);
  EXPECT_NEAR(r->gca, 8.0 / 12, 1e-12);
  ASSERT_EQ(r->recorded_accuracies.size(), 2u);
  EXPECT_NEAR(r->recorded_accuracies[0], 5.0 / 6, 1e-12);
  EXPECT_NEAR(r->recorded_accuracies[1], 1.0, 1e-12);
  EXPECT_NEAR(r->apa, (5.0 / 6 + 1.0) / 2, 1e-12);
  EXPECT_EQ(learner.teaches_, 9);
}

TEST(SimulatedTeacherTest, ThresholdIsStrict) {
  // tau = 0.5, n = 2: k = 2 gives exactly 0.5 (no break), k = 3 gives 2/3.
  const TeacherDataset d = MakeDataset({20, 20, 20});
  ScriptedLearner learner(d, {C, W, C}, C);
  TeacherParams p;
  p.threshold = 0.5;
  auto r = RunSimulatedTeacher(d, learner, p);
  ASSERT_OK(r);
  ASSERT_EQ(r->introductions.size(), 3u);
  EXPECT_EQ(r->introductions[2].after_asks, 3);
}

TEST(SimulatedTeacherTest, IntroducesOnlyAfterEveryKnownCategoryWasAsked) {
  // A learner that is always right crosses the threshold at the first
  // answer, but the next category comes only after n asks: introductions
  // after 0, 0, 2, 5, 9, 14 asks.
  const TeacherDataset d = MakeDataset({30, 30, 30, 30, 30, 30});
  ScriptedLearner learner(d, {}, C);
  auto r = RunSimulatedTeacher(d, learner, TeacherParams{});
  ASSERT_OK(r);
  std::vector<int> after;
  for (const auto& i : r->introductions) after.push_back(i.after_asks);
  EXPECT_EQ(after, (std::vector<int>{0, 0, 2, 5, 9, 14}));
  // In each block every known category is asked exactly once, in turn.
  size_t it = 0;
  for (size_t b = 1; b < r->introductions.size(); ++b) {
    const int n = r->introductions[b].known_categories;
    std::set<std::string> asked;
    for (int k = 0; k < n; ++k) asked.insert(r->iterations[it++].category);
    EXPECT_EQ(asked.size(), static_cast<size_t>(n));
  }
  EXPECT_EQ(r->qci, 20);
  EXPECT_TRUE(r->all_learned);
}

TEST(SimulatedTeacherTest, BreakpointAfterOneHundredAsksWithoutSuccess) {
  const TeacherDataset d = MakeDataset({200, 200, 200});
  ScriptedLearner learner(d, {}, W);
  auto r = RunSimulatedTeacher(d, learner, TeacherParams{});
  ASSERT_OK(r);
  EXPECT_EQ(r->stop, StopReason::kBreakpoint);
  EXPECT_EQ(r->qci, 100);
  EXPECT_EQ(r->tlc, 2);
  EXPECT_FALSE(r->all_learned);
  EXPECT_EQ(r->gca, 0.0);
  ASSERT_EQ(r->recorded_accuracies.size(), 1u);
  EXPECT_EQ(r->recorded_accuracies[0], 0.0);
}

TEST(SimulatedTeacherTest, BreakpointCountsFromTheLastSuccess) {
  // The first answer is right (s = 1 > tau, but k < n so no introduction);
  // then 100 wrong answers are needed after it: the run stops at k = 101.
  const TeacherDataset d = MakeDataset({200, 200, 200});
  ScriptedLearner learner(d, {C}, W);
  auto r = RunSimulatedTeacher(d, learner, TeacherParams{});
  ASSERT_OK(r);
  EXPECT_EQ(r->stop, StopReason::kBreakpoint);
  EXPECT_EQ(r->qci, 101);
}

TEST(SimulatedTeacherTest, BreakpointWaitsForMoreThanThreeNAsks) {
  // 40 categories learned at once, then always wrong with n = 41 (3n =
  // 123 > 100): the breakpoint needs k > 123.
  std::vector<int> sizes(41, 300);
  const TeacherDataset d = MakeDataset(sizes);
  int right = 0;
  for (int n = 2; n <= 40; ++n) right += n;
  ScriptedLearner learner(d, std::vector<bool>(static_cast<size_t>(right), C),
                          W);
  auto r = RunSimulatedTeacher(d, learner, TeacherParams{});
  ASSERT_OK(r);
  EXPECT_EQ(r->stop, StopReason::kBreakpoint);
  EXPECT_EQ(r->tlc, 41);
  EXPECT_EQ(r->qci, right + 124);
}

TEST(SimulatedTeacherTest, LackOfDataStopsTheRun) {
  // Always wrong; category c0 or c1 (whichever is shuffled first) has 5
  // views: 3 taught, so it runs dry at its third ask.
  const TeacherDataset d = MakeDataset({5, 5, 50});
  TeacherParams p;
  for (p.seed = 1; p.seed < 50; ++p.seed) {
    ScriptedLearner l(d, {}, W);
    auto r = RunSimulatedTeacher(d, l, p);
    ASSERT_OK(r);
    if (r->category_order[0] != "c2" && r->category_order[1] != "c2") {
      EXPECT_EQ(r->stop, StopReason::kLackOfData);
      EXPECT_FALSE(r->all_learned);
      EXPECT_EQ(r->qci, 4);
      EXPECT_EQ(r->tlc, 2);
      ASSERT_EQ(r->recorded_accuracies.size(), 1u);
      EXPECT_EQ(r->apa, 0.0);
      return;
    }
  }
  FAIL() << "no seed put c0 and c1 first";
}

TEST(SimulatedTeacherTest, AllCategoriesLearnedIsLackOfData) {
  const TeacherDataset d = MakeDataset({10, 10, 10, 10});
  ScriptedLearner learner(d, {}, C);
  auto r = RunSimulatedTeacher(d, learner, TeacherParams{});
  ASSERT_OK(r);
  EXPECT_EQ(r->stop, StopReason::kLackOfData);
  EXPECT_TRUE(r->all_learned);
  EXPECT_EQ(r->tlc, 4);
  EXPECT_EQ(r->gca, 1.0);
  EXPECT_EQ(r->apa, 1.0);
  EXPECT_EQ(StopReasonName(r->stop), "lack of data");
}

TEST(SimulatedTeacherTest, SameSeedSameExperimentOtherSeedOtherOrder) {
  const TeacherDataset d = MakeDataset({20, 20, 20, 20, 20, 20, 20, 20});
  std::vector<bool> script;
  for (int i = 0; i < 300; ++i) script.push_back(i % 3 != 0);
  auto run = [&](uint64_t seed) {
    ScriptedLearner l(d, script, C);
    TeacherParams p;
    p.seed = seed;
    return RunSimulatedTeacher(d, l, p);
  };
  auto a = run(7), b = run(7), c = run(8);
  ASSERT_OK(a);
  ASSERT_OK(b);
  ASSERT_OK(c);
  EXPECT_EQ(a->category_order, b->category_order);
  ASSERT_EQ(a->iterations.size(), b->iterations.size());
  for (size_t i = 0; i < a->iterations.size(); ++i) {
    EXPECT_EQ(a->iterations[i].view, b->iterations[i].view);
  }
  EXPECT_NE(a->category_order, c->category_order);
}

class FailingLearner : public Learner {
 public:
  Status Teach(ViewId, const std::string&) override { return OkStatus(); }
  StatusOr<std::string> Ask(ViewId) override {
    return UnavailableError("server went away");
  }
};

TEST(SimulatedTeacherTest, LearnerErrorsStopTheExperiment) {
  const TeacherDataset d = MakeDataset({10, 10});
  FailingLearner learner;
  EXPECT_THAT(RunSimulatedTeacher(d, learner, TeacherParams{}),
              testing::StatusIs(StatusCode::kUnavailable,
                                HasSubstr("server went away")));
}

TEST(SimulatedTeacherTest, RejectsBadDatasetsAndParams) {
  FailingLearner learner;
  EXPECT_THAT(RunSimulatedTeacher(MakeDataset({10}), learner, {}),
              testing::StatusIs(StatusCode::kInvalidArgument,
                                HasSubstr("at least 2 categories")));
  EXPECT_THAT(RunSimulatedTeacher(MakeDataset({10, 0}), learner, {}),
              testing::StatusIs(StatusCode::kInvalidArgument,
                                HasSubstr("'c1' has no views")));
  TeacherDataset dup = MakeDataset({2, 2});
  dup.views[1][0] = dup.views[0][0];
  EXPECT_THAT(RunSimulatedTeacher(dup, learner, {}),
              testing::StatusIs(StatusCode::kInvalidArgument,
                                HasSubstr("listed twice")));
  TeacherParams p;
  p.threshold = 1.0;
  EXPECT_THAT(
      RunSimulatedTeacher(MakeDataset({2, 2}), learner, p),
      testing::StatusIs(StatusCode::kInvalidArgument, HasSubstr("threshold")));
}

TEST(SimulatedTeacherTest, SummaryHasMeanAndSampleStd) {
  std::vector<ExperimentResult> runs(2);
  runs[0].qci = 10;
  runs[1].qci = 20;
  runs[0].stop = StopReason::kBreakpoint;
  runs[1].all_learned = true;
  const ExperimentSummary s = Summarize(runs);
  EXPECT_EQ(s.qci.mean, 15.0);
  EXPECT_NEAR(s.qci.std, std::sqrt(50.0), 1e-12);
  EXPECT_EQ(s.breakpoint, 1);
  EXPECT_EQ(s.lack_of_data, 1);
  EXPECT_EQ(s.all_learned, 1);
}

}  // namespace
}  // namespace engram::eval
