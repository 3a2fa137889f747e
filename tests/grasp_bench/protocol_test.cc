#include "tools/grasp_bench/protocol.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <vector>

#include "tests/grasp_bench/bench_testing.h"
#include "tests/testing/status_matchers.h"
#include "tools/grasp_bench/report.h"

namespace engram::grasp_bench {
namespace {

using Eigen::Vector3d;
using ::engram::testing::StatusIs;
using perception::Pose;
using ::testing::HasSubstr;

// A small protocol: the can taught in round 1, the water bottle added in
// round 2, both tried twice by every method, with a brisker motion (2.2
// simulated seconds a grasp instead of 5.1) and 4 mm voxels of the view to
// keep the test short.
BenchmarkParams SmallProtocol() {
  BenchmarkParams p;
  p.round_one_taught = {7};
  p.round_two_taught = {11};
  p.trials_per_object = 2;
  MakeBrisk(p);
  return p;
}

StatusOr<BenchmarkResult> RunSmall(const BenchmarkParams& p) {
  auto backend = MakeInProcessBackend(p.grasp, p.affordance);
  return RunGraspBenchmark(ObjectsNumbered({7, 11}), p, *backend);
}

// One run shared by the tests that only read it.
const BenchmarkResult& SmallRun() {
  static const BenchmarkResult* result = [] {
    auto r = RunSmall(SmallProtocol());
    KS_CHECK(r.ok()) << r.status().ToString();
    return new BenchmarkResult(std::move(*r));
  }();
  return *result;
}

// The benchmark is reproducible: the same seed gives the same outcomes.
TEST(ProtocolTest, SameSeedSameOutcomes) {
  const BenchmarkParams p = SmallProtocol();
  const BenchmarkResult* first = &SmallRun();
  auto again = RunSmall(p);
  ASSERT_OK(again);
  std::printf(
      "small protocol: %.1f s (scenes %.1f, teaching %.1f, answers "
      "%.1f, executions %.1f)\n",
      again->wall_seconds, again->prepare_seconds, again->teach_seconds,
      again->plan_seconds, again->execute_seconds);
  // 2 objects x 2 trials x 3 methods x 2 rounds.
  ASSERT_EQ(first->trials.size(), 24u);
  ASSERT_EQ(again->trials.size(), first->trials.size());
  for (size_t i = 0; i < first->trials.size(); ++i) {
    const TrialRecord& a = first->trials[i];
    const TrialRecord& b = again->trials[i];
    EXPECT_EQ(a.object, b.object);
    EXPECT_EQ(a.method, b.method);
    EXPECT_EQ(a.outcome, b.outcome) << a.object_name << " trial " << a.trial;
    EXPECT_EQ(a.detail, b.detail);
    EXPECT_EQ(a.affordance, b.affordance);
    EXPECT_EQ(a.affordance_distance, b.affordance_distance);
    EXPECT_EQ(a.score, b.score);
    EXPECT_EQ(a.X_WG.position, b.X_WG.position);
    EXPECT_EQ(a.execution.object_rise, b.execution.object_rise);
  }
  ASSERT_EQ(first->teaching.size(), again->teaching.size());
  for (size_t i = 0; i < first->teaching.size(); ++i) {
    EXPECT_EQ(first->teaching[i].grasp.X_WG.position,
              again->teaching[i].grasp.X_WG.position);
  }
  // The JSON of both runs is the same but for the timings.
  auto strip = [](BenchmarkResult r) {
    r.wall_seconds = r.prepare_seconds = r.teach_seconds = 0.0;
    r.plan_seconds = r.execute_seconds = 0.0;
    return r;
  };
  EXPECT_EQ(ResultJson(strip(*first), p), ResultJson(strip(*again), p));
}

TEST(ProtocolTest, EveryStablePoseOfATaughtObjectIsTaught) {
  const BenchmarkResult* result = &SmallRun();
  // The can and the bottle, upright and lying.
  ASSERT_EQ(result->teaching.size(), 4u);
  EXPECT_EQ(result->teaching[0].affordance, "aff07_upright");
  EXPECT_EQ(result->teaching[1].affordance, "aff07_lying");
  EXPECT_EQ(result->teaching[2].affordance, "aff11_upright");
  EXPECT_EQ(result->teaching[3].round, 2);
  for (const TeachRecord& t : result->teaching) {
    EXPECT_TRUE(t.taught) << t.affordance << ": " << t.detail;
  }
}

TEST(ProtocolTest, EveryMethodSeesTheSameScenes) {
  const BenchmarkResult& result = SmallRun();
  for (const TrialRecord& a : result.trials) {
    for (const TrialRecord& b : result.trials) {
      if (a.object == b.object && a.trial == b.trial) {
        EXPECT_EQ(a.X_WO.position, b.X_WO.position);
        EXPECT_EQ(a.view_points, b.view_points);
      }
    }
  }
}

TEST(ProtocolTest, TrialScenesCycleThroughStablePoses) {
  std::vector<StablePose> stable(2);
  stable[0].name = "upright";
  stable[1].name = "lying";
  stable[1].X_WO.position = Vector3d(0.0, 0.0, 0.03);
  const auto scenes = TrialScenes(stable, 4, 0.04, 9);
  ASSERT_EQ(scenes.size(), 4u);
  EXPECT_EQ(scenes[0].first, "upright");
  EXPECT_EQ(scenes[1].first, "lying");
  EXPECT_EQ(scenes[2].first, "upright");
  for (const auto& [name, pose] : scenes) {
    EXPECT_LE(std::abs(pose.position.x()), 0.04);
    EXPECT_LE(std::abs(pose.position.y()), 0.04);
  }
  EXPECT_NEAR(scenes[1].second.position.z(), 0.03, 1e-12);
  const auto again = TrialScenes(stable, 4, 0.04, 9);
  const auto other = TrialScenes(stable, 4, 0.04, 10);
  for (size_t i = 0; i < scenes.size(); ++i) {
    EXPECT_EQ(scenes[i].second.position, again[i].second.position);
    EXPECT_NE(scenes[i].second.position, other[i].second.position);
  }
}

// Places the simulator's object at the world origin and renders one view of
// it from CameraPosition(), looking at its middle.
Vector3d CameraPosition() { return {-0.5, -0.1, 0.55}; }

StatusOr<perception::PointCloud> PlaceAndView(GraspSimulator& sim) {
  RETURN_IF_ERROR(sim.PlaceObject(Pose{}).status());
  Rng rng(1);
  return sim.RenderView(datagen::DepthCameraParams{},
                        datagen::LookAt(CameraPosition(), {0.0, 0.0, 0.04}),
                        rng);
}

TEST(ProtocolTest, UntaughtBackendSaysUnknownAndNoTemplate) {
  auto backend = MakeInProcessBackend();
  auto sim = GraspSimulator::Create(ObjectsNumbered({7})[0]);
  ASSERT_OK(sim);
  auto view = PlaceAndView(**sim);
  ASSERT_OK(view);
  models::Workspace workspace;
  auto engram =
      backend->Grasp(*view, Vector3d::UnitZ(), GraspMethod::kEngram, workspace);
  ASSERT_OK(engram);
  EXPECT_FALSE(engram->plan.found);
  EXPECT_EQ(engram->affordance, models::kUnknownAffordance);
  auto all = backend->Grasp(*view, Vector3d::UnitZ(),
                            GraspMethod::kNoAffordance, workspace);
  ASSERT_OK(all);
  EXPECT_FALSE(all->plan.found);
  EXPECT_THAT(all->plan.reason, HasSubstr("no grasp template"));
}

TEST(ProtocolTest, TaughtGraspTransfersToTheSameScene) {
  // Teach the can's side grasp on a view, then ask for a grasp on the same
  // view: engram recognises the affordance and the simulator lifts the can.
  // The view is in the world frame here, so the normals' viewpoint is the
  // camera's position in it.
  models::GraspParams grasp_params;
  grasp_params.viewpoint = CameraPosition();
  auto backend = MakeInProcessBackend(grasp_params);
  auto sim = GraspSimulator::Create(ObjectsNumbered({7})[0]);
  ASSERT_OK(sim);
  auto view = PlaceAndView(**sim);
  ASSERT_OK(view);
  const Pose grasp =
      GripperPose({0.0, 0.0, 0.06}, Vector3d::UnitX(), Vector3d::UnitY());
  ASSERT_OK(backend->TeachAffordance(*view, Vector3d::UnitZ(), "aff07"));
  ASSERT_OK(backend->TeachGrasp(*view, Vector3d::UnitZ(), grasp, "aff07"));
  models::Workspace workspace;
  auto answer =
      backend->Grasp(*view, Vector3d::UnitZ(), GraspMethod::kEngram, workspace);
  ASSERT_OK(answer);
  EXPECT_EQ(answer->affordance, "aff07");
  EXPECT_DOUBLE_EQ(answer->affordance_distance, 0.0);
  ASSERT_TRUE(answer->plan.found) << answer->plan.reason;
  auto run = (*sim)->ExecuteGrasp(answer->plan.best.X_WG);
  ASSERT_OK(run);
  EXPECT_EQ(run->outcome, GraspOutcome::kSuccess) << run->detail;
}

TEST(ProtocolTest, BadParamsAndObjectsAreInvalidArgument) {
  auto backend = MakeInProcessBackend();
  BenchmarkParams p = SmallProtocol();
  p.trials_per_object = 0;
  EXPECT_THAT(
      RunGraspBenchmark(ObjectsNumbered({7, 11}), p, *backend),
      StatusIs(StatusCode::kInvalidArgument, HasSubstr("trials_per_object")));
  p = SmallProtocol();
  EXPECT_THAT(
      RunGraspBenchmark(ObjectsNumbered({7}), p, *backend),
      StatusIs(StatusCode::kInvalidArgument, HasSubstr("taught object 11")));
  std::vector<BenchObject> twice = ObjectsNumbered({7, 11});
  twice.push_back(twice[0]);
  EXPECT_THAT(RunGraspBenchmark(twice, p, *backend),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("twice")));
  p.methods.clear();
  EXPECT_THAT(RunGraspBenchmark(ObjectsNumbered({7, 11}), p, *backend),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("methods")));
  EXPECT_THAT(ParseGraspMethod("best"),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("'best'")));
}

