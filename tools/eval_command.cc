// `engram eval DATASET ...`: the simulated-teacher evaluation (docs/design.md
// section 9) of descriptor + learner configurations on a dataset directory, and
// (--task affordance) the measurement behind the affordance Unknown
// threshold. docs/evaluation.md shows the results and the commands.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>

#include "common/flags.h"
#include "tools/commands.h"
#include "tools/eval/affordance_threshold.h"
#include "tools/eval/features.h"
#include "tools/eval/http_learner.h"
#include "tools/eval/learners.h"
#include "tools/eval/open_set.h"
#include "tools/eval/progress_bar.h"
#include "tools/eval/report.h"
#include "tools/eval/simulated_teacher.h"
#include "tools/eval/view_index.h"

namespace engram::tools {
namespace {

namespace fs = std::filesystem;

constexpr const char* kEvalUsage =
    "usage: engram eval DATASET [--runs N] [--seed S] [--out DIR]\n"
    "         [--descriptors SPEC,...] [--learners SPEC,...] [--threads N]\n"
    "         [--cache DIR] [--initial-views N] [--threshold T]\n"
    "         [--breakpoint N] [--task category|affordance|open-set]\n"
    "         [--colour SPACE:BINS[:joint]] [--unknown-rule R]\n"
    "         [--unknown-threshold T] [--teach-views N] [--test-views N]\n"
    "         [--taught-fraction F]\n"
    "         [--server URL [--token T] [--timeout S] [--compare]]\n"
    "Runs the simulated teacher N times (--runs 10, seeds S..S+N-1)\n"
    "for every descriptor x learner pair and writes to DIR (default\n"
    "out/eval): summary.md (the paper's columns), summary.json, and per\n"
    "configuration run_<seed>.json (every iteration), accuracy_<seed>.svg\n"
    "and learned.svg.\n"
    "DATASET: one folder per category (Washington / engram datagen layout)\n"
    "  or a flat folder of CATEGORY_INSTANCE_SEQ_FRAME.pcd files.\n"
    "descriptors: good[:BINS[:SIGN_RULE]] (sign rules third_moment,\n"
    "  per_axis_count, published), esf, vfh. Default: good.\n"
    "learners: nb (default count mode), nb-point_counts,\n"
    "  nb-scaled_mass[:MASS] (mass per projection),\n"
    "  nb-normalized, nn (nearest neighbour). Default: nb.\n"
    "learners may end in +colour:MASS: the colour histogram of --colour\n"
    "  (default hsv:8) joins the shape with that mass.\n"
    "--open-set: the simulated teacher's open-set variant: naive Bayes\n"
    "  answers Unknown by engramd's rule, and a view of each new category\n"
    "  is asked about before it is introduced (the rate answered Unknown\n"
    "  is reported beside the paper's columns).\n"
    "--task open-set: per split (--runs) teaches --taught-fraction (0.5)\n"
    "  of the categories, --teach-views (6) views each from 70% of their\n"
    "  instances, asks --test-views (10) views per category of the other\n"
    "  instances and of the untaught categories; --unknown-rule\n"
    "  (relative_likelihood, nearest_view, none; several comma-separated)\n"
    "  deciding by the confidence curves (--decide confidence) or at\n"
    "  --unknown-threshold (--decide threshold). Writes open_set.md/.json,\n"
    "  roc.svg and\n"
    "  reliability_<learner>.svg.\n"
    "--task affordance: needs engram datagen ground truth; measures\n"
    "  table-frame GOOD nearest-neighbour distances and sweeps the Unknown\n"
    "  threshold (writes affordance.md / affordance.json).\n"
    "--server URL: the learner is a live engramd, driven over HTTP (teach =\n"
    "  POST /v1/categories/C/views, ask = POST /v1/recognize); its knowledge\n"
    "  base must be empty and the token an admin's (categories are deleted\n"
    "  between runs). Descriptor and learner default to the server's;\n"
    "  others are refused. --compare also runs the in-process learner and\n"
    "  fails unless every run is identical. Token default $ENGRAM_TOKEN.\n"
    "  Exit codes: 3 the server answered an error, 4 no answer.\n";

int Usage(const std::string& message) {
  std::fprintf(stderr, "engram eval: %s\n%s", message.c_str(), kEvalUsage);
  return kExitUsage;
}

int Fail(const Status& status, int exit_code = kExitFailure) {
  std::fprintf(stderr, "engram eval: %s\n", status.ToString().c_str());
  return exit_code;
}

Status WriteText(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
  out.close();
  if (!out) return InternalError(path.string() + ": cannot write");
  return OkStatus();
}

double SecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
      .count();
}

// The instance a view belongs to: its folder in the datagen / Washington
// folder layout, or CATEGORY_INSTANCE of a flat file name.
std::string InstanceOf(const std::string& path, const std::string& layout) {
  const fs::path p(path);
  if (layout == "folders") return p.parent_path().string();
  std::string stem = p.stem().string();
  for (int i = 0; i < 2; ++i) {
    const size_t u = stem.rfind('_');
    if (u != std::string::npos) stem = stem.substr(0, u);
  }
  return stem;
}

int RunOpenSetTask(const Flags& flags, const eval::ViewIndex& index,
                   const eval::TeacherDataset& dataset,
                   const std::vector<eval::DescriptorSpec>& descriptors,
                   const std::vector<eval::LearnerSpec>& learners,
                   const std::vector<eval::FeatureStore>& features,
                   const eval::FeatureStore* colour, const fs::path& out,
                   long seed, long runs,
                   std::chrono::steady_clock::time_point start) {
  eval::OpenSetParams base;
  base.seed = static_cast<uint64_t>(seed);
  base.splits = static_cast<int>(runs);
  auto threshold = flags.GetDouble("unknown-threshold", base.threshold);
  auto teach = flags.GetInt("teach-views", base.teach_views);
  auto test = flags.GetInt("test-views", base.test_views);
  auto fraction = flags.GetDouble("taught-fraction", base.taught_fraction);
  if (!threshold.ok() || !teach.ok() || !test.ok() || !fraction.ok()) {
    return Usage(
        "--unknown-threshold, --teach-views, --test-views and "
        "--taught-fraction take numbers");
  }
  base.threshold = *threshold;
  base.teach_views = static_cast<int>(*teach);
  base.test_views = static_cast<int>(*test);
  base.taught_fraction = *fraction;
  const std::string decide = flags.GetOr(
      "decide", models::RecognizerParams{}.decide_by_confidence ? "confidence"
                                                                : "threshold");
  if (decide != "confidence" && decide != "threshold") {
    return Usage("--decide must be confidence or threshold");
  }
  base.decide_by_confidence = decide == "confidence";
  std::vector<models::CategoryRule> rules;
  for (const auto& r : SplitCommaList(flags.GetOr(
           "unknown-rule", std::string(models::CategoryRuleName(
                               models::RecognizerParams{}.rule))))) {
    auto rule = models::ParseCategoryRule(r);
    if (!rule.ok()) return Usage(rule.status().message());
    rules.push_back(*rule);
  }
  std::vector<std::string> instance_of;
  for (const auto& p : index.paths) {
    instance_of.push_back(InstanceOf(p, index.layout));
  }
  std::vector<eval::OpenSetResult> results;
  ProgressBar bar("open set");
  const long total =
      static_cast<long>(descriptors.size() * learners.size() * rules.size());
  long done = 0;
  for (size_t d = 0; d < descriptors.size(); ++d) {
    for (const auto& learner : learners) {
      for (models::CategoryRule rule : rules) {
        eval::OpenSetParams p = base;
        p.rule = rule;
        auto r = eval::RunOpenSetStudy(dataset, instance_of, learner,
                                       features[d], colour, p);
        if (!r.ok()) {
          bar.Finish();
          return Fail(r.status());
        }
        r->learner = descriptors[d].Label() + " + " + learner.name;
        results.push_back(*std::move(r));
        bar.Update(++done, total, results.back().learner);
      }
    }
  }
  bar.Finish();
  const std::string md = eval::OpenSetMarkdown(results);
  Status s = WriteText(out / "open_set.md", md);
  if (s.ok()) s = WriteText(out / "open_set.json", eval::OpenSetJson(results));
  if (s.ok()) {
    s = WriteText(out / "roc.svg",
                  eval::OpenSetRocSvg(results, "Unknown decision: ROC"));
  }
  for (size_t i = 0; i < results.size() && s.ok(); ++i) {
    s = WriteText(out / ("reliability_" + std::to_string(i) + ".svg"),
                  eval::OpenSetReliabilitySvg(
                      results[i], "Reliability: " + results[i].learner));
  }
  if (!s.ok()) return Fail(s);
  std::fputs(md.c_str(), stdout);
  std::printf("\ntotal %.1f s; wrote %s\n", SecondsSince(start),
              (out / "open_set.md").c_str());
  return kExitOk;
}

}  // namespace

