// `engram segment-eval [DIR]`: object segmentation quality on the mOSD
// scenes (docs/design.md section 7), for engram's detection and the two
// stock PCL pipelines it must beat.
#include <dirent.h>
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "common/flags.h"
#include "perception/cloud_io.h"
#include "perception/detection.h"
#include "perception/scene_baselines.h"
#include "perception/segmentation_metrics.h"
#include "tools/commands.h"

namespace engram::tools {
namespace {

constexpr const char* kSegmentEvalUsage =
    "usage: engram segment-eval [DIR] [--method engram|euclidean|lccp]...\n"
    "                           [--unit object|part] [--iou T] [--json]\n"
    "                           [--param NAME=VALUE]... [--verbose]\n"
    "Runs each method on every learnN.pcd of DIR (default\n"
    "../shared/data/scenes/mosd) and every scene_N.pcd that `engram\n"
    "datagen --mode scenes` wrote, matches its segments to the ground-truth\n"
    "objects of the `label` field at IoU >= T (default 0.5) and prints\n"
    "precision, recall, F1, over- and under-segmentation counts and the\n"
    "milliseconds per scene (CPU time of the thread, and wall time),\n"
    "overall and per scene group (mOSD: boxes 0-16, stacked 17-24,\n"
    "occluded 25-32, cylinders 33-44; datagen's: generated). Without\n"
    "--method all three run. --unit part scores every label on its own\n"
    "instead of whole objects. --param sets a field of DetectionParams\n"
    "(engram's detection, and the table finding that all three methods\n"
    "share). Times cover segmentation only (the file is read first).\n";

struct Scene {
  int number = 0;
  std::string path;
  bool generated = false;  // scene_N.pcd of `engram datagen --mode scenes`
};

const char* GroupOf(const Scene& scene) {
  if (scene.generated) return "generated";
  if (scene.number <= 16) return "boxes";
  if (scene.number <= 24) return "stacked";
  if (scene.number <= 32) return "occluded";
  return "cylinders";
}

// The N of PREFIX N .pcd, or -1.
int SceneNumber(const std::string& name, const std::string& prefix) {
  if (name.rfind(prefix, 0) != 0 || name.size() < prefix.size() + 5 ||
      name.substr(name.size() - 4) != ".pcd") {
    return -1;
  }
  const std::string digits =
      name.substr(prefix.size(), name.size() - prefix.size() - 4);
  if (digits.empty() || digits.size() > 6 ||
      digits.find_first_not_of("0123456789") != std::string::npos) {
    return -1;
  }
  return std::stoi(digits);
}

StatusOr<std::vector<Scene>> ListScenes(const std::string& dir) {
  DIR* d = opendir(dir.c_str());
  if (d == nullptr) return NotFoundError(dir + ": cannot open directory");
  std::vector<Scene> scenes;
  while (dirent* entry = readdir(d)) {
    const std::string name = entry->d_name;
    if (const int n = SceneNumber(name, "learn"); n >= 0) {
      scenes.push_back({n, dir + "/" + name, false});
    } else if (const int m = SceneNumber(name, "scene_"); m >= 0) {
      scenes.push_back({m, dir + "/" + name, true});
    }
  }
  closedir(d);
  std::sort(scenes.begin(), scenes.end(), [](const Scene& a, const Scene& b) {
    return a.generated != b.generated ? !a.generated : a.number < b.number;
  });
  if (scenes.empty()) {
    return NotFoundError(dir + ": no learnN.pcd or scene_N.pcd scenes");
  }
  return scenes;
}

struct Tally {
  perception::SegmentationScore score;
  double seconds = 0.0;  // CPU time of this thread
  double wall_seconds = 0.0;
  int scenes = 0;
};

double ThreadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) +
         1e-9 * static_cast<double>(ts.tv_nsec);
}

nlohmann::json TallyJson(const Tally& t) {
  return {
      {"scenes", t.scenes},
      {"objects", t.score.objects},
      {"segments", t.score.segments},
      {"matched", t.score.matched},
      {"precision", t.score.precision()},
      {"recall", t.score.recall()},
      {"f1", t.score.f1()},
      {"over_segmented", t.score.over_segmented},
      {"under_segmented", t.score.under_segmented},
      {"cpu_ms_per_scene", t.scenes ? 1e3 * t.seconds / t.scenes : 0.0},
      {"wall_ms_per_scene", t.scenes ? 1e3 * t.wall_seconds / t.scenes : 0.0}};
}

void PrintRow(const std::string& method, const std::string& group,
              const Tally& t) {
  std::printf("%-10s %-10s %6d %7d %8d %7.3f %7.3f %7.3f %5d %6d %8.1f %8.1f\n",
              method.c_str(), group.c_str(), t.scenes, t.score.objects,
              t.score.segments, t.score.precision(), t.score.recall(),
              t.score.f1(), t.score.over_segmented, t.score.under_segmented,
              t.scenes ? 1e3 * t.seconds / t.scenes : 0.0,
              t.scenes ? 1e3 * t.wall_seconds / t.scenes : 0.0);
}

