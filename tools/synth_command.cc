// `engram synth OUT.pcd [--shape S] [--points N] [--seed N]`: a quick
// synthetic view, so that `engram describe` can be tried without any data.
#include <cstdio>

#include "common/flags.h"
#include "common/random.h"
#include "perception/cloud_io.h"
#include "tools/commands.h"
#include "tools/synthetic_shapes.h"

namespace engram::tools {
namespace {

constexpr const char* kSynthUsage =
    "usage: engram synth OUT.pcd [--shape asymmetric|mug|box|can]\n"
    "                            [--points N] [--seed N]\n"
    "Writes a seeded synthetic partial view (binary_compressed PCD).\n";

}  // namespace

int RunSynth(const std::vector<std::string>& args) {
  auto flags = Flags::Parse(args, {"shape", "points", "seed"}, {"help"});
  if (!flags.ok() || flags->Has("help") || flags->positional().size() != 1) {
    if (!flags.ok()) {
      std::fprintf(stderr, "engram synth: %s\n",
                   flags.status().message().c_str());
    }
    std::fputs(kSynthUsage, flags.ok() && flags->Has("help") ? stdout : stderr);
    return flags.ok() && flags->Has("help") ? kExitOk : kExitUsage;
  }
  auto points = flags->GetInt("points", 5000);
  auto seed = flags->GetInt("seed", 1);
  if (!points.ok() || !seed.ok() || *points < 3 || *points > 10'000'000) {
    std::fprintf(stderr,
                 "engram synth: --points must be 3..10000000 and "
                 "--seed an integer\n");
    return kExitUsage;
  }
  Rng rng(static_cast<uint64_t>(*seed));
  const std::string shape = flags->GetOr("shape", "asymmetric");
  const int n = static_cast<int>(*points);
  perception::PointCloud cloud;
  if (shape == "asymmetric") {
    cloud = synthetic::SampleAsymmetric(2 * n, rng);
  } else if (shape == "mug") {
    cloud = synthetic::SampleMug(0.04, 0.1, 2 * n, rng);
  } else if (shape == "box") {
    cloud = synthetic::SampleBox({0.2, 0.08, 0.3}, 2 * n, rng);
  } else if (shape == "can") {
    cloud = synthetic::SampleCylinder(0.033, 0.12, 2 * n, rng);
  } else {
    std::fprintf(stderr, "engram synth: unknown --shape '%s'\n", shape.c_str());
    return kExitUsage;
  }
  cloud = synthetic::FacingPoints(cloud, {0.6, 0.2, 0.5});
  const Status written =
      perception::WritePcdFile(flags->positional()[0], cloud);
  if (!written.ok()) {
    std::fprintf(stderr, "engram synth: %s\n", written.ToString().c_str());
    return kExitFailure;
  }
  std::printf("wrote %zu points to %s\n", cloud.size(),
              flags->positional()[0].c_str());
  return kExitOk;
}

}  // namespace engram::tools
