// The learners on a local knowledge base: `engram teach`, `correct`, `ask`,
// `forget`, `teach-affordance`, `teach-grasp`, `grasp` and `knowledge`
// with `--knowledge k.db`, so that a person can try the category model,
// the affordance memory and the grasp memory without running a server.
// The knowledge base is engramd's SQLite database and the use cases are the
// server's (tools/local_knowledge.h); what a command prints is what
// `engram --server URL --json` prints for it, and `engram knowledge export`
// and `import` write and read the server's bundle.
//
// The flags that set the learners (--bins, --count-mode, --scaled-mass,
// --unknown-threshold, --relative-threshold) mean what they mean to engramd
// (server::ApplyLearnerFlags): GOOD's bins count when the knowledge base is
// created, the others on every run, as engramd's do on every start.
#include <sys/stat.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <memory>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "api/json_fields.h"
#include "api/messages.h"
#include "common/flags.h"
#include "models/grasp_memory.h"
#include "perception/pose.h"
#include "server/config.h"
#include "storage/copy_knowledge.h"
#include "storage/open_store.h"
#include "tools/commands.h"
#include "tools/local_knowledge.h"
#include "tools/remote/remote_common.h"

namespace engram::tools {
namespace {

using api::Json;
using remote::PrintJson;

// Prints a failure and returns the exit code for it: 2 for what the
// arguments got wrong (InvalidArgument), 1 for anything else.
int Fail(const char* command, const Status& status) {
  std::fprintf(stderr, "engram %s: %s\n", command, status.ToString().c_str());
  return status.code() == StatusCode::kInvalidArgument ? kExitUsage
                                                       : kExitFailure;
}

int Usage(const char* command, const std::string& why, const char* usage) {
  std::fprintf(stderr, "engram %s: %s\n%s", command, why.c_str(), usage);
  return kExitUsage;
}

// A command's flags and the options of the knowledge base it opens.
struct Invocation {
  std::optional<Flags> flags;
  server::ServiceOptions options;
  std::string path;
};

// Parses `args` (with --knowledge, --frame and the learner flags besides
// `value_flags`); returns an exit code when the command should stop (a
// usage error, or --help).
std::optional<int> ParseOrExit(const char* command, const char* usage,
                               const std::vector<std::string>& args,
                               std::set<std::string> value_flags,
                               Invocation& run) {
  value_flags.insert({"knowledge", "frame", "bins", "count-mode", "scaled-mass",
                      "unknown-threshold", "relative-threshold"});
  auto parsed = Flags::Parse(args, value_flags, {"help"});
  if (!parsed.ok()) return Usage(command, parsed.status().message(), usage);
  if (parsed->Has("help")) {
    std::fputs(usage, stdout);
    return kExitOk;
  }
  if (!parsed->Has("knowledge")) {
    return Usage(command, "--knowledge FILE is required", usage);
  }
  const Status learners = server::ApplyLearnerFlags(*parsed, &run.options);
  if (!learners.ok()) return Usage(command, learners.message(), usage);
  run.path = *parsed->Get("knowledge");
  run.flags = std::move(*parsed);
  return std::nullopt;
}

// The shape of every command over FILE...: each file's cloud loaded as the
// remote mode loads it, `call` run on it, and the answers printed as
// `engram --server URL --json` prints them: [{"file", "response"}, ...].
// Stops at the first failure, after printing the answers so far.
template <typename Call>
int ForEachFile(const char* command, const Flags& flags, const Call& call) {
  Json all = Json::array();
  for (const std::string& file : flags.positional()) {
    StatusOr<api::WireCloud> cloud =
        remote::LoadCloud(file, flags.GetOr("frame", "world"));
    // The reader's errors name the file already; the use case's do not.
    StatusOr<Json> answer =
        cloud.ok() ? call(*cloud) : StatusOr<Json>(cloud.status());
    if (!answer.ok()) {
      if (!all.empty()) PrintJson(all);
      return Fail(command, cloud.ok() ? answer.status().WithContext(file)
                                      : answer.status());
    }
    all.push_back({{"file", file}, {"response", *std::move(answer)}});
  }
  PrintJson(all);
  return kExitOk;
}

StatusOr<std::unique_ptr<LocalKnowledge>> OpenKnowledge(const Invocation& run,
                                                        bool must_exist) {
  return LocalKnowledge::Open(run.path, must_exist, run.options);
}

constexpr const char* kTeachUsage =
    "usage: engram teach --knowledge K.db --category NAME FILE... [--frame F]\n"
    "       [--bins N]   (GOOD of a new knowledge base)\n"
    "       [--count-mode point_counts|scaled_mass|normalized]\n"
    "       [--scaled-mass M]\n"
    "teach-category: every view in FILE... (.pcd, .ply, .txt) is a NAME\n"
    "(created if new). `engram correct` is the same, marked as corrections.\n";

int TeachOrCorrect(const char* command, const std::vector<std::string>& args,
                   bool correction) {
  Invocation run;
  if (auto exit = ParseOrExit(command, kTeachUsage, args, {"category"}, run)) {
    return *exit;
  }
  const std::string category = run.flags->GetOr("category", "");
  if (category.empty()) {
    return Usage(command, "--category NAME is required", kTeachUsage);
  }
  if (run.flags->positional().empty()) {
    return Usage(command, "give at least one FILE", kTeachUsage);
  }
  auto k = OpenKnowledge(run, /*must_exist=*/false);
  if (!k.ok()) return Fail(command, k.status());
  return ForEachFile(command, *run.flags, [&](const api::WireCloud& cloud) {
    api::TeachViewRequest r;
    r.cloud = cloud;
    r.correction = correction;
    return (*k)->TeachView(category, r);
  });
}

}  // namespace

int RunTeach(const std::vector<std::string>& args) {
  return TeachOrCorrect("teach", args, false);
}

int RunCorrect(const std::vector<std::string>& args) {
  return TeachOrCorrect("correct", args, true);
}

namespace {

constexpr const char* kAskUsage =
    "usage: engram ask --knowledge K.db FILE... [--table-normal x,y,z]\n"
    "                  [--top N] [--frame F]\n"
    "ask-category: per view, the category with its posterior (and the N\n"
    "best), and the affordance recognised from the table-frame GOOD (table\n"
    "normal default 0,0,1).\n";

}  // namespace

int RunAsk(const std::vector<std::string>& args) {
  Invocation run;
  if (auto exit =
          ParseOrExit("ask", kAskUsage, args, {"table-normal", "top"}, run)) {
    return *exit;
  }
  const Flags& flags = *run.flags;
  if (flags.positional().empty()) {
    return Usage("ask", "give at least one FILE", kAskUsage);
  }
  auto top = flags.GetInt("top", 5);
  if (!top.ok() || *top < 1 || *top > 100) {
    return Usage("ask", "--top must be an integer in 1..100", kAskUsage);
  }
  auto normal = remote::TableNormal(flags);
  if (!normal.ok()) return Usage("ask", normal.status().message(), kAskUsage);
  auto k = OpenKnowledge(run, /*must_exist=*/true);
  if (!k.ok()) return Fail("ask", k.status());
  return ForEachFile("ask", flags, [&](const api::WireCloud& cloud) {
    auto r = remote::ViewRequest<api::RecognizeRequest>(cloud, *normal);
    r.top = static_cast<int>(*top);
    return (*k)->Recognize(r);
  });
}

namespace {

constexpr const char* kForgetUsage =
    "usage: engram forget --knowledge K.db --category NAME\n"
    "Deletes a category and its views.\n";

}  // namespace

int RunForget(const std::vector<std::string>& args) {
  Invocation run;
  if (auto exit =
          ParseOrExit("forget", kForgetUsage, args, {"category"}, run)) {
    return *exit;
  }
  if (!run.flags->Has("category") || !run.flags->positional().empty()) {
    return Usage("forget", "give --category NAME", kForgetUsage);
  }
  auto k = OpenKnowledge(run, /*must_exist=*/true);
  if (!k.ok()) return Fail("forget", k.status());
  StatusOr<Json> answer = (*k)->DeleteCategory(*run.flags->Get("category"));
  if (!answer.ok()) return Fail("forget", answer.status());
  PrintJson(*answer);
  return kExitOk;
}

namespace {

constexpr const char* kTeachAffordanceUsage =
    "usage: engram teach-affordance --knowledge K.db --affordance NAME\n"
    "       FILE... [--table-normal x,y,z] [--frame F]\n"
    "       [--unknown-threshold X | --relative-threshold X]\n"
    "teach-affordance: each object, in the pose it has on the table (its\n"
    "table-frame GOOD), affords NAME; prints the instance ids.\n";

}  // namespace

int RunTeachAffordance(const std::vector<std::string>& args) {
  Invocation run;
  if (auto exit = ParseOrExit("teach-affordance", kTeachAffordanceUsage, args,
                              {"affordance", "table-normal"}, run)) {
    return *exit;
  }
  const Flags& flags = *run.flags;
  const std::string affordance = flags.GetOr("affordance", "");
  if (affordance.empty() || flags.positional().empty()) {
    return Usage("teach-affordance", "give --affordance NAME and FILE...",
                 kTeachAffordanceUsage);
  }
  auto normal = remote::TableNormal(flags);
  if (!normal.ok()) {
    return Usage("teach-affordance", normal.status().message(),
                 kTeachAffordanceUsage);
  }
  auto k = OpenKnowledge(run, /*must_exist=*/false);
  if (!k.ok()) return Fail("teach-affordance", k.status());
  return ForEachFile(
      "teach-affordance", flags, [&](const api::WireCloud& cloud) {
        return (*k)->TeachAffordance(
            affordance,
            remote::ViewRequest<api::TeachAffordanceRequest>(cloud, *normal));
      });
}

namespace {

constexpr const char* kTeachGraspUsage =
    "usage: engram teach-grasp --knowledge K.db --affordance NAME\n"
    "       --pose x,y,z,qx,qy,qz,qw FILE [--table-normal x,y,z] [--frame F]\n"
    "teach-grasp: stores a grasp template. --pose is the end-effector pose\n"
    "X_WG in the cloud's frame (metres; quaternion in ROS order x, y, z, w;\n"
    "the approach axis is the gripper's +z).\n";

}  // namespace

int RunTeachGrasp(const std::vector<std::string>& args) {
  Invocation run;
  if (auto exit = ParseOrExit("teach-grasp", kTeachGraspUsage, args,
                              {"affordance", "pose", "table-normal"}, run)) {
    return *exit;
  }
  const Flags& flags = *run.flags;
  const std::string affordance = flags.GetOr("affordance", "");
  if (affordance.empty() || flags.positional().size() != 1) {
    return Usage("teach-grasp", "give --affordance NAME and exactly one FILE",
                 kTeachGraspUsage);
  }
  if (!flags.Has("pose")) {
    return Usage("teach-grasp", "--pose x,y,z,qx,qy,qz,qw is required",
                 kTeachGraspUsage);
  }
  auto numbers = flags.GetDoubles("pose", 7);
  if (!numbers.ok()) {
    return Usage("teach-grasp", numbers.status().message(), kTeachGraspUsage);
  }
  if (auto pose = perception::PoseFromArray(*numbers); !pose.ok()) {
    return Usage("teach-grasp", "--pose: " + pose.status().message(),
                 kTeachGraspUsage);
  }
  auto normal = remote::TableNormal(flags);
  if (!normal.ok()) {
    return Usage("teach-grasp", normal.status().message(), kTeachGraspUsage);
  }
  auto k = OpenKnowledge(run, /*must_exist=*/false);
  if (!k.ok()) return Fail("teach-grasp", k.status());
  const std::vector<double>& v = *numbers;
  return ForEachFile("teach-grasp", flags, [&](const api::WireCloud& cloud) {
    auto r = remote::ViewRequest<api::TeachGraspRequest>(cloud, *normal);
    r.affordance = affordance;
    r.pose.position = {v[0], v[1], v[2]};
    r.pose.orientation = {v[3], v[4], v[5], v[6]};
    return (*k)->TeachGrasp(r);
  });
}

namespace {

constexpr const char* kGraspUsage =
    "usage: engram grasp --knowledge K.db FILE [--table-normal x,y,z]\n"
    "       [--affordance NAME] [--selection by_affordance|all_templates|\n"
    "       most_similar_view] [--base x,y,z --reach R]\n"
    "       [--box-min x,y,z --box-max x,y,z] [--alternatives N] [--frame F]\n"
    "grasp: recognises the object's affordance (unless --affordance is\n"
    "given) and plans a grasp from the templates: the end-effector pose X_WG\n"
    "in the cloud's frame, with ranked alternatives. found=false with a\n"
    "reason (exit 0) when the affordance is Unknown or nothing fits.\n";

}  // namespace

int RunGrasp(const std::vector<std::string>& args) {
  Invocation run;
  if (auto exit =
          ParseOrExit("grasp", kGraspUsage, args,
                      {"table-normal", "affordance", "selection", "base",
                       "reach", "box-min", "box-max", "alternatives"},
                      run)) {
    return *exit;
  }
  const Flags& flags = *run.flags;
  if (flags.positional().size() != 1) {
    return Usage("grasp", "give exactly one FILE", kGraspUsage);
  }
  if (auto selection = flags.Get("selection")) {
    auto parsed = models::ParseGraspSelection(*selection);
    if (!parsed.ok()) {
      return Usage("grasp", parsed.status().message(), kGraspUsage);
    }
    run.options.grasp.selection = *parsed;
  }
  auto alternatives =
      flags.GetInt("alternatives", run.options.grasp.max_alternatives);
  if (!alternatives.ok() || *alternatives < 0 || *alternatives > 100) {
    return Usage("grasp", "--alternatives must be an integer in 0..100",
                 kGraspUsage);
  }
  run.options.grasp.max_alternatives = static_cast<int>(*alternatives);
  auto normal = remote::TableNormal(flags);
  auto base = remote::OptionalVec(flags, "base");
  auto box_min = remote::OptionalVec(flags, "box-min");
  auto box_max = remote::OptionalVec(flags, "box-max");
  for (const Status& s :
       {normal.status(), base.status(), box_min.status(), box_max.status()}) {
    if (!s.ok()) return Usage("grasp", s.message(), kGraspUsage);
  }
  if (base->has_value() != flags.Has("reach")) {
    return Usage("grasp", "--base x,y,z and --reach R go together",
                 kGraspUsage);
  }
  if (box_min->has_value() != box_max->has_value()) {
    return Usage("grasp", "--box-min and --box-max go together (x,y,z each)",
                 kGraspUsage);
  }
  auto reach = flags.GetDouble("reach", 0.0);
  if (!reach.ok() || (flags.Has("reach") && !(*reach > 0))) {
    return Usage("grasp", "--reach must be a positive number of metres",
                 kGraspUsage);
  }
  const std::optional<api::WireWorkspace> workspace =
      remote::GraspWorkspace(*base, *reach, *box_min, *box_max);
  auto k = OpenKnowledge(run, /*must_exist=*/true);
  if (!k.ok()) return Fail("grasp", k.status());
  const std::optional<std::string> affordance = flags.Get("affordance");
  return ForEachFile("grasp", flags, [&](const api::WireCloud& cloud) {
    auto r = remote::ViewRequest<api::PlanGraspRequest>(cloud, *normal);
    r.affordance = affordance;
    r.workspace = workspace;
    return (*k)->PlanGrasp(r);
  });
}

namespace {

constexpr const char* kKnowledgeUsage =
    "usage: engram knowledge --knowledge K.db\n"
    "       engram knowledge --knowledge K.db export [--out FILE]\n"
    "       engram knowledge --knowledge K.db import FILE\n"
    "       engram knowledge copy --from SRC --to DST\n"
    "Lists what a knowledge base holds: its GOOD and learner settings,\n"
    "categories with their views, affordances with their instances, grasp\n"
    "templates. `export` writes the whole knowledge base as engramd's bundle\n"
    "(GET /v1/export: raw views, affordance instances, grasp templates) to\n"
    "FILE or stdout; `import` adds such a bundle, from engramd or from\n"
    "`export`, all or nothing (POST /v1/import), creating K.db if new.\n"
    "`copy` copies a whole knowledge base, tokens and settings included,\n"
    "between SQLite files and PostgreSQL databases (`copy --help`).\n";

int List(const LocalKnowledge& k) {
  const server::KnowledgeService& s = k.service();
  Json categories = Json::array();
  for (const server::CategoryCount& c : s.ListCategories().categories) {
    categories.push_back({{"name", c.name}, {"views", c.views}});
  }
  const server::AffordanceCounts counts = s.ListAffordances();
  Json affordances = Json::array();
  for (const server::AffordanceCount& a : counts.affordances) {
    affordances.push_back({{"name", a.name}, {"instances", a.instances}});
  }
  StatusOr<std::vector<storage::GraspRecord>> grasps = s.ListGrasps();
  if (!grasps.ok()) return Fail("knowledge", grasps.status());
  Json templates = Json::array();
  for (const storage::GraspRecord& g : *grasps) {
    templates.push_back({{"id", g.id}, {"affordance", g.affordance}});
  }
  const server::ServiceOptions& o = s.options();
  PrintJson({{"good",
              {{"bins", o.good.bins},
               {"sign_rule", std::string(SignRuleName(o.good.sign_rule))}}},
             {"count_mode",
              std::string(models::CountModeName(o.category.count_mode))},
             {"unknown_threshold", counts.unknown_threshold},
             {"categories", categories},
             {"affordances", affordances},
             {"grasp_templates", templates}});
  return kExitOk;
}

// The bundle goes out as engramd writes GET /v1/export's body.
int Export(const LocalKnowledge& k, const Flags& flags) {
  StatusOr<Json> bundle = k.Export();
  if (!bundle.ok()) return Fail("knowledge export", bundle.status());
  const std::string text =
      bundle->dump(-1, ' ', false, Json::error_handler_t::replace);
  if (!flags.Has("out")) {
    std::printf("%s\n", text.c_str());
    return kExitOk;
  }
  const std::string out = *flags.Get("out");
  if (!remote::WriteTextFile(out, text)) {
    return Fail("knowledge export", UnavailableError(out + ": cannot write"));
  }
  const auto count = [&](const char* key) {
    const Json* v = api::Find(*bundle, key);
    return v != nullptr && v->is_array() ? v->size() : size_t{0};
  };
  PrintJson({{"file", out},
             {"views", count("views")},
             {"affordance_instances", count("affordance_instances")},
             {"grasp_templates", count("grasp_templates")}});
  return kExitOk;
}

// A bundle that cannot be read or is refused is a bad input file (exit 1).
int Import(LocalKnowledge& k, const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    std::fprintf(stderr, "engram knowledge import: %s: cannot read\n",
                 path.c_str());
    return kExitFailure;
  }
  std::stringstream text;
  text << in.rdbuf();
  StatusOr<Json> bundle = api::ParseJson(text.str());
  StatusOr<Json> answer =
      bundle.ok() ? k.Import(*bundle) : StatusOr<Json>(bundle.status());
  if (!answer.ok()) {
    std::fprintf(stderr, "engram knowledge import: %s\n",
                 answer.status().WithContext(path).ToString().c_str());
    return kExitFailure;
  }
  PrintJson(*answer);
  return kExitOk;
}

}  // namespace

