// The simulated teacher driving a live engramd over HTTP (HttpLearner) gives
// the same results, iteration by iteration, as the in-process learner for
// the same seed; the server's parameters are read and matched, and a server
// that cannot give the same results is refused with a clear error.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <memory>

#include "clients/cpp/engram_client.h"
#include "tests/server/engramd_testing.h"
#include "tests/testing/status_matchers.h"
#include "tools/datagen/dataset.h"
#include "tools/eval/features.h"
#include "tools/eval/http_learner.h"
#include "tools/eval/learners.h"
#include "tools/eval/simulated_teacher.h"
#include "tools/eval/view_index.h"

namespace engram::eval {
namespace {

using testing::EngramdProcess;
using ::testing::HasSubstr;
using testing::StatusIs;
using testing::TempDir;

// Six household categories, 2 instances, 3 views per stable pose: small
// enough for seconds, hard enough that some answers are wrong (so
// corrections go over the wire too).
class EvalOverHttpTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir();
    datagen::ViewDatasetParams p;
    p.seed = 3;
    p.categories = {"mug", "cup", "bowl", "can", "bottle", "glass"};
    p.instances = 2;
    p.views_per_pose = 3;
    KS_CHECK(datagen::WriteViewDataset(dir_->File("data"), p).ok());
    auto index = IndexViews(dir_->File("data"));
    KS_CHECK(index.ok());
    index_ = new ViewIndex(*std::move(index));
  }
  static void TearDownTestSuite() {
    delete index_;
    delete dir_;
  }

  // The dataset of views the descriptor could describe (as engram eval
  // builds it), with their features.
  static TeacherDataset Dataset(const FeatureStore& features) {
    TeacherDataset d;
    d.categories = index_->categories;
    d.views.resize(d.categories.size());
    for (size_t v = 0; v < index_->paths.size(); ++v) {
      if (features[v].status.ok()) {
        d.views[index_->category_of[v]].push_back(v);
      }
    }
    return d;
  }

  static StatusOr<FeatureStore> Features(const DescriptorSpec& spec) {
    FeatureOptions o;
    o.threads = 2;
    ASSIGN_OR_RETURN(std::vector<FeatureStore> f,
                     ComputeFeatures(index_->paths, {spec}, o));
    return f[0];
  }

  std::unique_ptr<EngramdProcess> StartServer(
      const std::string& name, std::vector<std::string> extra = {}) {
    extra.push_back("--tokens");
    extra.push_back(testing::WriteTokensFile(*dir_));
    auto server =
        EngramdProcess::Start(dir_->File(name + ".db"), dir_->path(), extra);
    KS_CHECK(server.ok()) << server.status().ToString();
    return *std::move(server);
  }

  static client::Client MakeClient(const EngramdProcess& server,
                                   const std::string& token) {
    client::ClientOptions o;
    o.port = server.port();
    o.token = token;
    return client::Client(o);
  }

  static TempDir* dir_;
  static ViewIndex* index_;
};

TempDir* EvalOverHttpTest::dir_ = nullptr;
ViewIndex* EvalOverHttpTest::index_ = nullptr;

TEST_F(EvalOverHttpTest, SameSeedSameResultsAsInProcess) {
  auto server = StartServer("same");
  client::Client client = MakeClient(*server, testing::kAdminToken);
  StatusOr<ServerConfiguration> config = CheckServerForEvaluation(client);
  ASSERT_OK(config);
  EXPECT_EQ(config->descriptor.Label(), "good15-third_moment");
  EXPECT_EQ(config->learner.name, "nb-scaled_mass:3000");
  StatusOr<FeatureStore> features = Features(config->descriptor);
  ASSERT_OK(features);
  const TeacherDataset dataset = Dataset(*features);

  int corrections = 0;
  for (uint64_t seed = 1; seed <= 3; ++seed) {
    TeacherParams p;
    p.seed = seed;
    std::unique_ptr<Learner> local = MakeLearner(config->learner, *features);
    StatusOr<ExperimentResult> in_process =
        RunSimulatedTeacher(dataset, *local, p);
    ASSERT_OK(in_process);
    HttpLearner remote(&client, index_->paths);
    StatusOr<ExperimentResult> over_http =
        RunSimulatedTeacher(dataset, remote, p);
    ASSERT_OK(over_http);
    // The corrections reached the server as corrections.
    StatusOr<api::CategoryList> listed = client.ListCategories();
    ASSERT_OK(listed);
    uint64_t stored_corrections = 0, stored_views = 0;
    for (const auto& c : listed->categories) {
      stored_corrections += c.corrections;
      stored_views += c.views;
    }
    EXPECT_EQ(stored_corrections,
              static_cast<uint64_t>(over_http->corrections));
    EXPECT_EQ(stored_views, static_cast<uint64_t>(over_http->stored_views));
    ASSERT_OK(remote.Reset());

    const std::optional<std::string> diff =
        FirstDifference(*in_process, *over_http);
    EXPECT_FALSE(diff.has_value()) << "seed " << seed << ": " << *diff;
    EXPECT_EQ(in_process->qci, over_http->qci);
    EXPECT_EQ(in_process->gca, over_http->gca);
    EXPECT_EQ(in_process->apa, over_http->apa);
    EXPECT_GT(over_http->qci, 0);
    corrections += over_http->corrections;
  }
  EXPECT_GT(corrections, 0) << "no wrong answer: the correction path is not "
                               "exercised on this dataset";
}