int RunEval(const std::vector<std::string>& args) {
  auto flags = Flags::Parse(args,
                            {"runs",
                             "seed",
                             "out",
                             "descriptors",
                             "learners",
                             "threads",
                             "cache",
                             "initial-views",
                             "threshold",
                             "breakpoint",
                             "task",
                             "server",
                             "token",
                             "timeout",
                             "colour",
                             "unknown-rule",
                             "unknown-threshold",
                             "teach-views",
                             "test-views",
                             "taught-fraction",
                             "decide"},
                            {"help", "compare", "open-set"});
  if (!flags.ok()) return Usage(flags.status().message());
  if (flags->Has("help")) {
    std::fputs(kEvalUsage, stdout);
    return kExitOk;
  }
  if (flags->positional().size() != 1) return Usage("give exactly one DATASET");
  const std::string root = flags->positional()[0];
  auto runs = flags->GetInt("runs", 10);
  auto seed = flags->GetInt("seed", 1);
  auto threads = flags->GetInt("threads", 1);
  if (!runs.ok() || *runs < 1 || *runs > 10000) {
    return Usage("--runs must be an integer in 1..10000");
  }
  if (!seed.ok() || *seed < 0) return Usage("--seed must be an integer >= 0");
  if (!threads.ok() || *threads < 1 || *threads > 64) {
    return Usage("--threads must be an integer in 1..64");
  }
  eval::TeacherParams teacher;
  auto initial = flags->GetInt("initial-views", teacher.initial_views);
  auto threshold = flags->GetDouble("threshold", teacher.threshold);
  auto breakpoint = flags->GetInt("breakpoint", teacher.breakpoint);
  if (!initial.ok() || !threshold.ok() || !breakpoint.ok()) {
    return Usage("--initial-views, --threshold and --breakpoint take numbers");
  }
  teacher.initial_views = static_cast<int>(*initial);
  teacher.threshold = *threshold;
  teacher.breakpoint = static_cast<int>(*breakpoint);
  teacher.probe_new_categories = flags->Has("open-set");
  if (Status s = eval::ValidateParams(teacher); !s.ok()) {
    return Usage(s.message());
  }
  const fs::path out = flags->GetOr("out", "out/eval");
  const std::string task = flags->GetOr("task", "category");

  std::vector<eval::DescriptorSpec> descriptors;
  for (const auto& d : SplitCommaList(flags->GetOr("descriptors", "good"))) {
    auto spec = eval::ParseDescriptorSpec(d);
    if (!spec.ok()) return Usage(spec.status().message());
    descriptors.push_back(*spec);
  }
  std::vector<eval::LearnerSpec> learners;
  for (const auto& l : SplitCommaList(flags->GetOr("learners", "nb"))) {
    auto spec = eval::ParseLearnerSpec(l);
    if (!spec.ok()) return Usage(spec.status().message());
    if (flags->Has("open-set")) {
      const models::RecognizerParams served;
      spec->rule = served.rule;
      spec->threshold = served.unknown_threshold;
      spec->decide_by_confidence =
          flags->GetOr("decide", served.decide_by_confidence
                                     ? "confidence"
                                     : "threshold") == "confidence";
      auto t = flags->GetDouble("unknown-threshold", served.unknown_threshold);
      if (!t.ok()) return Usage("--unknown-threshold takes a number");
      spec->threshold = *t;
      spec->name +=
          spec->decide_by_confidence ? "+open_set" : "+open_set_threshold";
    }
    learners.push_back(*spec);
  }
  if (descriptors.empty() || learners.empty()) {
    return Usage("--descriptors and --learners need at least one entry");
  }
  // --server: one configuration, the server's, run over HTTP (and with
  // --compare in process too); remote[l] says which learners go over HTTP.
  std::vector<bool> remote(learners.size(), false);
  std::unique_ptr<client::Client> server;
  if (flags->Has("compare") && !flags->Has("server")) {
    return Usage("--compare needs --server URL");
  }
  if (flags->Has("server")) {
    if (task != "category") return Usage("--server runs --task category only");
    auto address = ParseServerUrl(*flags->Get("server"));
    if (!address.ok()) return Usage(address.status().message());
    auto timeout = flags->GetDouble("timeout", 30);
    if (!timeout.ok() || !(*timeout > 0) || *timeout > 3600) {
      return Usage("--timeout must be a number of seconds in (0, 3600]");
    }
    client::ClientOptions co;
    co.host = address->host;
    co.port = address->port;
    const char* env_token = std::getenv("ENGRAM_TOKEN");
    co.token = flags->GetOr("token", env_token != nullptr ? env_token : "");
    co.timeout_ms = static_cast<int>(*timeout * 1000);
    server = std::make_unique<client::Client>(co);
    auto config = eval::CheckServerForEvaluation(*server);
    if (!config.ok()) {
      const StatusCode code = config.status().code();
      return Fail(config.status(),
                  code == StatusCode::kUnavailable          ? kExitUnreachable
                  : code == StatusCode::kFailedPrecondition ? kExitFailure
                                                            : kExitServerError);
    }
    if (flags->Has("descriptors") || flags->Has("learners")) {
      if (descriptors.size() != 1 || learners.size() != 1) {
        return Usage("--server evaluates one descriptor and one learner");
      }
      if (Status s = eval::MatchServer(*config, descriptors[0], learners[0]);
          !s.ok()) {
        return Fail(s);
      }
    }
    descriptors = {config->descriptor};
    learners = {config->learner};
    remote = {true};
    if (flags->Has("compare")) {
      learners.push_back(config->learner);
      remote.push_back(false);
    }
    std::fprintf(stderr, "engram eval: learner = engramd at %s:%d (%s + %s)\n",
                 co.host.c_str(), co.port, config->descriptor.Label().c_str(),
                 config->learner.name.c_str());
  }
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) return Fail(InternalError(out.string() + ": " + ec.message()));

  const auto start = std::chrono::steady_clock::now();
  if (task == "affordance") {
    eval::AffordanceStudyParams params;
    params.seed = static_cast<uint64_t>(*seed);
    params.splits = static_cast<int>(*runs);
    params.threads = static_cast<int>(*threads);
    ProgressBar bar("table-frame GOOD");
    params.progress = [&bar](size_t done, size_t total) {
      bar.Update(static_cast<long>(done), static_cast<long>(total));
    };
    auto study = eval::RunAffordanceStudy(root, params);
    bar.Finish();
    if (!study.ok()) return Fail(study.status());
    if (Status s = WriteText(out / "affordance.md", study->markdown); !s.ok()) {
      return Fail(s);
    }
    if (Status s = WriteText(out / "affordance.json", study->json); !s.ok()) {
      return Fail(s);
    }
    std::fputs(study->markdown.c_str(), stdout);
    std::printf("\ntotal %.1f s; wrote %s\n", SecondsSince(start),
                (out / "affordance.md").c_str());
    return kExitOk;
  }
  if (task != "category" && task != "open-set") {
    return Usage("--task must be category, affordance or open-set");
  }
  bool wants_colour = false;
  for (const auto& l : learners)
    wants_colour = wants_colour || l.colour_mass > 0;
  if (wants_colour) {
    auto colour =
        eval::ParseDescriptorSpec("colour:" + flags->GetOr("colour", "hsv:8"));
    if (!colour.ok()) return Usage(colour.status().message());
    descriptors.push_back(*colour);
  }

  auto index = eval::IndexViews(root);
  if (!index.ok()) return Fail(index.status());
  std::fprintf(stderr, "engram eval: %zu views of %zu categories (%s layout)\n",
               index->paths.size(), index->categories.size(),
               index->layout.c_str());

  eval::FeatureOptions options;
  options.threads = static_cast<int>(*threads);
  options.cache_dir = flags->GetOr("cache", "");
  ProgressBar feature_bar("descriptors");
  options.progress = [&feature_bar](size_t done, size_t total) {
    feature_bar.Update(static_cast<long>(done), static_cast<long>(total));
  };
  const auto feature_start = std::chrono::steady_clock::now();
  auto features = eval::ComputeFeatures(index->paths, descriptors, options);
  feature_bar.Finish();
  if (!features.ok()) return Fail(features.status());
  const double feature_seconds = SecondsSince(feature_start);

  // Every configuration sees the same views: those every descriptor could
  // describe.
  eval::TeacherDataset dataset;
  dataset.categories = index->categories;
  dataset.views.resize(index->categories.size());
  size_t dropped = 0;
  for (size_t v = 0; v < index->paths.size(); ++v) {
    bool ok = true;
    for (const auto& store : *features) ok = ok && store[v].status.ok();
    if (ok) {
      dataset.views[index->category_of[v]].push_back(v);
    } else {
      ++dropped;
    }
  }
  if (dropped > 0) {
    std::fprintf(stderr,
                 "engram eval: %zu views left out (no descriptor: too few "
                 "points or unreadable)\n",
                 dropped);
  }
  for (size_t c = dataset.categories.size(); c-- > 0;) {
    if (dataset.views[c].empty()) {
      dataset.categories.erase(dataset.categories.begin() +
                               static_cast<long>(c));
      dataset.views.erase(dataset.views.begin() + static_cast<long>(c));
    }
  }

  // The colour histogram, when a learner uses it, is the last store and
  // not a descriptor of its own.
  const eval::FeatureStore* colour_store = nullptr;
  if (wants_colour) {
    colour_store = &features->back();
    descriptors.pop_back();
  }
  std::vector<std::string> relative_paths;
  for (const auto& p : index->paths) {
    relative_paths.push_back(fs::path(p).lexically_relative(root).string());
  }
  if (task == "open-set") {
    return RunOpenSetTask(*flags, *index, dataset, descriptors, learners,
                          *features, colour_store, out, *seed, *runs, start);
  }
  std::vector<eval::ConfigResult> configs;
  const long total_runs =
      static_cast<long>(descriptors.size() * learners.size()) * *runs;
  long runs_done = 0;
  ProgressBar run_bar("simulated teacher");
  for (size_t d = 0; d < descriptors.size(); ++d) {
    for (size_t l = 0; l < learners.size(); ++l) {
      const eval::LearnerSpec& learner_spec = learners[l];
      eval::ConfigResult config;
      config.descriptor = descriptors[d].Label();
      config.learner = (remote[l] ? "server-" : "") + learner_spec.name;
      size_t requests = 0;
      const auto protocol_start = std::chrono::steady_clock::now();
      for (long r = 0; r < *runs; ++r) {
        eval::TeacherParams p = teacher;
        p.seed = static_cast<uint64_t>(*seed + r);
        std::unique_ptr<eval::Learner> learner;
        eval::HttpLearner* http = nullptr;
        if (remote[l]) {
          auto h =
              std::make_unique<eval::HttpLearner>(server.get(), index->paths);
          http = h.get();
          learner = std::move(h);
        } else {
          learner =
              eval::MakeLearner(learner_spec, (*features)[d], colour_store);
        }
        auto result = eval::RunSimulatedTeacher(dataset, *learner, p);
        if (http != nullptr) {
          // Empty the server for the next run, also after a failure.
          bool unreachable = http->last_failure_unreachable();
          Status reset = unreachable ? OkStatus() : http->Reset();
          requests += http->requests();
          if (!result.ok() || !reset.ok()) {
            run_bar.Finish();
            unreachable = unreachable || http->last_failure_unreachable();
            const Status s = result.ok() ? reset : result.status();
            return Fail(s.WithContext("over HTTP"),
                        unreachable ? kExitUnreachable : kExitServerError);
          }
        }
        if (!result.ok()) {
          run_bar.Finish();
          return Fail(result.status().WithContext(config.descriptor + " + " +
                                                  config.learner));
        }
        config.runs.push_back(*std::move(result));
        run_bar.Update(++runs_done, total_runs,
                       config.descriptor + " + " + config.learner);
      }
      config.protocol_seconds = SecondsSince(protocol_start);
      if (remote[l]) {
        std::fprintf(stderr,
                     "engram eval: over HTTP: %zu requests in %.2f s "
                     "(%.2f ms each)\n",
                     requests, config.protocol_seconds,
                     requests > 0 ? 1e3 * config.protocol_seconds /
                                        static_cast<double>(requests)
                                  : 0.0);
      }
      const fs::path dir = out / (config.descriptor + "_" + config.learner);
      fs::create_directories(dir, ec);
      if (ec) return Fail(InternalError(dir.string() + ": " + ec.message()));
      const std::string title = config.descriptor + " + " + config.learner;
      for (const auto& run : config.runs) {
        const std::string s = std::to_string(run.seed);
        Status st =
            WriteText(dir / ("run_" + s + ".json"),
                      eval::ExperimentJson(run, config, relative_paths));
        if (st.ok()) {
          st = WriteText(dir / ("accuracy_" + s + ".svg"),
                         eval::AccuracyPlotSvg(run, title + ", seed " + s,
                                               teacher.threshold));
        }
        if (!st.ok()) return Fail(st);
      }
      if (Status st =
              WriteText(dir / "learned.svg",
                        eval::LearnedCategoriesPlotSvg(
                            config.runs, title + ": categories learned"));
          !st.ok()) {
        return Fail(st);
      }
      configs.push_back(std::move(config));
    }
  }
  run_bar.Finish();
  if (flags->Has("compare")) {
    // configs[0] ran over HTTP, configs[1] in process, seed by seed.
    for (size_t r = 0; r < configs[0].runs.size(); ++r) {
      if (auto diff =
              eval::FirstDifference(configs[0].runs[r], configs[1].runs[r])) {
        return Fail(InternalError("over HTTP and in process differ at seed " +
                                  std::to_string(configs[0].runs[r].seed) +
                                  ": " + *diff));
      }
    }
    std::printf(
        "over HTTP and in process: identical results in all %zu runs "
        "(protocol wall time %.2f s over HTTP, %.2f s in process)\n\n",
        configs[0].runs.size(), configs[0].protocol_seconds,
        configs[1].protocol_seconds);
  }
  const std::string markdown = eval::SummaryMarkdown(configs);
  if (Status s = WriteText(out / "summary.md", markdown); !s.ok()) {
    return Fail(s);
  }
  if (Status s = WriteText(out / "summary.json", eval::SummaryJson(configs));
      !s.ok()) {
    return Fail(s);
  }
  std::fputs(markdown.c_str(), stdout);
  std::printf(
      "\n%zu categories, %zu views; descriptors %.1f s (%d threads), total "
      "%.1f s; wrote %s\n",
      dataset.categories.size(), index->paths.size() - dropped, feature_seconds,
      options.threads, SecondsSince(start), (out / "summary.md").c_str());
  return kExitOk;
}

}  // namespace engram::tools