namespace {

constexpr const char* kCopyUsage =
    "usage: engram knowledge copy --from SRC --to DST\n"
    "Copies a whole knowledge base (views, affordance instances, grasp\n"
    "templates, tokens, settings) from SRC to DST, each a SQLite file or a\n"
    "PostgreSQL URI (postgresql://...), so that engramd on DST answers as\n"
    "it answered on SRC. DST must be new or empty. Stop the engramd that\n"
    "serves SRC first (a SQLite file in use is refused).\n";

// Who the copy's audit rows and revocations name.
constexpr const char* kCopyActor = "engram-copy";

// Opens the store of `db` for the copy; a SQLite SRC must exist.
StatusOr<std::unique_ptr<storage::KnowledgeStore>> OpenForCopy(
    const std::string& db, bool must_exist) {
  struct stat st;
  if (must_exist && !storage::IsPostgresUri(db) &&
      ::stat(db.c_str(), &st) != 0) {
    return NotFoundError(db + ": no knowledge base");
  }
  StatusOr<std::unique_ptr<storage::KnowledgeStore>> store =
      storage::OpenStore(db);
  if (!store.ok()) {
    return store.status().WithContext(storage::DisplayedDb(db));
  }
  return store;
}

int Copy(const Flags& flags) {
  if (flags.positional().size() != 1 || !flags.Has("from") ||
      !flags.Has("to")) {
    return Usage("knowledge copy", "give --from SRC and --to DST", kCopyUsage);
  }
  const std::string from = *flags.Get("from");
  const std::string to = *flags.Get("to");
  if (from == to) {
    return Usage("knowledge copy", "--from and --to name the same database",
                 kCopyUsage);
  }
  auto source = OpenForCopy(from, /*must_exist=*/true);
  if (!source.ok()) return Fail("knowledge copy", source.status());
  auto destination = OpenForCopy(to, /*must_exist=*/false);
  if (!destination.ok()) return Fail("knowledge copy", destination.status());
  StatusOr<storage::CopyCounts> copied =
      storage::CopyKnowledge(**source, **destination, kCopyActor);
  if (!copied.ok()) {
    return Fail("knowledge copy",
                copied.status().WithContext(storage::DisplayedDb(to)));
  }
  if (!copied->ids_kept) {
    std::fprintf(stderr,
                 "engram knowledge copy: the source's ids have gaps; the "
                 "copy numbers its views, instances and templates anew (a "
                 "grasp plan names the new template ids)\n");
  }
  PrintJson({{"from", storage::DisplayedDb(from)},
             {"to", storage::DisplayedDb(to)},
             {"views", copied->views},
             {"affordance_instances", copied->affordance_instances},
             {"grasp_templates", copied->grasp_templates},
             {"tokens", copied->tokens},
             {"revoked_tokens", copied->revoked_tokens},
             {"settings", copied->settings},
             {"ids_kept", copied->ids_kept}});
  return kExitOk;
}

}  // namespace

