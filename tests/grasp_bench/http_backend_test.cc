// The benchmark's robot talking to a real engramd on a loopback port.
#include "tools/grasp_bench/http_backend.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "tests/grasp_bench/bench_testing.h"
#include "tests/server/engramd_testing.h"
#include "tests/testing/status_matchers.h"

namespace engram::grasp_bench {
namespace {

using Eigen::Vector3d;
using ::engram::testing::EngramdProcess;
using ::engram::testing::StatusIs;
using ::engram::testing::TempDir;
using ::testing::HasSubstr;

BenchmarkParams OneRound() {
  BenchmarkParams p;
  p.round_one_taught = {7};
  p.rounds = 1;
  p.trials_per_object = 2;
  p.methods = {GraspMethod::kEngram};
  MakeBrisk(p);
  return p;
}

// A real engramd without authentication, and the benchmark's HTTP backend
// talking to it.
class HttpBackendTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto server =
        EngramdProcess::Start(dir_.File("k.db"), dir_.path(), {"--no-auth"});
    ASSERT_OK(server);
    server_ = std::move(*server);
    HttpBackendOptions options;
    options.port = server_->port();
    http_ = MakeHttpBackend(options);
  }

  TempDir dir_;
  std::unique_ptr<EngramdProcess> server_;
  std::unique_ptr<EngramBackend> http_;
};

TEST_F(HttpBackendTest, ProtocolOverHttpMatchesInProcess) {
  // The wire carries no viewpoint, so the server orients normals away from
  // the view's centroid; the in-process side (and the demonstrations'
  // acceptance test) must do the same for the answers to match.
  BenchmarkParams p = OneRound();
  p.grasp.viewpoint.reset();
  auto local = MakeInProcessBackend(p.grasp, p.affordance);
  auto over_http = RunGraspBenchmark(ObjectsNumbered({7}), p, *http_);
  auto in_process = RunGraspBenchmark(ObjectsNumbered({7}), p, *local);
  ASSERT_OK(over_http);
  ASSERT_OK(in_process);
  ASSERT_EQ(over_http->teaching.size(), 2u);
  EXPECT_TRUE(over_http->teaching[0].taught);
  ASSERT_EQ(over_http->trials.size(), in_process->trials.size());
  for (size_t i = 0; i < over_http->trials.size(); ++i) {
    // The wire carries float32 points: the same recognition, distances
    // within float rounding.
    const TrialRecord& a = over_http->trials[i];
    const TrialRecord& b = in_process->trials[i];
    EXPECT_EQ(a.affordance, b.affordance);
    EXPECT_NEAR(a.affordance_distance, b.affordance_distance, 1e-3);
    EXPECT_EQ(a.candidate >= 0, b.candidate >= 0);
  }
}

TEST_F(HttpBackendTest, BaselinesAreUnimplementedOverHttp) {
  perception::PointCloud view;
  view.points = {{0, 0, 0}, {0.01, 0, 0}, {0, 0.01, 0.01}};
  EXPECT_THAT(http_->Grasp(view, Vector3d::UnitZ(), GraspMethod::kShafii2016,
                           models::Workspace{}),
              StatusIs(StatusCode::kUnimplemented, HasSubstr("in process")));
}

TEST_F(HttpBackendTest, NoServerIsUnavailable) {
  HttpBackendOptions options;
  options.port = 1;  // nothing listens on port 1
  options.timeout_ms = 2000;
  auto http = MakeHttpBackend(options);
  perception::PointCloud view;
  view.points = {{0, 0, 0}, {0.01, 0, 0}, {0, 0.01, 0.01}};
  EXPECT_THAT(http->TeachAffordance(view, Vector3d::UnitZ(), "a"),
              StatusIs(StatusCode::kUnavailable));
}

}  // namespace
}  // namespace engram::grasp_bench
