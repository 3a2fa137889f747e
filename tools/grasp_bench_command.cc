// `engram grasp-bench`: the paper's 40-object pick-and-place experiment in
// MuJoCo (docs/grasp_bench.md), with the three ways of choosing a grasp side
// by side.
#include <sys/stat.h>

#include <cstdio>
#include <fstream>
#include <set>
#include <sstream>

#include "common/flags.h"
#include "tools/commands.h"
#include "tools/grasp_bench/bench_object.h"
#include "tools/grasp_bench/http_backend.h"
#include "tools/grasp_bench/protocol.h"
#include "tools/grasp_bench/report.h"

namespace engram::tools {
namespace {

constexpr const char* kUsage =
    "usage: engram grasp-bench [--ycb DIR] [--generated-only] [--seed N]\n"
    "         [--trials N] [--rounds 1|2] [--objects 1,2,...]\n"
    "         [--methods engram,shafii2016,no_affordance] [--view-voxel M]\n"
    "         [--unknown-threshold D | --relative-threshold F]\n"
    "         [--normals sensor|centroid] [--no-table-check]\n"
    "         [--sign-rule third_moment|third_moment_x]\n"
    "         [--server HOST:PORT [--token T]]\n"
    "         [--markdown OUT.md] [--json OUT.json] [--svg-dir DIR]\n"
    "         [--quiet]\n"
    "Runs the grasp benchmark: teaches objects 1-6 (and 7-8 in round 2) by\n"
    "demonstrations found in the simulator, then grasps every object\n"
    "--trials times per round with each method, and prints the tables.\n"
    "--ycb defaults to ../shared/data/meshes/ycb (objects 25-40); without\n"
    "it, --generated-only runs objects 1-24 only. --svg-dir writes a picture\n"
    "of the first trial of every object and method in the last round.\n"
    "--unknown-threshold sets a fixed Unknown distance, --relative-threshold\n"
    "the factor of the spread rule (for sensitivity studies; the default is\n"
    "engram's); --normals centroid, --no-table-check and --sign-rule\n"
    "third_moment_x switch to the earlier rules (ablations). --server "
    "sends\n"
    "every teach and grasp to a live engramd (a fresh knowledge base; a\n"
    "teacher token), engram's method only.\n";

StatusOr<std::vector<int>> ParseIntList(const std::string& text) {
  std::vector<int> out;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    ASSIGN_OR_RETURN(long long v, ParseInt(item));
    out.push_back(static_cast<int>(v));
  }
  return out;
}

bool WriteFile(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  return static_cast<bool>(out);
}

int Fail(const std::string& message) {
  std::fprintf(stderr, "engram grasp-bench: %s\n", message.c_str());
  return kExitFailure;
}

}  // namespace

