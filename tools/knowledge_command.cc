// The learners on files: `engram teach`, `correct`, `ask`, `forget`,
// `teach-affordance`, `teach-grasp`, `grasp` and `knowledge`, against a local
// knowledge file (JSON, replaced atomically on every change), so that a
// person can try the category model, the affordance memory and the grasp
// memory before the server exists. The server keeps the same knowledge in
// SQLite instead.
#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "common/flags.h"
#include "models/affordance_memory.h"
#include "models/category_model.h"
#include "models/grasp_memory.h"
#include "perception/cloud_io.h"
#include "perception/good.h"
#include "perception/pose.h"
#include "tools/commands.h"
#include "tools/knowledge_file.h"

namespace engram::tools {
namespace {

using nlohmann::json;

// Prints a failure and returns the exit code for it.
int Fail(const char* command, const Status& status) {
  std::fprintf(stderr, "engram %s: %s\n", command, status.ToString().c_str());
  return status.code() == StatusCode::kInvalidArgument ? kExitUsage
                                                       : kExitFailure;
}

int Usage(const char* command, const std::string& why, const char* usage) {
  std::fprintf(stderr, "engram %s: %s\n%s", command, why.c_str(), usage);
  return kExitUsage;
}

// Parses flags; returns an exit code when the command should stop (usage
// error or --help).
std::optional<int> ParseOrExit(const char* command, const char* usage,
                               const std::vector<std::string>& args,
                               std::set<std::string> value_flags,
                               std::optional<Flags>& flags) {
  value_flags.insert(
      {"knowledge", "count-mode", "scaled-mass", "unknown-threshold", "bins"});
  auto parsed = Flags::Parse(args, value_flags, {"help"});
  if (!parsed.ok()) return Usage(command, parsed.status().message(), usage);
  if (parsed->Has("help")) {
    std::fputs(usage, stdout);
    return kExitOk;
  }
  if (!parsed->Has("knowledge")) {
    return Usage(command, "--knowledge FILE is required", usage);
  }
  flags = std::move(*parsed);
  return std::nullopt;
}

StatusOr<Eigen::Vector3d> TableNormal(const Flags& flags) {
  if (!flags.Has("table-normal")) return Eigen::Vector3d(0.0, 0.0, 1.0);
  ASSIGN_OR_RETURN(std::vector<double> v, flags.GetDoubles("table-normal", 3));
  Eigen::Vector3d n(v[0], v[1], v[2]);
  if (n.norm() < 1e-9) {
    return InvalidArgumentError("--table-normal must not be zero");
  }
  return n;
}

StatusOr<perception::PointCloud> ReadCloud(const std::string& path) {
  ASSIGN_OR_RETURN(perception::CloudReadResult read,
                   perception::ReadPointCloudFile(path));
  return std::move(read.cloud);
}

constexpr const char* kTeachUsage =
    "usage: engram teach --knowledge K.json --category NAME FILE...\n"
    "       [--count-mode point_counts|scaled_mass|normalized]\n"
    "       [--scaled-mass M] [--bins N]   (settings of a new file)\n"
    "Adds every view in FILE... (.pcd, .ply, .txt) to category NAME,\n"
    "creating it if new. `engram correct` is the same update.\n";

int TeachOrCorrect(const char* command, const std::vector<std::string>& args) {
  std::optional<Flags> flags;
  if (auto exit =
          ParseOrExit(command, kTeachUsage, args, {"category"}, flags)) {
    return *exit;
  }
  const std::string category = flags->GetOr("category", "");
  if (category.empty()) {
    return Usage(command, "--category NAME is required", kTeachUsage);
  }
  if (flags->positional().empty()) {
    return Usage(command, "give at least one FILE", kTeachUsage);
  }
  const std::string path = *flags->Get("knowledge");
  auto file = LoadKnowledge(path, false, *flags);
  if (!file.ok()) return Fail(command, file.status());
  Knowledge& k = file->knowledge;
  json taught = json::array();
  for (const std::string& view : flags->positional()) {
    auto cloud = ReadCloud(view);
    if (!cloud.ok()) return Fail(command, cloud.status());
    auto good = perception::ComputeGood(*cloud, k.good);
    if (!good.ok()) return Fail(command, good.status().WithContext(view));
    const Status s =
        k.categories.Teach(category, good->histogram, good->points_used);
    if (!s.ok()) return Fail(command, s.WithContext(view));
    taught.push_back(view);
  }
  const Status saved = SaveKnowledge(path, *file);
  if (!saved.ok()) return Fail(command, saved);
  json out = {{"category", category},
              {"views_added", taught.size()},
              {"category_views", k.categories.ViewCount(category)},
              {"categories", k.categories.Categories().size()},
              {"total_views", k.categories.TotalViews()}};
  std::cout << out.dump(2) << "\n";
  return kExitOk;
}

}  // namespace

int RunTeach(const std::vector<std::string>& args) {
  return TeachOrCorrect("teach", args);
}

int RunCorrect(const std::vector<std::string>& args) {
  return TeachOrCorrect("correct", args);
}

namespace {

constexpr const char* kAskUsage =
    "usage: engram ask --knowledge K.json FILE... [--table-normal x,y,z]\n"
    "                  [--top N]\n"
    "Prints, per view, the category with its posterior (and the N best\n"
    "categories), and the affordance recognised from the table-frame GOOD\n"
    "(table normal default 0,0,1).\n";

}  // namespace

int RunAsk(const std::vector<std::string>& args) {
  std::optional<Flags> flags;
  if (auto exit =
          ParseOrExit("ask", kAskUsage, args, {"table-normal", "top"}, flags)) {
    return *exit;
  }
  if (flags->positional().empty()) {
    return Usage("ask", "give at least one FILE", kAskUsage);
  }
  auto top = flags->GetInt("top", 5);
  if (!top.ok() || *top < 1) {
    return Usage("ask", "--top must be a positive integer", kAskUsage);
  }
  auto normal = TableNormal(*flags);
  if (!normal.ok()) return Usage("ask", normal.status().message(), kAskUsage);
  auto file = LoadKnowledge(*flags->Get("knowledge"), true, *flags);
  if (!file.ok()) return Fail("ask", file.status());
  const Knowledge& k = file->knowledge;
  json answers = json::array();
  for (const std::string& view : flags->positional()) {
    auto cloud = ReadCloud(view);
    if (!cloud.ok()) return Fail("ask", cloud.status());
    json answer = {{"file", view}};
    if (k.categories.TotalViews() > 0) {
      auto good = perception::ComputeGood(*cloud, k.good);
      if (!good.ok()) return Fail("ask", good.status().WithContext(view));
      auto result = k.categories.Classify(good->histogram, good->points_used);
      if (!result.ok()) return Fail("ask", result.status().WithContext(view));
      answer["category"] = result->category;
      answer["posterior"] = result->scores.front().posterior;
      json scores = json::array();
      for (size_t i = 0;
           i < result->scores.size() && i < static_cast<size_t>(*top); ++i) {
        scores.push_back(
            {{"category", result->scores[i].category},
             {"posterior", result->scores[i].posterior},
             {"log_likelihood", result->scores[i].log_likelihood}});
      }
      answer["scores"] = scores;
    } else {
      answer["category"] = nullptr;
      answer["category_reason"] = "no category has been taught";
    }
    if (k.affordances.size() > 0) {
      auto table = perception::ComputeTableGood(*cloud, *normal, k.good);
      if (!table.ok()) return Fail("ask", table.status().WithContext(view));
      auto affordance = k.affordances.Recognize(table->histogram);
      if (!affordance.ok()) {
        return Fail("ask", affordance.status().WithContext(view));
      }
      answer["affordance"] = affordance->affordance;
      answer["affordance_distance"] = affordance->distance;
      answer["nearest_instance"] = affordance->nearest_instance;
    } else {
      answer["affordance"] = models::kUnknownAffordance;
      answer["affordance_reason"] = "no affordance has been taught";
    }
    answers.push_back(answer);
  }
  std::cout << (answers.size() == 1 ? answers[0] : answers).dump(2) << "\n";
  return kExitOk;
}

namespace {

constexpr const char* kForgetUsage =
    "usage: engram forget --knowledge K.json (--category NAME |\n"
    "       --affordance NAME | --instance ID | --template ID)\n"
    "Removes a category (with its views), every instance of an affordance,\n"
    "one affordance instance, or one grasp template.\n";

}  // namespace

int RunForget(const std::vector<std::string>& args) {
  std::optional<Flags> flags;
  if (auto exit = ParseOrExit(
          "forget", kForgetUsage, args,
          {"category", "affordance", "instance", "template"}, flags)) {
    return *exit;
  }
  const int chosen = flags->Has("category") + flags->Has("affordance") +
                     flags->Has("instance") + flags->Has("template");
  if (chosen != 1 || !flags->positional().empty()) {
    return Usage("forget",
                 "give exactly one of --category, --affordance, "
                 "--instance, --template",
                 kForgetUsage);
  }
  const std::string path = *flags->Get("knowledge");
  auto file = LoadKnowledge(path, true, *flags);
  if (!file.ok()) return Fail("forget", file.status());
  Knowledge& k = file->knowledge;
  json out;
  if (auto name = flags->Get("category")) {
    const Status s = k.categories.Forget(*name);
    if (!s.ok()) return Fail("forget", s);
    out = {{"forgot_category", *name}};
  } else if (auto affordance = flags->Get("affordance")) {
    const size_t removed = k.affordances.ForgetAffordance(*affordance);
    json kept = json::array();
    for (const json& i : file->affordance_instances) {
      if (i.at("affordance") != *affordance) kept.push_back(i);
    }
    file->affordance_instances = kept;
    out = {{"forgot_affordance", *affordance}, {"instances_removed", removed}};
  } else if (flags->Has("instance")) {
    auto id = flags->GetInt("instance", 0);
    if (!id.ok()) return Usage("forget", id.status().message(), kForgetUsage);
    const Status s = k.affordances.ForgetInstance(*id);
    if (!s.ok()) return Fail("forget", s);
    json kept = json::array();
    for (const json& i : file->affordance_instances) {
      if (i.at("id").get<int64_t>() != *id) kept.push_back(i);
    }
    file->affordance_instances = kept;
    out = {{"forgot_instance", *id}};
  } else {
    auto id = flags->GetInt("template", 0);
    if (!id.ok()) return Usage("forget", id.status().message(), kForgetUsage);
    const Status s = k.grasps.Remove(*id);
    if (!s.ok()) return Fail("forget", s);
    out = {{"forgot_template", *id}};
  }
  const Status saved = SaveKnowledge(path, *file);
  if (!saved.ok()) return Fail("forget", saved);
  std::cout << out.dump(2) << "\n";
  return kExitOk;
}

namespace {

constexpr const char* kTeachAffordanceUsage =
    "usage: engram teach-affordance --knowledge K.json --affordance NAME\n"
    "       FILE... [--table-normal x,y,z]\n"
    "Stores every view (its table-frame GOOD: the pose on the table counts)\n"
    "as an instance of affordance NAME; prints the instance ids.\n";

}  // namespace

int RunTeachAffordance(const std::vector<std::string>& args) {
  std::optional<Flags> flags;
  if (auto exit = ParseOrExit("teach-affordance", kTeachAffordanceUsage, args,
                              {"affordance", "table-normal"}, flags)) {
    return *exit;
  }
  const std::string affordance = flags->GetOr("affordance", "");
  if (affordance.empty() || flags->positional().empty()) {
    return Usage("teach-affordance", "give --affordance NAME and FILE...",
                 kTeachAffordanceUsage);
  }
  auto normal = TableNormal(*flags);
  if (!normal.ok()) {
    return Usage("teach-affordance", normal.status().message(),
                 kTeachAffordanceUsage);
  }
  const std::string path = *flags->Get("knowledge");
  auto file = LoadKnowledge(path, false, *flags);
  if (!file.ok()) return Fail("teach-affordance", file.status());
  Knowledge& k = file->knowledge;
  json ids = json::array();
  for (const std::string& view : flags->positional()) {
    auto cloud = ReadCloud(view);
    if (!cloud.ok()) return Fail("teach-affordance", cloud.status());
    auto table = perception::ComputeTableGood(*cloud, *normal, k.good);
    if (!table.ok()) {
      return Fail("teach-affordance", table.status().WithContext(view));
    }
    const int64_t id = k.next_instance;
    const Status s = k.affordances.Teach(id, affordance, table->histogram);
    if (!s.ok()) return Fail("teach-affordance", s.WithContext(view));
    ++k.next_instance;
    file->affordance_instances.push_back({{"id", id},
                                          {"affordance", affordance},
                                          {"descriptor", table->histogram}});
    ids.push_back(id);
  }
  const Status saved = SaveKnowledge(path, *file);
  if (!saved.ok()) return Fail("teach-affordance", saved);
  json out = {{"affordance", affordance},
              {"instance_ids", ids},
              {"instances", k.affordances.size()}};
  std::cout << out.dump(2) << "\n";
  return kExitOk;
}

namespace {

constexpr const char* kTeachGraspUsage =
    "usage: engram teach-grasp --knowledge K.json --affordance NAME\n"
    "       --pose x,y,z,qx,qy,qz,qw FILE [--table-normal x,y,z]\n"
    "Stores a grasp template: --pose is the end-effector pose X_WG in the\n"
    "cloud's frame (metres; quaternion in ROS order x, y, z, w; the\n"
    "approach axis is the gripper's +z).\n";

}  // namespace

int RunTeachGrasp(const std::vector<std::string>& args) {
  std::optional<Flags> flags;
  if (auto exit = ParseOrExit("teach-grasp", kTeachGraspUsage, args,
                              {"affordance", "pose", "table-normal"}, flags)) {
    return *exit;
  }
  const std::string affordance = flags->GetOr("affordance", "");
  if (affordance.empty() || flags->positional().size() != 1) {
    return Usage("teach-grasp", "give --affordance NAME and exactly one FILE",
                 kTeachGraspUsage);
  }
  auto numbers = flags->GetDoubles("pose", 7);
  if (!numbers.ok()) {
    return Usage("teach-grasp", numbers.status().message(), kTeachGraspUsage);
  }
  auto pose = perception::PoseFromArray(*numbers);
  if (!pose.ok()) {
    return Usage("teach-grasp", "--pose: " + pose.status().message(),
                 kTeachGraspUsage);
  }
  auto normal = TableNormal(*flags);
  if (!normal.ok()) {
    return Usage("teach-grasp", normal.status().message(), kTeachGraspUsage);
  }
  const std::string path = *flags->Get("knowledge");
  auto file = LoadKnowledge(path, false, *flags);
  if (!file.ok()) return Fail("teach-grasp", file.status());
  Knowledge& k = file->knowledge;
  const std::string& view = flags->positional()[0];
  auto cloud = ReadCloud(view);
  if (!cloud.ok()) return Fail("teach-grasp", cloud.status());
  models::GraspParams params;
  params.good = k.good;
  auto t =
      models::MakeGraspTemplate(*cloud, *normal, *pose, affordance, params);
  if (!t.ok()) {
    // A pose that misses the object is the teacher's to fix, not a crash.
    std::fprintf(stderr, "engram teach-grasp: %s\n",
                 t.status().WithContext(view).ToString().c_str());
    return kExitFailure;
  }
  const int64_t id = k.next_template;
  const Status added = k.grasps.Add(id, *t);
  if (!added.ok()) return Fail("teach-grasp", added);
  ++k.next_template;
  const Status saved = SaveKnowledge(path, *file);
  if (!saved.ok()) return Fail("teach-grasp", saved);
  json out = {
      {"template_id", id},         {"affordance", affordance},
      {"radius", t->radius},       {"key_point_T", VectorJson(t->key_point_T)},
      {"X_TG", PoseJson(t->X_TG)}, {"templates", k.grasps.size()}};
  std::cout << out.dump(2) << "\n";
  return kExitOk;
}

namespace {

constexpr const char* kGraspUsage =
    "usage: engram grasp --knowledge K.json FILE [--table-normal x,y,z]\n"
    "       [--affordance NAME] [--selection by_affordance|all_templates|\n"
    "       most_similar_view] [--base x,y,z --reach R]\n"
    "       [--box-min x,y,z --box-max x,y,z] [--alternatives N]\n"
    "Recognises the object's affordance (unless --affordance is given) and\n"
    "plans a grasp from the templates: the end-effector pose X_WG in the\n"
    "cloud's frame, with ranked alternatives. found=false with a reason\n"
    "(exit 0) when the affordance is Unknown or nothing fits.\n";

}  // namespace

int RunGrasp(const std::vector<std::string>& args) {
  std::optional<Flags> flags;
  if (auto exit =
          ParseOrExit("grasp", kGraspUsage, args,
                      {"table-normal", "affordance", "selection", "base",
                       "reach", "box-min", "box-max", "alternatives"},
                      flags)) {
    return *exit;
  }
  if (flags->positional().size() != 1) {
    return Usage("grasp", "give exactly one FILE", kGraspUsage);
  }
  auto normal = TableNormal(*flags);
  if (!normal.ok())
    return Usage("grasp", normal.status().message(), kGraspUsage);
  models::GraspParams params;
  if (auto selection = flags->Get("selection")) {
    auto parsed = models::ParseGraspSelection(*selection);
    if (!parsed.ok()) {
      return Usage("grasp", parsed.status().message(), kGraspUsage);
    }
    params.selection = *parsed;
  }
  auto alternatives = flags->GetInt("alternatives", params.max_alternatives);
  if (!alternatives.ok() || *alternatives < 0 || *alternatives > 100) {
    return Usage("grasp", "--alternatives must be an integer in 0..100",
                 kGraspUsage);
  }
  params.max_alternatives = static_cast<int>(*alternatives);
  std::optional<models::Workspace> workspace;
  if (flags->Has("base") || flags->Has("reach")) {
    auto base = flags->GetDoubles("base", 3);
    auto reach = flags->GetDouble("reach", -1.0);
    if (!base.ok() || !reach.ok() || *reach < 0.0) {
      return Usage("grasp", "--base x,y,z and --reach R go together",
                   kGraspUsage);
    }
    workspace.emplace();
    workspace->base_position =
        Eigen::Vector3d((*base)[0], (*base)[1], (*base)[2]);
    workspace->max_reach = *reach;
  }
  if (flags->Has("box-min") || flags->Has("box-max")) {
    auto lo = flags->GetDoubles("box-min", 3);
    auto hi = flags->GetDoubles("box-max", 3);
    if (!lo.ok() || !hi.ok()) {
      return Usage("grasp", "--box-min and --box-max go together (x,y,z each)",
                   kGraspUsage);
    }
    if (!workspace) workspace.emplace();
    workspace->box_min = Eigen::Vector3d((*lo)[0], (*lo)[1], (*lo)[2]);
    workspace->box_max = Eigen::Vector3d((*hi)[0], (*hi)[1], (*hi)[2]);
  }
  if (workspace) {
    const Status valid = models::ValidateWorkspace(*workspace);
    if (!valid.ok()) return Usage("grasp", valid.message(), kGraspUsage);
  }
  auto file = LoadKnowledge(*flags->Get("knowledge"), true, *flags);
  if (!file.ok()) return Fail("grasp", file.status());
  const Knowledge& k = file->knowledge;
  params.good = k.good;
  const std::string& view = flags->positional()[0];
  auto cloud = ReadCloud(view);
  if (!cloud.ok()) return Fail("grasp", cloud.status());

  json out = {{"file", view}};
  std::string affordance;
  if (auto given = flags->Get("affordance")) {
    affordance = *given;
    out["affordance_source"] = "request";
  } else if (k.affordances.size() == 0) {
    affordance = models::kUnknownAffordance;
    out["affordance_source"] = "no affordance has been taught";
  } else {
    auto table = perception::ComputeTableGood(*cloud, *normal, k.good);
    if (!table.ok()) return Fail("grasp", table.status().WithContext(view));
    auto recognized = k.affordances.Recognize(table->histogram);
    if (!recognized.ok()) return Fail("grasp", recognized.status());
    affordance = recognized->affordance;
    out["affordance_source"] = "recognized";
    out["affordance_distance"] = recognized->distance;
  }
  out["affordance"] = affordance;
  out["selection"] = std::string(models::GraspSelectionName(params.selection));
  auto plan = k.grasps.Plan(*cloud, *normal, affordance, workspace, params);
  if (!plan.ok()) return Fail("grasp", plan.status().WithContext(view));
  out["found"] = plan->found;
  if (!plan->found) {
    out["reason"] = plan->reason;
  } else {
    auto candidate = [](const models::GraspCandidate& c) {
      json j = PoseJson(c.X_WG);
      j["key_point"] = VectorJson(c.key_point_W);
      j["template_id"] = c.template_id;
      j["score"] = c.score;
      return j;
    };
    out["templates_affordance"] = plan->affordance;
    out["best"] = candidate(plan->best);
    json alts = json::array();
    for (const auto& c : plan->alternatives) alts.push_back(candidate(c));
    out["alternatives"] = alts;
  }
  out["templates_used"] = plan->templates_used;
  out["candidates_scored"] = plan->candidates_scored;
  out["unreachable"] = plan->unreachable;
  std::cout << out.dump(2) << "\n";
  return kExitOk;
}

namespace {

constexpr const char* kKnowledgeUsage =
    "usage: engram knowledge --knowledge K.json\n"
    "Lists what a knowledge file holds: categories with their views,\n"
    "affordances with their instances, grasp templates.\n";

}  // namespace

int RunKnowledge(const std::vector<std::string>& args) {
  std::optional<Flags> flags;
  if (auto exit = ParseOrExit("knowledge", kKnowledgeUsage, args, {}, flags)) {
    return *exit;
  }
  auto file = LoadKnowledge(*flags->Get("knowledge"), true, *flags);
  if (!file.ok()) return Fail("knowledge", file.status());
  const Knowledge& k = file->knowledge;
  json categories = json::array();
  for (const std::string& c : k.categories.Categories()) {
    categories.push_back({{"name", c}, {"views", k.categories.ViewCount(c)}});
  }
  json affordances = json::array();
  for (const auto& [name, count] : k.affordances.Affordances()) {
    affordances.push_back({{"name", name}, {"instances", count}});
  }
  json templates = json::array();
  for (const auto& [id, t] : k.grasps.List()) {
    templates.push_back({{"id", id}, {"affordance", t.affordance}});
  }
  json out = {
      {"good",
       {{"bins", k.good.bins},
        {"sign_rule", std::string(SignRuleName(k.good.sign_rule))}}},
      {"count_mode",
       std::string(models::CountModeName(k.categories.params().count_mode))},
      {"unknown_threshold", k.affordances.params().unknown_threshold},
      {"categories", categories},
      {"affordances", affordances},
      {"grasp_templates", templates}};
  std::cout << out.dump(2) << "\n";
  return kExitOk;
}

}  // namespace engram::tools
