// engram_eval beyond the protocol: dataset layouts, descriptor specs and
// caching, the learners, the reports, and an end-to-end run on generated
// data (the same seed gives the same results).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "tests/testing/shared_data.h"
#include "tests/testing/status_matchers.h"
#include "tests/testing/temp_dir.h"
#include "tools/datagen/dataset.h"
#include "tools/eval/affordance_threshold.h"
#include "tools/eval/features.h"
#include "tools/eval/learners.h"
#include "tools/eval/report.h"
#include "tools/eval/simulated_teacher.h"
#include "tools/eval/view_index.h"

namespace engram::eval {
namespace {

namespace fs = std::filesystem;
using ::engram::testing::TempDir;
using ::testing::ElementsAre;
using ::testing::HasSubstr;

void Touch(const fs::path& p) {
  fs::create_directories(p.parent_path());
  std::ofstream(p) << "x";
}

TEST(ViewIndexTest, FlatLayoutCategoriesMayContainUnderscores) {
  EXPECT_EQ(*FlatCategoryOf("coffee_mug_2_1_122.pcd"), "coffee_mug");
  EXPECT_EQ(*FlatCategoryOf("ball_1_1_1.pcd"), "ball");
  EXPECT_THAT(FlatCategoryOf("mug_a_1_1.pcd"),
              testing::StatusIs(StatusCode::kInvalidArgument,
                                HasSubstr("CATEGORY_INSTANCE_SEQ_FRAME")));
  EXPECT_THAT(FlatCategoryOf("1_1_1.pcd"),
              testing::StatusIs(StatusCode::kInvalidArgument));
  TempDir dir;
  for (const char* f : {"food_can_1_1_1.pcd", "food_can_2_1_7.pcd",
                        "bowl_1_1_1.pcd", "notes.txt"}) {
    Touch(fs::path(dir.path()) / f);
  }
  auto index = IndexViews(dir.path());
  ASSERT_OK(index);
  EXPECT_EQ(index->layout, "flat");
  EXPECT_THAT(index->categories, ElementsAre("bowl", "food_can"));
  EXPECT_EQ(index->views_of[1].size(), 2u);
}

TEST(ViewIndexTest, FolderLayoutFindsViewsAtAnyDepthAndIgnoresJson) {
  TempDir dir;
  const fs::path root = dir.path();
  Touch(root / "mug" / "mug_1" / "mug_1_1.pcd");
  Touch(root / "mug" / "mug_1" / "mug_1_1.json");
  Touch(root / "mug" / "mug_2" / "mug_2_1.pcd");
  Touch(root / "plate" / "p.pcd");
  Touch(root / "dataset.json");
  auto index = IndexViews(root.string());
  ASSERT_OK(index);
  EXPECT_EQ(index->layout, "folders");
  EXPECT_THAT(index->categories, ElementsAre("mug", "plate"));
  EXPECT_EQ(index->paths.size(), 3u);
  EXPECT_EQ(index->category_of[0], 0u);
  EXPECT_THAT(IndexViews(root.string() + "/nope"),
              testing::StatusIs(StatusCode::kNotFound));
  TempDir empty;
  EXPECT_THAT(
      IndexViews(empty.path()),
      testing::StatusIs(StatusCode::kInvalidArgument, HasSubstr("no .pcd")));
}

TEST(ViewIndexTest, IndexesTheSharedWashingtonViews) {
  SKIP_WITHOUT_SHARED_DATA(root, "views/washington");
  auto index = IndexViews(root);
  ASSERT_OK(index);
  EXPECT_EQ(index->layout, "flat");
  EXPECT_EQ(index->categories.size(), 33u);
  EXPECT_EQ(index->paths.size(), 41u);
  EXPECT_NE(std::find(index->categories.begin(), index->categories.end(),
                      "coffee_mug"),
            index->categories.end());
}

TEST(SpecTest, ParsesDescriptorsAndLearners) {
  auto good = ParseDescriptorSpec("good");
  ASSERT_OK(good);
  EXPECT_EQ(good->Label(), "good15-third_moment");
  auto g10 = ParseDescriptorSpec("good:10:published");
  ASSERT_OK(g10);
  EXPECT_EQ(g10->good.bins, 10);
  EXPECT_EQ(g10->good.sign_rule, perception::SignRule::kPublished);
  EXPECT_EQ(ParseDescriptorSpec("esf")->kind, DescriptorKind::kEsf);
  EXPECT_EQ(ParseDescriptorSpec("vfh")->Label(), "vfh");
  EXPECT_THAT(
      ParseDescriptorSpec("good:0"),
      testing::StatusIs(StatusCode::kInvalidArgument, HasSubstr("BINS")));
  EXPECT_THAT(ParseDescriptorSpec("good:15:sideways"),
              testing::StatusIs(StatusCode::kInvalidArgument));
  EXPECT_THAT(ParseDescriptorSpec("shot"),
              testing::StatusIs(StatusCode::kInvalidArgument));
  EXPECT_TRUE(ParseLearnerSpec("nn")->nearest_neighbour);
  EXPECT_EQ(ParseLearnerSpec("nb-normalized")->params.count_mode,
            models::CountMode::kNormalized);
  EXPECT_EQ(ParseLearnerSpec("nb")->name.rfind("nb-", 0), 0u);
  auto mass = ParseLearnerSpec("nb-scaled_mass:300");
  ASSERT_OK(mass);
  EXPECT_EQ(mass->params.scaled_mass, 300.0);
  EXPECT_THAT(
      ParseLearnerSpec("nb-point_counts:300"),
      testing::StatusIs(StatusCode::kInvalidArgument, HasSubstr("MASS")));
  EXPECT_THAT(ParseLearnerSpec("nb-scaled_mass:-1"),
              testing::StatusIs(StatusCode::kInvalidArgument));
  EXPECT_THAT(ParseLearnerSpec("svm"),
              testing::StatusIs(StatusCode::kInvalidArgument));
}

FeatureStore TwoClusters() {
  FeatureStore store(4);
  const std::vector<std::vector<float>> values = {
      {1, 0, 0}, {0.9f, 0.1f, 0}, {0, 0, 1}, {0, 0.1f, 0.9f}};
  for (size_t i = 0; i < 4; ++i) {
    store[i].values = values[i];
    store[i].points_used = 100;
  }
  return store;
}

TEST(LearnersTest, NearestNeighbourAndNaiveBayesAnswerTheNearerCategory) {
  const FeatureStore store = TwoClusters();
  NearestNeighbourLearner nn(store);
  EXPECT_THAT(nn.Ask(0), testing::StatusIs(StatusCode::kFailedPrecondition));
  ASSERT_OK(nn.Teach(0, "a"));
  ASSERT_OK(nn.Teach(2, "b"));
  EXPECT_EQ(*nn.Ask(1), "a");
  EXPECT_EQ(*nn.Ask(3), "b");
  for (const char* mode : {"nb-point_counts", "nb-scaled_mass"}) {
    auto spec = ParseLearnerSpec(mode);
    ASSERT_OK(spec);
    auto nb = MakeLearner(*spec, store);
    ASSERT_OK(nb->Teach(0, "a"));
    ASSERT_OK(nb->Teach(2, "b"));
    EXPECT_EQ(*nb->Ask(1), "a") << mode;
    EXPECT_EQ(*nb->Ask(3), "b") << mode;
  }
  FeatureStore broken = store;
  broken[1].status = InvalidArgumentError("too few points");
  NearestNeighbourLearner nn2(broken);
  EXPECT_THAT(nn2.Teach(1, "a"),
              testing::StatusIs(StatusCode::kFailedPrecondition,
                                HasSubstr("too few points")));
  EXPECT_THAT(nn2.Teach(9, "a"),
              testing::StatusIs(StatusCode::kInvalidArgument));
}

TEST(ReportTest, MarkdownHasThePapersColumnsAndSvgsArePlots) {
  ExperimentResult run;
  run.seed = 3;
  run.qci = 2;
  run.tlc = 2;
  run.gca = 0.5;
  run.introductions = {{0, "a", 1, 3}, {0, "b", 2, 3}};
  run.iterations = {{1, 0, "a", "b", false, 0.0, 2},
                    {2, 1, "b", "b", true, 0.5, 2}};
  ConfigResult config{"good15-third_moment", "nn", {run}, 0.1};
  const std::string md = SummaryMarkdown({config});
  for (const char* column :
       {"QCI", "ALC", "AIC", "GCA", "APA", "stop reason"}) {
    EXPECT_THAT(md, HasSubstr(column));
  }
  EXPECT_THAT(md, HasSubstr("0.500 ± 0.000"));
  const std::string svg = AccuracyPlotSvg(run, "t <&>", 0.67);
  EXPECT_THAT(svg, HasSubstr("<polyline"));
  EXPECT_THAT(svg, HasSubstr("t &lt;&amp;&gt;"));
  EXPECT_THAT(svg, HasSubstr(">b</text>"));  // the introduction is marked
  EXPECT_THAT(LearnedCategoriesPlotSvg({run}, "learned"),
              HasSubstr("<polyline"));
  const auto j =
      nlohmann::json::parse(ExperimentJson(run, config, {"v0", "v1"}));
  EXPECT_EQ(j["iterations"].size(), 2u);
  EXPECT_EQ(j["iterations"][1]["view"], "v1");
  EXPECT_EQ(j["iterations"][0]["correct"], false);
  EXPECT_EQ(j["stop_reason"], "lack of data");
}

// A small generated dataset shared by the end-to-end tests.
class GeneratedDataTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir();
    datagen::ViewDatasetParams p;
    p.seed = 5;
    p.categories = {"bowl", "can", "mug", "plate", "spoon"};
    p.instances = 2;
    p.views_per_pose = 5;
    KS_CHECK(datagen::WriteViewDataset(dir_->path(), p).ok());
  }
  static void TearDownTestSuite() { delete dir_; }
  static TempDir* dir_;
};
TempDir* GeneratedDataTest::dir_ = nullptr;

