// `engram datagen OUT_DIR [--mode views|scenes] ...`: the seeded synthetic
// dataset generator; docs/datagen.md describes the output.
#include <chrono>
#include <cstdio>

#include "common/flags.h"
#include "tools/commands.h"
#include "tools/datagen/dataset.h"
#include "tools/datagen/household.h"
#include "tools/eval/progress_bar.h"

namespace engram::tools {
namespace {

constexpr const char* kDatagenUsage =
    "usage: engram datagen OUT_DIR [--mode views|scenes] [--seed N]\n"
    "         [--categories a,b,...] [--instances N] [--views-per-pose N]\n"
    "         [--ycb DIR] [--ycb-views-per-pose N] [--min-points N]\n"
    "         [--scenes N] [--objects MIN,MAX] [--remove K,...] [--no-noise]\n"
    "         [--no-colour] [--list-categories]\n"
    "Writes a seeded, deterministic synthetic dataset (docs/datagen.md).\n"
    "views (default): "
    "OUT_DIR/<category>/<category>_<i>/<category>_<i>_<v>.pcd\n"
    "  with ground truth .json beside each, household categories (all by\n"
    "  default, --instances 10, --views-per-pose 8) plus, with --ycb, the\n"
    "  YCB meshes of DIR (e.g. ../shared/data/meshes/ycb).\n"
    "scenes: OUT_DIR/scene_<i>.pcd, organized 640x480 with mOSD labels, and\n"
    "  scene_<i>.json (--scenes 10, --objects 2,5); --remove K,... renders\n"
    "  the same scenes without their objects K (from 0, labels 20+10K).\n"
    "Points carry an rgb colour (painted parts, per-view light, sensor\n"
    "  noise); --no-colour writes x y z only, as for shape-only datasets.\n";

int Usage(const std::string& message) {
  std::fprintf(stderr, "engram datagen: %s\n%s", message.c_str(),
               kDatagenUsage);
  return kExitUsage;
}

}  // namespace

int RunDatagen(const std::vector<std::string>& args) {
  auto flags = Flags::Parse(
      args,
      {"mode", "seed", "categories", "instances", "views-per-pose", "ycb",
       "ycb-views-per-pose", "min-points", "scenes", "objects", "remove"},
      {"help", "no-noise", "no-colour", "list-categories"});
  if (!flags.ok()) return Usage(flags.status().message());
  if (flags->Has("help")) {
    std::fputs(kDatagenUsage, stdout);
    return kExitOk;
  }
  if (flags->Has("list-categories")) {
    for (const auto& c : datagen::HouseholdCategories()) {
      std::printf("%s\n", c.c_str());
    }
    return kExitOk;
  }
  if (flags->positional().size() != 1) return Usage("give exactly one OUT_DIR");
  const std::string out = flags->positional()[0];
  const std::string mode = flags->GetOr("mode", "views");
  auto seed = flags->GetInt("seed", 1);
  if (!seed.ok() || *seed < 0) return Usage("--seed must be an integer >= 0");
  datagen::DepthCameraParams camera;
  if (flags->Has("no-noise")) {
    camera.noise_coefficient = 0;
    camera.disparity_step = 0;
  }
  const std::vector<std::string> categories =
      SplitCommaList(flags->GetOr("categories", ""));
  ProgressBar bar("datagen");
  auto progress = [&bar](int done, int total) { bar.Update(done, total); };
  const auto start = std::chrono::steady_clock::now();
  StatusOr<datagen::DatasetStats> stats =
      InvalidArgumentError("--mode must be views or scenes");
  if (mode == "views") {
    datagen::ViewDatasetParams params;
    params.seed = static_cast<uint64_t>(*seed);
    params.categories = categories;
    params.camera = camera;
    params.colour = !flags->Has("no-colour");
    auto instances = flags->GetInt("instances", params.instances);
    auto views = flags->GetInt("views-per-pose", params.views_per_pose);
    auto ycb_views = flags->GetInt("ycb-views-per-pose", 0);
    auto min_points = flags->GetInt("min-points", params.min_points);
    if (!instances.ok() || !views.ok() || !ycb_views.ok() || !min_points.ok() ||
        *instances < 1 || *instances > 10000 || *views < 1 || *views > 10000 ||
        *ycb_views < 0 || *ycb_views > 100000 || *min_points < 3 ||
        *min_points > 1000000) {
      return Usage(
          "--instances and --views-per-pose must be 1..10000, "
          "--ycb-views-per-pose 0..100000, --min-points 3..1000000");
    }
    params.instances = static_cast<int>(*instances);
    params.views_per_pose = static_cast<int>(*views);
    params.ycb_views_per_pose = static_cast<int>(*ycb_views);
    params.min_points = static_cast<int>(*min_points);
    params.ycb_root = flags->GetOr("ycb", "");
    stats = datagen::WriteViewDataset(out, params, progress);
  } else if (mode == "scenes") {
    datagen::SceneDatasetParams params;
    params.seed = static_cast<uint64_t>(*seed);
    params.categories = categories;
    params.camera = camera;
    params.colour = !flags->Has("no-colour");
    auto scenes = flags->GetInt("scenes", params.scenes);
    if (!scenes.ok() || *scenes < 1 || *scenes > 100000) {
      return Usage("--scenes must be 1..100000");
    }
    params.scenes = static_cast<int>(*scenes);
    if (flags->Has("objects")) {
      auto range = flags->GetDoubles("objects", 2);
      if (!range.ok()) return Usage("--objects: " + range.status().message());
      params.min_objects = static_cast<int>((*range)[0]);
      params.max_objects = static_cast<int>((*range)[1]);
    }
    for (const std::string& k : SplitCommaList(flags->GetOr("remove", ""))) {
      if (k.empty() || k.size() > 2 ||
          k.find_first_not_of("0123456789") != std::string::npos) {
        return Usage("--remove: '" + k + "' is not an object number");
      }
      params.remove.push_back(std::stoi(k));
    }
    stats = datagen::WriteSceneDataset(out, params, progress);
  } else {
    return Usage("--mode must be views or scenes");
  }
  bar.Finish();
  if (!stats.ok()) {
    std::fprintf(stderr, "engram datagen: %s\n",
                 stats.status().ToString().c_str());
    return stats.status().code() == StatusCode::kInvalidArgument ? kExitUsage
                                                                 : kExitFailure;
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
          .count();
  std::printf(
      "wrote %d %s (%d categories, %d instances, %zu points) to %s in "
      "%.1f s\n",
      stats->files, mode == "views" ? "views" : "scenes", stats->categories,
      stats->instances, stats->points, out.c_str(), seconds);
  return kExitOk;
}

}  // namespace engram::tools
