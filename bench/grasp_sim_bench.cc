// The grasp benchmark's simulator (tools/grasp_bench): what one simulated
// grasp, one rendered view and one scene cost.
#include <benchmark/benchmark.h>

#include "tools/grasp_bench/bench_object.h"
#include "tools/grasp_bench/demonstration.h"
#include "tools/grasp_bench/grasp_sim.h"

namespace engram::grasp_bench {
namespace {

BenchObject Generated(int number) {
  for (const BenchObject& o : GeneratedObjects()) {
    if (o.number == number) return o;
  }
  return GeneratedObjects().front();
}

std::unique_ptr<GraspSimulator> OnTable(int number) {
  auto sim = GraspSimulator::Create(Generated(number));
  KS_CHECK(sim.ok()) << sim.status().ToString();
  KS_CHECK((*sim)->PlaceObject({}).ok());
  return std::move(*sim);
}

// One full pick-and-place (5.1 simulated seconds, 2,550 steps) of a side
// grasp: arg 7 the soda can (one cylinder), arg 1 the mug (20 boxes and a
// cylinder).
void BM_ExecuteGrasp(benchmark::State& state) {
  auto sim = OnTable(static_cast<int>(state.range(0)));
  const perception::Pose grasp = GripperPose(
      {0.0, 0.0, 0.05}, Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY());
  for (auto _ : state) {
    auto run = sim->ExecuteGrasp(grasp);
    benchmark::DoNotOptimize(run);
  }
  state.SetLabel(Generated(static_cast<int>(state.range(0))).name);
}
BENCHMARK(BM_ExecuteGrasp)->Arg(7)->Arg(1)->Unit(benchmark::kMillisecond);

// A 640 x 480 view of the object (only the pixels that can see it are
// cast) with the Kinect model.
void BM_RenderView(benchmark::State& state) {
  auto sim = OnTable(static_cast<int>(state.range(0)));
  const Eigen::Isometry3d X_WC =
      datagen::LookAt({-0.5, -0.1, 0.55}, {0.0, 0.0, 0.04});
  Rng rng(1);
  size_t points = 0;
  for (auto _ : state) {
    auto view = sim->RenderView(datagen::DepthCameraParams{}, X_WC, rng);
    points = view->size();
    benchmark::DoNotOptimize(view);
  }
  state.counters["points"] = static_cast<double>(points);
}
BENCHMARK(BM_RenderView)->Arg(7)->Arg(1)->Unit(benchmark::kMillisecond);

// Compiling the MJCF of a scene and allocating its two states.
void BM_CreateSimulator(benchmark::State& state) {
  const BenchObject object = Generated(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    auto sim = GraspSimulator::Create(object);
    benchmark::DoNotOptimize(sim);
  }
}
BENCHMARK(BM_CreateSimulator)->Arg(7)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace engram::grasp_bench