TEST_F(GeneratedDataTest, CachedFeaturesEqualFreshOnesAndThreadsDoNotMatter) {
  auto index = IndexViews(dir_->path());
  ASSERT_OK(index);
  EXPECT_EQ(index->categories.size(), 5u);
  const std::vector<DescriptorSpec> specs = {*ParseDescriptorSpec("good"),
                                             *ParseDescriptorSpec("good:8")};
  FeatureOptions one;
  auto a = ComputeFeatures(index->paths, specs, one);
  ASSERT_OK(a);
  TempDir cache;
  FeatureOptions two;
  two.threads = 2;
  two.cache_dir = cache.path();
  auto b = ComputeFeatures(index->paths, specs, two);
  auto c = ComputeFeatures(index->paths, specs, two);  // from the cache
  ASSERT_OK(b);
  ASSERT_OK(c);
  for (size_t s = 0; s < specs.size(); ++s) {
    for (size_t v = 0; v < index->paths.size(); ++v) {
      ASSERT_OK((*a)[s][v].status);
      EXPECT_EQ((*a)[s][v].values, (*b)[s][v].values);
      EXPECT_EQ((*a)[s][v].values, (*c)[s][v].values);
      EXPECT_EQ((*a)[s][v].points_used, (*c)[s][v].points_used);
    }
  }
  EXPECT_EQ((*a)[1][0].values.size(), 3u * 8 * 8);
  EXPECT_FALSE(fs::is_empty(cache.path()));
}

