// engram_bench: Google Benchmark main, plus the benchmarks over real data
// that exist only when ../shared/data is there.
#include <benchmark/benchmark.h>
#include <dirent.h>

#include <algorithm>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "bench/bench_util.h"
#include "perception/baselines.h"
#include "perception/cloud_io.h"
#include "perception/good.h"

namespace engram::bench {
namespace {

std::vector<std::string> PcdFiles(const std::string& dir) {
  std::vector<std::string> out;
  DIR* d = opendir(dir.c_str());
  if (d == nullptr) return out;
  while (dirent* e = readdir(d)) {
    const std::string name = e->d_name;
    if (name.size() > 4 && name.substr(name.size() - 4) == ".pcd") {
      out.push_back(name);
    }
  }
  closedir(d);
  std::sort(out.begin(), out.end());
  return out;
}

void RegisterRealViews() {
  const std::string root = SharedDataRoot() + "/views/good";
  const auto files = PcdFiles(root);
  if (files.empty()) {
    std::fprintf(stderr,
                 "engram_bench: no real views under %s; synthetic only\n",
                 root.c_str());
    return;
  }
  for (const std::string& name : files) {
    auto loaded = perception::ReadPointCloudFile(root + "/" + name);
    if (!loaded.ok()) continue;
    auto cloud =
        std::make_shared<perception::PointCloud>(std::move(loaded->cloud));
    const std::string stem = name.substr(0, name.size() - 4);
    const auto n = static_cast<int64_t>(cloud->size());
    benchmark::RegisterBenchmark(("BM_Good/real:" + stem).c_str(),
                                 [cloud, n](benchmark::State& state) {
                                   for (auto _ : state) {
                                     auto d = perception::ComputeGood(*cloud);
                                     benchmark::DoNotOptimize(d);
                                   }
                                   state.counters["points"] =
                                       static_cast<double>(n);
                                 })
        ->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark(("BM_TableGood/real:" + stem).c_str(),
                                 [cloud, n](benchmark::State& state) {
                                   for (auto _ : state) {
                                     auto d = perception::ComputeTableGood(
                                         *cloud, Eigen::Vector3d::UnitZ());
                                     benchmark::DoNotOptimize(d);
                                   }
                                   state.counters["points"] =
                                       static_cast<double>(n);
                                 })
        ->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark(("BM_PclEsf/real:" + stem).c_str(),
                                 [cloud, n](benchmark::State& state) {
                                   for (auto _ : state) {
                                     auto d = perception::ComputeEsf(*cloud);
                                     benchmark::DoNotOptimize(d);
                                   }
                                   state.counters["points"] =
                                       static_cast<double>(n);
                                 })
        ->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark(("BM_PclVfh/real:" + stem).c_str(),
                                 [cloud, n](benchmark::State& state) {
                                   for (auto _ : state) {
                                     auto d = perception::ComputeVfh(*cloud);
                                     benchmark::DoNotOptimize(d);
                                   }
                                   state.counters["points"] =
                                       static_cast<double>(n);
                                 })
        ->Unit(benchmark::kMicrosecond);
  }
}

}  // namespace
}  // namespace engram::bench

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  engram::bench::RegisterRealViews();
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