int RunGraspBench(const std::vector<std::string>& args) {
  auto flags = Flags::Parse(
      args,
      {"ycb", "seed", "trials", "rounds", "objects", "methods", "view-voxel",
       "unknown-threshold", "relative-threshold", "normals", "sign-rule",
       "markdown", "json", "svg-dir", "server", "token"},
      {"help", "generated-only", "quiet", "no-table-check"});
  if (!flags.ok() || flags->Has("help") || !flags->positional().empty()) {
    if (!flags.ok()) {
      std::fprintf(stderr, "engram grasp-bench: %s\n",
                   flags.status().message().c_str());
    }
    const bool help = flags.ok() && flags->Has("help");
    std::fputs(kUsage, help ? stdout : stderr);
    return help ? kExitOk : kExitUsage;
  }
  grasp_bench::BenchmarkParams params;
  auto seed = flags->GetInt("seed", 1);
  auto trials = flags->GetInt("trials", params.trials_per_object);
  auto rounds = flags->GetInt("rounds", params.rounds);
  auto voxel = flags->GetDouble("view-voxel", params.view_voxel);
  auto threshold = flags->GetDouble("unknown-threshold",
                                    params.affordance.unknown_threshold);
  for (const Status& s : {seed.status(), trials.status(), rounds.status(),
                          voxel.status(), threshold.status()}) {
    if (!s.ok()) {
      std::fprintf(stderr, "engram grasp-bench: %s\n", s.message().c_str());
      return kExitUsage;
    }
  }
  if (*seed < 0) {
    std::fprintf(stderr, "engram grasp-bench: --seed must be >= 0\n");
    return kExitUsage;
  }
  params.seed = static_cast<uint64_t>(*seed);
  params.trials_per_object = static_cast<int>(*trials);
  params.rounds = static_cast<int>(*rounds);
  params.view_voxel = *voxel;
  params.affordance.unknown_threshold = *threshold;
  if (flags->Has("unknown-threshold")) {
    params.affordance.unknown_rule = models::UnknownRule::kAbsolute;
  }
  auto relative = flags->GetDouble("relative-threshold",
                                   params.affordance.relative_threshold);
  if (!relative.ok()) {
    std::fprintf(stderr, "engram grasp-bench: %s\n",
                 relative.status().message().c_str());
    return kExitUsage;
  }
  params.affordance.relative_threshold = *relative;
  if (flags->Has("relative-threshold")) {
    params.affordance.unknown_rule = models::UnknownRule::kRelativeToSpread;
  }
  if (Status valid = models::ValidateParams(params.affordance); !valid.ok()) {
    std::fprintf(stderr, "engram grasp-bench: affordance threshold: %s\n",
                 valid.message().c_str());
    return kExitUsage;
  }
  if (auto normals = flags->Get("normals")) {
    if (*normals == "centroid") {
      params.grasp.viewpoint.reset();
    } else if (*normals != "sensor") {
      std::fprintf(stderr,
                   "engram grasp-bench: --normals must be sensor or "
                   "centroid\n");
      return kExitUsage;
    }
  }
  if (flags->Has("no-table-check")) params.grasp.check_table = false;
  if (auto rule = flags->Get("sign-rule")) {
    auto parsed = perception::ParseSignRule(*rule);
    if (!parsed.ok()) {
      std::fprintf(stderr, "engram grasp-bench: --sign-rule: %s\n",
                   parsed.status().message().c_str());
      return kExitUsage;
    }
    params.grasp.good.sign_rule = *parsed;
  }
  if (auto methods = flags->Get("methods")) {
    params.methods.clear();
    std::stringstream in(*methods);
    std::string name;
    while (std::getline(in, name, ',')) {
      auto m = grasp_bench::ParseGraspMethod(name);
      if (!m.ok()) {
        std::fprintf(stderr, "engram grasp-bench: --methods: %s\n",
                     m.status().message().c_str());
        return kExitUsage;
      }
      params.methods.push_back(*m);
    }
  }
  if (Status valid = grasp_bench::ValidateParams(params); !valid.ok()) {
    std::fprintf(stderr, "engram grasp-bench: %s\n", valid.message().c_str());
    return kExitUsage;
  }

  std::vector<grasp_bench::BenchObject> objects;
  if (flags->Has("generated-only")) {
    objects = grasp_bench::GeneratedObjects();
  } else {
    const std::string ycb = flags->GetOr("ycb", "../shared/data/meshes/ycb");
    struct stat st;
    if (stat(ycb.c_str(), &st) != 0) {
      return Fail("no YCB meshes at " + ycb +
                  " (give --ycb DIR, or --generated-only for objects 1-24)");
    }
    auto all = grasp_bench::BenchmarkObjects(ycb);
    if (!all.ok()) return Fail(all.status().ToString());
    objects = std::move(*all);
  }
  // The taught objects always take part; --objects adds the others.
  if (auto list = flags->Get("objects")) {
    auto numbers = ParseIntList(*list);
    if (!numbers.ok()) {
      std::fprintf(stderr, "engram grasp-bench: --objects: %s\n",
                   numbers.status().message().c_str());
      return kExitUsage;
    }
    std::set<int> keep(numbers->begin(), numbers->end());
    for (int n : params.round_one_taught) keep.insert(n);
    if (params.rounds == 2) {
      for (int n : params.round_two_taught) keep.insert(n);
    }
    std::vector<grasp_bench::BenchObject> chosen;
    for (auto& o : objects) {
      if (keep.count(o.number)) chosen.push_back(std::move(o));
    }
    objects = std::move(chosen);
  }

  const bool quiet = flags->Has("quiet");
  if (flags->Has("svg-dir")) params.record_frames = true;
  std::unique_ptr<grasp_bench::EngramBackend> backend;
  if (auto server = flags->Get("server")) {
    // engramd keeps its own parameters: --unknown-threshold belongs to its
    // command line then.
    grasp_bench::HttpBackendOptions options;
    const size_t colon = server->rfind(':');
    auto port = colon == std::string::npos
                    ? StatusOr<long long>(InvalidArgumentError("no port"))
                    : ParseInt(server->substr(colon + 1));
    if (!port.ok() || *port < 1 || *port > 65535) {
      std::fprintf(stderr,
                   "engram grasp-bench: --server must be HOST:PORT, not "
                   "'%s'\n",
                   server->c_str());
      return kExitUsage;
    }
    options.host = server->substr(0, colon);
    options.port = static_cast<int>(*port);
    options.token = flags->GetOr("token", "");
    if (!flags->Has("methods")) {
      params.methods = {grasp_bench::GraspMethod::kEngram};
    }
    // The wire carries no viewpoint: the server orients normals away from
    // the view's centroid, and the demonstrations must pass its test.
    params.grasp.viewpoint.reset();
    backend = grasp_bench::MakeHttpBackend(options);
  } else {
    backend =
        grasp_bench::MakeInProcessBackend(params.grasp, params.affordance);
  }
  auto result = grasp_bench::RunGraspBenchmark(
      objects, params, *backend, [&](const std::string& line) {
        if (!quiet) std::fprintf(stderr, "%s\n", line.c_str());
      });
  if (!result.ok()) return Fail(result.status().ToString());

  const std::string markdown = grasp_bench::SummaryMarkdown(*result, params);
  std::printf(
      "%s\n%zu objects, %zu trials: %.0f s wall (scenes %.0f, teaching %.0f, "
      "engram's answers %.0f, executions %.0f), %.0f s simulated\n",
      markdown.c_str(), objects.size(), result->trials.size(),
      result->wall_seconds, result->prepare_seconds, result->teach_seconds,
      result->plan_seconds, result->execute_seconds, result->simulated_seconds);
  if (auto path = flags->Get("markdown")) {
    if (!WriteFile(*path, markdown)) return Fail("cannot write " + *path);
  }
  if (auto path = flags->Get("json")) {
    if (!WriteFile(*path, grasp_bench::ResultJson(*result, params))) {
      return Fail("cannot write " + *path);
    }
  }
  if (auto dir = flags->Get("svg-dir")) {
    // The first trial of every object, per method, in the last round.
    for (const auto& t : result->trials) {
      if (t.round != params.rounds || t.trial != 0 || t.candidate < 0) {
        continue;
      }
      const perception::PointCloud* view = nullptr;
      for (const auto& v : result->views) {
        if (v.object == t.object && v.trial == t.trial) view = &v.view;
      }
      if (view == nullptr) continue;
      const std::string method(grasp_bench::GraspMethodName(t.method));
      const std::string title =
          std::to_string(t.object) + " " + t.object_name + " (" + t.pose +
          "), " + method + ": " +
          std::string(grasp_bench::GraspOutcomeName(t.outcome));
      const double opening = t.execution.frames.size() > 2
                                 ? t.execution.frames[2].opening
                                 : params.scene.gripper.max_opening;
      const std::string path =
          *dir + "/grasp_" + std::to_string(t.object) + "_" + method + ".svg";
      const std::string svg = grasp_bench::GraspSvg(
          *view, t.X_WG, opening, params.scene.gripper, title);
      if (!WriteFile(path, svg)) return Fail("cannot write " + path);
    }
  }
  return kExitOk;
}

}  // namespace engram::tools