TEST(ReportTest, SummaryNamesEveryMethodAndThePaper) {
  BenchmarkParams p = SmallProtocol();
  p.rounds = 1;
  BenchmarkResult result;
  TrialRecord t;
  t.object = 7;
  t.object_name = "soda_can";
  t.outcome = GraspOutcome::kSuccess;
  for (GraspMethod m : p.methods) {
    t.method = m;
    result.trials.push_back(t);
  }
  result.trials.back().outcome = GraspOutcome::kUnknownAffordance;
  const std::string md = SummaryMarkdown(result, p);
  EXPECT_THAT(md, HasSubstr("| no_affordance | 1 | 1 | 1/1 | 100.0% | 58% |"));
  EXPECT_THAT(md, HasSubstr("| engram | 1 | 1 | 0/1 | 0.0% | 65% | 0/1 |"));
  EXPECT_THAT(md, HasSubstr("| 7 | soda_can | `+` | `+` | `U` |"));
}

TEST(ReportTest, SvgDrawsPointsAndGripper) {
  perception::PointCloud view;
  view.points = {{0.0, 0.0, 0.0}, {0.01, 0.0, 0.05}};
  const std::string svg = GraspSvg(
      view, GripperPose({0.0, 0.0, 0.03}, Vector3d::UnitX(), Vector3d::UnitY()),
      0.05, GripperParams{}, "can");
  EXPECT_THAT(svg, HasSubstr("<svg"));
  EXPECT_THAT(svg, HasSubstr(">can</text>"));
  // Two panels: each point twice, palm and two pads twice.
  size_t circles = 0, polygons = 0;
  for (size_t at = 0; (at = svg.find("<circle", at)) != std::string::npos;
       ++at) {
    ++circles;
  }
  for (size_t at = 0; (at = svg.find("<polygon", at)) != std::string::npos;
       ++at) {
    ++polygons;
  }
  EXPECT_EQ(circles, 4u);
  EXPECT_EQ(polygons, 6u);
}

}  // namespace
}  // namespace engram::grasp_bench
