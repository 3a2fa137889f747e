// Descriptor benchmarks: GOOD and table-frame GOOD against PCL's ESF and VFH
// (the global descriptors a user would otherwise pick), on synthetic views of
// 1,000 to 100,000 points (the argument) and on the real views of
// ../shared/data/views when present (registered in bench_main.cc).
#include <benchmark/benchmark.h>

#include "bench/bench_util.h"
#include "perception/baselines.h"
#include "perception/good.h"

namespace engram::bench {
namespace {

// Times compute(view) on a synthetic view of state.range(0) points;
// `count_items` also reports the points as items processed.
template <typename Compute>
void RunOnSyntheticView(benchmark::State& state, const Compute& compute,
                        bool count_items) {
  const auto view = SyntheticView(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    auto d = compute(view);
    benchmark::DoNotOptimize(d);
  }
  state.SetComplexityN(state.range(0));
  if (count_items) {
    state.SetItemsProcessed(state.iterations() * state.range(0));
  }
}

void BM_Good(benchmark::State& state) {
  RunOnSyntheticView(
      state,
      [](const perception::PointCloud& v) {
        return perception::ComputeGood(v);
      },
      true);
}

void BM_TableGood(benchmark::State& state) {
  RunOnSyntheticView(
      state,
      [](const perception::PointCloud& v) {
        return perception::ComputeTableGood(v, Eigen::Vector3d::UnitZ());
      },
      true);
}

void BM_PclEsf(benchmark::State& state) {
  RunOnSyntheticView(
      state,
      [](const perception::PointCloud& v) { return perception::ComputeEsf(v); },
      false);
}

void BM_PclVfh(benchmark::State& state) {
  RunOnSyntheticView(
      state,
      [](const perception::PointCloud& v) { return perception::ComputeVfh(v); },
      false);
}

#define ENGRAM_POINT_COUNTS \
  ->Arg(1000)->Arg(5000)->Arg(20000)->Arg(100000)->Unit(benchmark::kMicrosecond)

BENCHMARK(BM_Good) ENGRAM_POINT_COUNTS->Complexity(benchmark::oN);
BENCHMARK(BM_TableGood) ENGRAM_POINT_COUNTS->Complexity(benchmark::oN);
BENCHMARK(BM_PclEsf) ENGRAM_POINT_COUNTS;
BENCHMARK(BM_PclVfh) ENGRAM_POINT_COUNTS;

}  // namespace
}  // namespace engram::bench