TEST_F(GeneratedDataTest, GoodWithNaiveBayesLearnsEveryCategoryReproducibly) {
  auto index = IndexViews(dir_->path());
  ASSERT_OK(index);
  auto features =
      ComputeFeatures(index->paths, {*ParseDescriptorSpec("good")}, {});
  ASSERT_OK(features);
  TeacherDataset d{index->categories, index->views_of};
  auto run = [&](uint64_t seed) {
    NaiveBayesLearner learner((*features)[0], models::CategoryModelParams{});
    TeacherParams p;
    p.seed = seed;
    return RunSimulatedTeacher(d, learner, p);
  };
  for (uint64_t seed = 1; seed <= 3; ++seed) {
    auto a = run(seed), b = run(seed);
    ASSERT_OK(a);
    ASSERT_OK(b);
    EXPECT_TRUE(a->all_learned) << "seed " << seed;
    EXPECT_EQ(a->stop, StopReason::kLackOfData);
    ASSERT_EQ(a->iterations.size(), b->iterations.size());
    for (size_t i = 0; i < a->iterations.size(); ++i) {
      EXPECT_EQ(a->iterations[i].answer, b->iterations[i].answer);
    }
    EXPECT_EQ(a->gca, b->gca);
    EXPECT_EQ(a->apa, b->apa);
  }
}

TEST_F(GeneratedDataTest, AffordanceStudyRecommendsAThreshold) {
  AffordanceStudyParams p;
  p.splits = 2;
  auto study = RunAffordanceStudy(dir_->path(), p);
  ASSERT_OK(study);
  EXPECT_GT(study->recommended_threshold, 0.0);
  EXPECT_THAT(study->markdown, HasSubstr("Recommended unknown_threshold"));
  const auto j = nlohmann::json::parse(study->json);
  EXPECT_EQ(j["sweep"].size(), 75u);
  AffordanceStudyParams bad;
  bad.splits = 0;
  EXPECT_THAT(
      RunAffordanceStudy(dir_->path(), bad),
      testing::StatusIs(StatusCode::kInvalidArgument, HasSubstr("splits")));
}

}  // namespace
}  // namespace engram::eval