// --param NAME=VALUE: a numeric field of DetectionParams.
Status SetParam(const std::string& assignment,
                perception::DetectionParams& params) {
  const size_t eq = assignment.find('=');
  if (eq == std::string::npos) {
    return InvalidArgumentError("--param: expected NAME=VALUE, got '" +
                                assignment + "'");
  }
  const std::string name = assignment.substr(0, eq);
  ASSIGN_OR_RETURN(double value, ParseDouble(assignment.substr(eq + 1)));
  perception::DetectionParams& p = params;
  const std::map<std::string, double*> doubles = {
      {"min_range", &p.min_range},
      {"max_range", &p.max_range},
      {"max_depth_change", &p.max_depth_change},
      {"voxel_size", &p.voxel_size},
      {"normal_radius", &p.normal_radius},
      {"plane_angle_deg", &p.plane_angle_deg},
      {"plane_distance", &p.plane_distance},
      {"min_height", &p.min_height},
      {"max_height", &p.max_height},
      {"hull_margin", &p.hull_margin},
      {"cluster_distance", &p.cluster_distance},
      {"smoothness_angle_deg", &p.smoothness_angle_deg},
      {"patch_angle_deg", &p.patch_angle_deg},
      {"color_distance", &p.color_distance},
      {"concavity_tolerance_deg", &p.concavity_tolerance_deg},
      {"boundary_band", &p.boundary_band},
      {"boundary_continuity_deg", &p.boundary_continuity_deg},
      {"support_height", &p.support_height},
      {"part_gap", &p.part_gap},
      {"min_object_height", &p.min_object_height},
      {"min_object_width", &p.min_object_width},
      {"min_part_width", &p.min_part_width},
  };
  const std::map<std::string, int*> ints = {
      {"cell_size", &p.cell_size},
      {"normal_step", &p.normal_step},
      {"link_window", &p.link_window},
      {"min_table_nodes", &p.min_table_nodes},
      {"ransac_iterations", &p.ransac_iterations},
      {"min_object_points", &p.min_object_points},
  };
  if (auto it = doubles.find(name); it != doubles.end()) {
    *it->second = value;
  } else if (auto jt = ints.find(name); jt != ints.end()) {
    *jt->second = static_cast<int>(value);
  } else if (name == "refine") {
    p.refine = value != 0.0;
  } else if (name == "link_parts") {
    p.link_parts = value != 0.0;
  } else {
    return InvalidArgumentError("--param: unknown detection parameter '" +
                                name + "'");
  }
  return perception::ValidateDetectionParams(p);
}

StatusOr<std::vector<std::vector<int>>> Segment(
    const std::string& method, const perception::PointCloud& cloud,
    const perception::DetectionParams& params) {
  if (method == "engram") {
    ASSIGN_OR_RETURN(auto detection, perception::DetectObjects(cloud, params));
    std::vector<std::vector<int>> segments;
    for (auto& object : detection.objects) {
      segments.push_back(std::move(object.indices));
    }
    return segments;
  }
  if (method == "euclidean") {
    return perception::EuclideanClusterSegments(cloud, {}, params);
  }
  return perception::LccpSegments(cloud, {}, params);
}

}  // namespace