TEST_F(EvalOverHttpTest, TheServersCountModeIsTheOneCompared) {
  auto server = StartServer("normalized", {"--count-mode", "normalized"});
  client::Client client = MakeClient(*server, testing::kAdminToken);
  StatusOr<ServerConfiguration> config = CheckServerForEvaluation(client);
  ASSERT_OK(config);
  EXPECT_EQ(config->learner.name, "nb-normalized");
  StatusOr<LearnerSpec> default_nb = ParseLearnerSpec("nb");
  ASSERT_OK(default_nb);
  EXPECT_THAT(MatchServer(*config, config->descriptor, *default_nb),
              StatusIs(StatusCode::kFailedPrecondition,
                       HasSubstr("differs from the server's nb-normalized")));
  StatusOr<FeatureStore> features = Features(config->descriptor);
  ASSERT_OK(features);
  const TeacherDataset dataset = Dataset(*features);
  TeacherParams p;
  p.seed = 5;
  std::unique_ptr<Learner> local = MakeLearner(config->learner, *features);
  HttpLearner remote(&client, index_->paths);
  StatusOr<ExperimentResult> a = RunSimulatedTeacher(dataset, *local, p);
  StatusOr<ExperimentResult> b = RunSimulatedTeacher(dataset, remote, p);
  ASSERT_OK(a);
  ASSERT_OK(b);
  EXPECT_EQ(FirstDifference(*a, *b), std::nullopt);
  ASSERT_OK(remote.Reset());
}

TEST_F(EvalOverHttpTest, ServersThatCannotGiveTheSameResultsAreRefused) {
  auto server = StartServer("refused");
  client::Client admin = MakeClient(*server, testing::kAdminToken);
  StatusOr<ServerConfiguration> config = CheckServerForEvaluation(admin);
  ASSERT_OK(config);
  StatusOr<DescriptorSpec> other_bins = ParseDescriptorSpec("good:10");
  StatusOr<DescriptorSpec> esf = ParseDescriptorSpec("esf");
  StatusOr<LearnerSpec> nn = ParseLearnerSpec("nn");
  ASSERT_OK(other_bins);
  ASSERT_OK(esf);
  ASSERT_OK(nn);
  EXPECT_OK(MatchServer(*config, config->descriptor, config->learner));
  EXPECT_THAT(MatchServer(*config, *other_bins, config->learner),
              StatusIs(StatusCode::kFailedPrecondition,
                       HasSubstr("good10-third_moment differs")));
  EXPECT_THAT(MatchServer(*config, *esf, config->learner),
              StatusIs(StatusCode::kFailedPrecondition, HasSubstr("GOOD")));
  EXPECT_THAT(
      MatchServer(*config, config->descriptor, *nn),
      StatusIs(StatusCode::kFailedPrecondition, HasSubstr("naive Bayes")));

  // A knowledge base that is not empty.
  api::TeachViewRequest teach;
  teach.cloud = testing::ToWire(testing::SyntheticView("box", 1, 300));
  ASSERT_OK(admin.TeachView("box", teach));
  EXPECT_THAT(CheckServerForEvaluation(admin),
              StatusIs(StatusCode::kFailedPrecondition,
                       HasSubstr("holds 1 categories and 1 views")));
  // Errors the server sends come back as they are; no server is
  // Unavailable, and the learner says which it was.
  client::Client nobody = MakeClient(*server, "wrong-token");
  EXPECT_THAT(CheckServerForEvaluation(nobody),
              StatusIs(StatusCode::kUnauthenticated));
  client::Client teacher = MakeClient(*server, testing::kTeacherToken);
  HttpLearner not_admin(&teacher, index_->paths);
  ASSERT_OK(not_admin.Teach(0, "mug"));
  EXPECT_THAT(not_admin.Reset(), StatusIs(StatusCode::kPermissionDenied,
                                          HasSubstr("answered 403")));
  EXPECT_FALSE(not_admin.last_failure_unreachable());
  server->Kill();
  EXPECT_THAT(not_admin.Ask(0), StatusIs(StatusCode::kUnavailable));
  EXPECT_TRUE(not_admin.last_failure_unreachable());
}

TEST(FirstDifferenceTest, NamesWhatDiffers) {
  ExperimentResult a;
  a.iterations.push_back({1, 7, "mug", "mug", true, 1.0, 2});
  a.qci = 1;
  ExperimentResult b = a;
  EXPECT_EQ(FirstDifference(a, b), std::nullopt);
  b.iterations[0].answer = "cup";
  EXPECT_THAT(FirstDifference(a, b).value_or(""),
              HasSubstr("ask 1: view 7 (mug) answered 'mug' vs view 7 "
                        "answered 'cup'"));
  b = a;
  b.apa = 0.5;
  EXPECT_THAT(FirstDifference(a, b).value_or(""), HasSubstr("APA"));
}

}  // namespace
}  // namespace engram::eval
