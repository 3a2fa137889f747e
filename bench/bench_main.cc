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

// The descriptors timed on each real view, in the order they are
// registered: each computes one descriptor of the cloud and keeps it.
struct RealViewBench {
  const char* name;
  void (*run)(const perception::PointCloud& cloud);
};

// Keeps a computed descriptor from being optimised away.
template <typename Descriptor>
void Keep(Descriptor d) {
  benchmark::DoNotOptimize(d);
}

const RealViewBench kRealViewBenches[] = {
    {"BM_Good",
     [](const perception::PointCloud& c) { Keep(perception::ComputeGood(c)); }},
    {"BM_TableGood",
     [](const perception::PointCloud& c) {
       Keep(perception::ComputeTableGood(c, Eigen::Vector3d::UnitZ()));
     }},
    {"BM_PclEsf",
     [](const perception::PointCloud& c) { Keep(perception::ComputeEsf(c)); }},
    {"BM_PclVfh",
     [](const perception::PointCloud& c) { Keep(perception::ComputeVfh(c)); }},
};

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
    for (const RealViewBench& b : kRealViewBenches) {
      const auto run = b.run;
      benchmark::RegisterBenchmark(
          (std::string(b.name) + "/real:" + stem).c_str(),
          [cloud, n, run](benchmark::State& state) {
            for (auto _ : state) run(*cloud);
            state.counters["points"] = static_cast<double>(n);
          })
          ->Unit(benchmark::kMicrosecond);
    }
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