int RunSegmentEval(const std::vector<std::string>& args) {
  auto flags = Flags::Parse(args, {"method", "unit", "iou", "param"},
                            {"json", "verbose", "help"});
  if (!flags.ok()) {
    std::fprintf(stderr, "engram segment-eval: %s\n%s",
                 flags.status().message().c_str(), kSegmentEvalUsage);
    return kExitUsage;
  }
  if (flags->Has("help")) {
    std::fputs(kSegmentEvalUsage, stdout);
    return kExitOk;
  }
  if (flags->positional().size() > 1) {
    std::fprintf(stderr, "engram segment-eval: at most one DIR\n%s",
                 kSegmentEvalUsage);
    return kExitUsage;
  }
  std::vector<std::string> methods = flags->GetAll("method");
  if (methods.empty()) methods = {"engram", "euclidean", "lccp"};
  for (const std::string& m : methods) {
    if (m != "engram" && m != "euclidean" && m != "lccp") {
      std::fprintf(stderr,
                   "engram segment-eval: --method must be engram, euclidean "
                   "or lccp, not '%s'\n",
                   m.c_str());
      return kExitUsage;
    }
  }
  perception::ScoringParams scoring;
  const std::string unit = flags->GetOr("unit", "object");
  if (unit == "part") {
    scoring.unit = perception::GroundTruthUnit::kPart;
  } else if (unit != "object") {
    std::fprintf(stderr,
                 "engram segment-eval: --unit must be object or part\n");
    return kExitUsage;
  }
  auto iou = flags->GetDouble("iou", scoring.iou_threshold);
  if (!iou.ok() || !(*iou > 0.0 && *iou <= 1.0)) {
    std::fprintf(stderr, "engram segment-eval: --iou must be in (0, 1]\n");
    return kExitUsage;
  }
  scoring.iou_threshold = *iou;
  perception::DetectionParams params;
  for (const std::string& assignment : flags->GetAll("param")) {
    if (Status s = SetParam(assignment, params); !s.ok()) {
      std::fprintf(stderr, "engram segment-eval: %s\n", s.message().c_str());
      return kExitUsage;
    }
  }
  const std::string dir = flags->positional().empty()
                              ? std::string("../shared/data/scenes/mosd")
                              : flags->positional()[0];
  auto scenes = ListScenes(dir);
  if (!scenes.ok()) {
    std::fprintf(stderr, "engram segment-eval: %s\n",
                 scenes.status().ToString().c_str());
    return kExitFailure;
  }
  const bool verbose = flags->Has("verbose");
  // tallies[method][group]
  std::map<std::string, std::map<std::string, Tally>> tallies;
  nlohmann::json per_scene = nlohmann::json::array();
  for (const Scene& scene : *scenes) {
    perception::CloudReadOptions options;
    options.keep_non_finite = true;
    auto loaded = perception::ReadPointCloudFile(scene.path, options);
    if (!loaded.ok()) {
      std::fprintf(stderr, "engram segment-eval: %s\n",
                   loaded.status().ToString().c_str());
      return kExitFailure;
    }
    const perception::PointCloud& cloud = loaded->cloud;
    if (!cloud.has_labels()) {
      std::fprintf(stderr, "engram segment-eval: %s: no label field\n",
                   scene.path.c_str());
      return kExitFailure;
    }
    for (const std::string& method : methods) {
      const auto start = std::chrono::steady_clock::now();
      const double cpu_start = ThreadCpuSeconds();
      auto segments = Segment(method, cloud, params);
      const double seconds = ThreadCpuSeconds() - cpu_start;
      const double wall_seconds = std::chrono::duration<double>(
                                      std::chrono::steady_clock::now() - start)
                                      .count();
      perception::SegmentationScore score;
      if (segments.ok()) {
        auto scored =
            perception::ScoreSegmentation(cloud.labels, *segments, scoring);
        if (!scored.ok()) {
          std::fprintf(stderr, "engram segment-eval: %s: %s\n",
                       scene.path.c_str(), scored.status().ToString().c_str());
          return kExitFailure;
        }
        score = *scored;
      } else {
        // A method that finds nothing still faces the scene's objects.
        auto scored = perception::ScoreSegmentation(cloud.labels, {}, scoring);
        if (scored.ok()) score = *scored;
        std::fprintf(stderr, "engram segment-eval: %s: %s: %s\n",
                     scene.path.c_str(), method.c_str(),
                     segments.status().ToString().c_str());
      }
      for (const char* group : {"all", GroupOf(scene)}) {
        Tally& t = tallies[method][group];
        t.score.Add(score);
        t.seconds += seconds;
        t.wall_seconds += wall_seconds;
        ++t.scenes;
      }
      per_scene.push_back({{"scene", scene.number},
                           {"group", GroupOf(scene)},
                           {"method", method},
                           {"objects", score.objects},
                           {"segments", score.segments},
                           {"matched", score.matched},
                           {"over_segmented", score.over_segmented},
                           {"under_segmented", score.under_segmented},
                           {"cpu_ms", 1e3 * seconds},
                           {"wall_ms", 1e3 * wall_seconds}});
      if (verbose) {
        std::fprintf(stderr,
                     "%s%-3d %-10s %-9s objects %d segments %d matched %d "
                     "over %d under %d  %.1f ms cpu\n",
                     scene.generated ? "scene_" : "learn", scene.number,
                     GroupOf(scene), method.c_str(), score.objects,
                     score.segments, score.matched, score.over_segmented,
                     score.under_segmented, 1e3 * seconds);
      }
    }
  }
  const std::vector<std::string> groups = {
      "all", "boxes", "stacked", "occluded", "cylinders", "generated"};
  if (flags->Has("json")) {
    nlohmann::json out;
    out["iou_threshold"] = scoring.iou_threshold;
    out["unit"] = unit;
    for (const std::string& method : methods) {
      for (const std::string& group : groups) {
        if (tallies[method].count(group)) {
          out["methods"][method][group] = TallyJson(tallies[method][group]);
        }
      }
    }
    out["scenes"] = per_scene;
    std::printf("%s\n", out.dump(2).c_str());
    return kExitOk;
  }
  std::printf("IoU >= %.2f, ground truth per %s, %zu scenes of %s\n",
              scoring.iou_threshold, unit.c_str(), scenes->size(), dir.c_str());
  std::printf("%-10s %-10s %6s %7s %8s %7s %7s %7s %5s %6s %8s %8s\n", "method",
              "group", "scenes", "objects", "segments", "prec", "recall", "F1",
              "over", "under", "cpu_ms", "wall_ms");
  for (const std::string& method : methods) {
    for (const std::string& group : groups) {
      if (tallies[method].count(group)) {
        PrintRow(method, group, tallies[method][group]);
      }
    }
  }
  return kExitOk;
}

}  // namespace engram::tools