int RunKnowledge(const std::vector<std::string>& args) {
  // `copy` names its two knowledge bases with --from and --to instead of
  // --knowledge.
  const bool copying =
      std::find(args.begin(), args.end(), "copy") != args.end() &&
      std::none_of(args.begin(), args.end(), [](const std::string& a) {
        return a.rfind("--knowledge", 0) == 0;
      });
  if (copying) {
    auto copy = Flags::Parse(args, {"from", "to"}, {"help"});
    if (!copy.ok()) {
      return Usage("knowledge copy", copy.status().message(), kCopyUsage);
    }
    if (copy->Has("help")) {
      std::fputs(kCopyUsage, stdout);
      return kExitOk;
    }
    return Copy(*copy);
  }
  Invocation run;
  if (auto exit =
          ParseOrExit("knowledge", kKnowledgeUsage, args, {"out"}, run)) {
    return *exit;
  }
  const std::vector<std::string>& words = run.flags->positional();
  const std::string action = words.empty() ? "" : words[0];
  const bool listing = words.empty();
  const bool exporting = action == "export" && words.size() == 1;
  const bool importing = action == "import" && words.size() == 2;
  if (!listing && !exporting && !importing) {
    return Usage("knowledge", "give nothing, `export` or `import FILE`",
                 kKnowledgeUsage);
  }
  if (run.flags->Has("out") && !exporting) {
    return Usage("knowledge", "--out goes with `export`", kKnowledgeUsage);
  }
  auto k = OpenKnowledge(run, /*must_exist=*/!importing);
  if (!k.ok()) return Fail("knowledge", k.status());
  if (exporting) return Export(**k, *run.flags);
  if (importing) return Import(**k, words[1]);
  return List(**k);
}

}  // namespace engram::tools
