// The remote mode of `engram`: `engram --server URL [--token T] [--json]
// COMMAND ...` runs COMMAND against a live engramd through the C++ client
// instead of on a local knowledge file. Point clouds are read from PCD, PLY
// or Washington text files here (non-finite points dropped: GOOD ignores
// them) and sent as little-endian float32 (with colour when the file has
// it), so the server sees exactly the file's coordinates.
//
// Exit codes (docs/clients.md): 0 success, 1 a local failure (a file that
// cannot be read), 2 usage error, 3 the server answered with an error
// (4xx/5xx, or an answer that is not what the API promises), 4 no answer
// (cannot connect, connection lost, timeout).
//
// Output: human-readable lines on stdout by default; with --json exactly one
// JSON document on stdout (the server's answer, or for commands over several
// files an array of {"file", "response"}). Errors go to stderr, as text, or
// with --json as {"error": {"code", "message"}, "http_status"}.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <optional>
#include <set>
#include <sstream>

#include "api/errors.h"
#include "api/messages.h"
#include "api/scene_messages.h"
#include "clients/cpp/engram_client.h"
#include "common/flags.h"
#include "perception/cloud_io.h"
#include "perception/pose.h"
#include "tools/commands.h"

namespace engram::tools {
namespace {

using api::Json;

struct RemoteOptions {
  std::string url;
  ServerAddress address;
  std::string token;
  bool json = false;
  int timeout_ms = 30000;
};

// What a failed request turns into: the exit code and how to say it.
struct Failure {
  int exit_code = kExitFailure;
  Status status;
  int http_status = 0;
};

struct Context {
  RemoteOptions options;
  std::string command;
  std::unique_ptr<client::Client> client;
};

void PrintError(const Context& ctx, const Failure& f, const std::string& what) {
  if (ctx.options.json) {
    Json e = {{"error",
               {{"code", std::string(StatusCodeName(f.status.code()))},
                {"message", f.status.message()}}}};
    if (f.http_status > 0) e["http_status"] = f.http_status;
    if (!what.empty()) e["file"] = what;
    std::fprintf(stderr, "%s\n", e.dump().c_str());
    return;
  }
  std::string where = what.empty() ? "" : what + ": ";
  if (f.http_status > 0) {
    std::fprintf(stderr, "engram %s: %sserver answered %d %s: %s\n",
                 ctx.command.c_str(), where.c_str(), f.http_status,
                 std::string(StatusCodeName(f.status.code())).c_str(),
                 f.status.message().c_str());
  } else {
    std::fprintf(stderr, "engram %s: %s%s\n", ctx.command.c_str(),
                 where.c_str(), f.status.ToString().c_str());
  }
}

int Report(const Context& ctx, const Failure& f, const std::string& what) {
  PrintError(ctx, f, what);
  return f.exit_code;
}

// One request; 2xx gives the parsed body, anything else a Failure with the
// exit code of its kind.
struct Answer {
  bool ok = false;
  Json body;
  std::string text;
  Failure failure;
};

Answer Call(Context& ctx, const std::string& method, const std::string& path,
            const Json* body = nullptr) {
  Answer a;
  const std::string text =
      body == nullptr
          ? std::string()
          : body->dump(-1, ' ', false, Json::error_handler_t::replace);
  StatusOr<client::RawResponse> res = ctx.client->Send(method, path, text);
  if (!res.ok()) {
    a.failure = {kExitUnreachable, res.status(), 0};
    return a;
  }
  if (res->status < 200 || res->status >= 300) {
    a.failure = {kExitServerError,
                 api::StatusFromErrorBody(res->status, res->body), res->status};
    return a;
  }
  a.text = res->body;
  StatusOr<Json> parsed = api::ParseJson(res->body);
  if (!parsed.ok()) {
    a.failure = {kExitServerError,
                 DataLossError("the answer to " + method + " " + path +
                               " is not JSON: " + parsed.status().message()),
                 res->status};
    return a;
  }
  a.ok = true;
  a.body = *std::move(parsed);
  return a;
}

Failure BadAnswer(const Status& s) {
  return {kExitServerError, DataLossError("unexpected answer: " + s.message()),
          0};
}

StatusOr<api::WireCloud> LoadCloud(const std::string& path,
                                   const std::string& frame) {
  ASSIGN_OR_RETURN(perception::CloudReadResult read,
                   perception::ReadPointCloudFile(path));
  api::WireCloud w;
  w.frame = frame;
  w.points.reserve(read.cloud.size());
  for (const auto& p : read.cloud.points) {
    w.points.push_back({p.x(), p.y(), p.z()});
  }
  w.colors = read.cloud.colors;
  return w;
}

api::CloudEncoding EncodingFor(const api::WireCloud& w) {
  return w.colors.empty() ? api::CloudEncoding::kXyz32
                          : api::CloudEncoding::kXyzRgb32;
}

std::string Fixed(double v, int digits = 3) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", digits, v);
  return buf;
}

std::string Vec(const api::Vec3& v, int digits = 3) {
  return Fixed(v[0], digits) + " " + Fixed(v[1], digits) + " " +
         Fixed(v[2], digits);
}

// ---- flags shared by the commands ----

struct Parsed {
  std::optional<Flags> flags;
  std::optional<int> exit;
};

Parsed ParseFlags(Context& ctx, const char* usage,
                  const std::vector<std::string>& args,
                  std::set<std::string> value_flags) {
  value_flags.insert("frame");
  Parsed p;
  auto flags = Flags::Parse(args, value_flags, {"help", "json"});
  if (!flags.ok()) {
    std::fprintf(stderr, "engram %s: %s\n%s", ctx.command.c_str(),
                 flags.status().message().c_str(), usage);
    p.exit = kExitUsage;
    return p;
  }
  if (flags->Has("help")) {
    std::fputs(usage, stdout);
    p.exit = kExitOk;
    return p;
  }
  if (flags->Has("json")) ctx.options.json = true;
  p.flags = std::move(*flags);
  return p;
}

int UsageError(const Context& ctx, const std::string& why, const char* usage) {
  std::fprintf(stderr, "engram %s: %s\n%s", ctx.command.c_str(), why.c_str(),
               usage);
  return kExitUsage;
}

StatusOr<std::optional<api::Vec3>> OptionalVec(const Flags& flags,
                                               const std::string& name) {
  if (!flags.Has(name)) return std::optional<api::Vec3>();
  ASSIGN_OR_RETURN(std::vector<double> v, flags.GetDoubles(name, 3));
  return std::optional<api::Vec3>(api::Vec3{v[0], v[1], v[2]});
}

StatusOr<std::optional<api::Vec3>> TableNormal(const Flags& flags) {
  ASSIGN_OR_RETURN(std::optional<api::Vec3> n,
                   OptionalVec(flags, "table-normal"));
  if (n && std::sqrt((*n)[0] * (*n)[0] + (*n)[1] * (*n)[1] +
                     (*n)[2] * (*n)[2]) < 1e-9) {
    return InvalidArgumentError("--table-normal: must not be zero");
  }
  return n;
}

void PrintJson(const Json& j) { std::printf("%s\n", j.dump(2).c_str()); }

// Runs `one` for every FILE: loads it, sends it, prints the answer (text per
// file, or the JSON array at the end). Stops at the first failure.
template <typename Request, typename Print>
int ForEachFile(Context& ctx, const std::vector<std::string>& files,
                const std::string& frame, const Request& request,
                const Print& print) {
  Json all = Json::array();
  for (const std::string& file : files) {
    StatusOr<api::WireCloud> cloud = LoadCloud(file, frame);
    if (!cloud.ok()) {
      return Report(ctx, {kExitFailure, cloud.status(), 0}, "");
    }
    Answer a = request(*cloud);
    if (!a.ok) {
      if (ctx.options.json && !all.empty()) PrintJson(all);
      return Report(ctx, a.failure, file);
    }
    if (ctx.options.json) {
      all.push_back({{"file", file}, {"response", a.body}});
      continue;
    }
    if (std::optional<Failure> bad = print(file, a.body)) {
      return Report(ctx, *bad, file);
    }
  }
  if (ctx.options.json) PrintJson(all);
  return kExitOk;
}

// ---- the commands ----

constexpr const char* kAskUsage =
    "usage: engram --server URL ask FILE... [--table-normal x,y,z] [--top N]\n"
    "       [--frame F]\n"
    "ask-category: the category (posterior, the N best) and the affordance\n"
    "of each view (POST /v1/recognize).\n";

int Ask(Context& ctx, const std::vector<std::string>& args) {
  Parsed p = ParseFlags(ctx, kAskUsage, args, {"table-normal", "top"});
  if (p.exit) return *p.exit;
  const Flags& flags = *p.flags;
  if (flags.positional().empty()) {
    return UsageError(ctx, "give at least one FILE", kAskUsage);
  }
  auto top = flags.GetInt("top", 5);
  if (!top.ok() || *top < 1 || *top > 100) {
    return UsageError(ctx, "--top must be an integer in 1..100", kAskUsage);
  }
  auto normal = TableNormal(flags);
  if (!normal.ok())
    return UsageError(ctx, normal.status().message(), kAskUsage);
  return ForEachFile(
      ctx, flags.positional(), flags.GetOr("frame", "world"),
      [&](const api::WireCloud& cloud) {
        api::RecognizeRequest r;
        r.cloud = cloud;
        r.table_normal = *normal;
        r.top = static_cast<int>(*top);
        const Json body = api::ToJson(r, EncodingFor(cloud));
        return Call(ctx, "POST", "/v1/recognize", &body);
      },
      [&](const std::string& file, const Json& body) -> std::optional<Failure> {
        auto r = api::ParseRecognizeResponse(body);
        if (!r.ok()) return BadAnswer(r.status());
        std::string line = file + ": ";
        if (r->category) {
          const double posterior =
              r->scores.empty() ? 0.0 : r->scores[0].posterior;
          line += *r->category + " (posterior " + Fixed(posterior) + ")";
        } else {
          line += "no category (" + r->reason + ")";
        }
        line += "; affordance " + r->affordance.name;
        if (r->affordance.distance) {
          line += " (distance " + Fixed(*r->affordance.distance) + ")";
        }
        std::printf("%s\n", line.c_str());
        if (r->scores.size() > 1) {
          std::string scores = "  top:";
          for (const api::ScoreWire& s : r->scores) {
            scores += " " + s.category + " " + Fixed(s.posterior);
          }
          std::printf("%s\n", scores.c_str());
        }
        return std::nullopt;
      });
}

constexpr const char* kTeachUsage =
    "usage: engram --server URL teach --category NAME FILE... [--frame F]\n"
    "teach-category: every view in FILE... (.pcd, .ply, .txt) is a NAME\n"
    "(created if new). `correct` is the same, marked as corrections.\n";

int TeachOrCorrect(Context& ctx, const std::vector<std::string>& args,
                   bool correction) {
  Parsed p = ParseFlags(ctx, kTeachUsage, args, {"category"});
  if (p.exit) return *p.exit;
  const Flags& flags = *p.flags;
  const std::string category = flags.GetOr("category", "");
  if (category.empty()) {
    return UsageError(ctx, "--category NAME is required", kTeachUsage);
  }
  if (flags.positional().empty()) {
    return UsageError(ctx, "give at least one FILE", kTeachUsage);
  }
  const std::string path =
      "/v1/categories/" + client::EncodePathSegment(category) + "/views";
  return ForEachFile(
      ctx, flags.positional(), flags.GetOr("frame", "world"),
      [&](const api::WireCloud& cloud) {
        api::TeachViewRequest r;
        r.cloud = cloud;
        r.correction = correction;
        const Json body = api::ToJson(r, EncodingFor(cloud));
        return Call(ctx, "POST", path, &body);
      },
      [&](const std::string& file, const Json& body) -> std::optional<Failure> {
        auto r = api::ParseTeachViewResponse(body);
        if (!r.ok()) return BadAnswer(r.status());
        std::printf("%s: %s %s (view %lld; %s has %llu views%s)\n",
                    file.c_str(), correction ? "corrected to" : "taught",
                    r->category.c_str(), static_cast<long long>(r->view_id),
                    r->category.c_str(),
                    static_cast<unsigned long long>(r->category_views),
                    r->created_category ? "; new category" : "");
        return std::nullopt;
      });
}

constexpr const char* kTeachAffordanceUsage =
    "usage: engram --server URL teach-affordance --affordance NAME FILE...\n"
    "       [--table-normal x,y,z] [--frame F]\n"
    "teach-affordance: each object, in the pose it has, affords NAME.\n";

int TeachAffordance(Context& ctx, const std::vector<std::string>& args) {
  Parsed p = ParseFlags(ctx, kTeachAffordanceUsage, args,
                        {"affordance", "table-normal"});
  if (p.exit) return *p.exit;
  const Flags& flags = *p.flags;
  const std::string affordance = flags.GetOr("affordance", "");
  if (affordance.empty() || flags.positional().empty()) {
    return UsageError(ctx, "give --affordance NAME and FILE...",
                      kTeachAffordanceUsage);
  }
  auto normal = TableNormal(flags);
  if (!normal.ok()) {
    return UsageError(ctx, normal.status().message(), kTeachAffordanceUsage);
  }
  const std::string path =
      "/v1/affordances/" + client::EncodePathSegment(affordance) + "/views";
  return ForEachFile(
      ctx, flags.positional(), flags.GetOr("frame", "world"),
      [&](const api::WireCloud& cloud) {
        api::TeachAffordanceRequest r;
        r.cloud = cloud;
        r.table_normal = *normal;
        const Json body = api::ToJson(r, EncodingFor(cloud));
        return Call(ctx, "POST", path, &body);
      },
      [&](const std::string& file, const Json& body) -> std::optional<Failure> {
        auto r = api::ParseTeachAffordanceResponse(body);
        if (!r.ok()) return BadAnswer(r.status());
        std::printf("%s: affordance %s (instance %lld; %llu instances)\n",
                    file.c_str(), r->affordance.c_str(),
                    static_cast<long long>(r->instance_id),
                    static_cast<unsigned long long>(r->affordance_instances));
        return std::nullopt;
      });
}

constexpr const char* kTeachGraspUsage =
    "usage: engram --server URL teach-grasp --affordance NAME\n"
    "       --pose x,y,z,qx,qy,qz,qw FILE [--table-normal x,y,z] [--frame F]\n"
    "teach-grasp: --pose is the end-effector pose X_WG in the cloud's frame\n"
    "(metres; quaternion in ROS order x, y, z, w; approach along its +z).\n";

int TeachGrasp(Context& ctx, const std::vector<std::string>& args) {
  Parsed p = ParseFlags(ctx, kTeachGraspUsage, args,
                        {"affordance", "pose", "table-normal"});
  if (p.exit) return *p.exit;
  const Flags& flags = *p.flags;
  const std::string affordance = flags.GetOr("affordance", "");
  if (affordance.empty() || flags.positional().size() != 1) {
    return UsageError(ctx, "give --affordance NAME and exactly one FILE",
                      kTeachGraspUsage);
  }
  if (!flags.Has("pose")) {
    return UsageError(ctx, "--pose x,y,z,qx,qy,qz,qw is required",
                      kTeachGraspUsage);
  }
  auto numbers = flags.GetDoubles("pose", 7);
  if (!numbers.ok()) {
    return UsageError(ctx, numbers.status().message(), kTeachGraspUsage);
  }
  if (auto pose = perception::PoseFromArray(*numbers); !pose.ok()) {
    return UsageError(ctx, "--pose: " + pose.status().message(),
                      kTeachGraspUsage);
  }
  auto normal = TableNormal(flags);
  if (!normal.ok()) {
    return UsageError(ctx, normal.status().message(), kTeachGraspUsage);
  }
  const std::vector<double>& v = *numbers;
  return ForEachFile(
      ctx, flags.positional(), flags.GetOr("frame", "world"),
      [&](const api::WireCloud& cloud) {
        api::TeachGraspRequest r;
        r.cloud = cloud;
        r.affordance = affordance;
        r.pose.position = {v[0], v[1], v[2]};
        r.pose.orientation = {v[3], v[4], v[5], v[6]};
        r.table_normal = *normal;
        const Json body = api::ToJson(r, EncodingFor(cloud));
        return Call(ctx, "POST", "/v1/grasps", &body);
      },
      [&](const std::string& file, const Json& body) -> std::optional<Failure> {
        auto r = api::ParseTeachGraspResponse(body);
        if (!r.ok()) return BadAnswer(r.status());
        std::printf(
            "%s: grasp template %lld for %s (key point %s; radius %s m)\n",
            file.c_str(), static_cast<long long>(r->template_id),
            r->affordance.c_str(), Vec(r->key_point).c_str(),
            Fixed(r->radius).c_str());
        return std::nullopt;
      });
}

constexpr const char* kGraspUsage =
    "usage: engram --server URL grasp FILE [--table-normal x,y,z]\n"
    "       [--affordance NAME] [--base x,y,z --reach R]\n"
    "       [--box-min x,y,z --box-max x,y,z] [--frame F]\n"
    "grasp: the end-effector pose to grasp the object (POST\n"
    "/v1/grasps/plan), with ranked alternatives; reachable = within R of\n"
    "the base and/or inside the box.\n";

void PrintCandidate(const char* label, const api::GraspCandidateWire& g) {
  std::printf("  %s: template %lld, score %s\n", label,
              static_cast<long long>(g.template_id), Fixed(g.score).c_str());
  std::printf("    position    %s\n", Vec(g.pose.position, 4).c_str());
  std::printf("    orientation %s %s %s %s (x y z w)\n",
              Fixed(g.pose.orientation[0], 4).c_str(),
              Fixed(g.pose.orientation[1], 4).c_str(),
              Fixed(g.pose.orientation[2], 4).c_str(),
              Fixed(g.pose.orientation[3], 4).c_str());
}

int Grasp(Context& ctx, const std::vector<std::string>& args) {
  Parsed p = ParseFlags(
      ctx, kGraspUsage, args,
      {"table-normal", "affordance", "base", "reach", "box-min", "box-max"});
  if (p.exit) return *p.exit;
  const Flags& flags = *p.flags;
  if (flags.positional().size() != 1) {
    return UsageError(ctx, "give exactly one FILE", kGraspUsage);
  }
  auto normal = TableNormal(flags);
  auto base = OptionalVec(flags, "base");
  auto box_min = OptionalVec(flags, "box-min");
  auto box_max = OptionalVec(flags, "box-max");
  for (const Status& s :
       {normal.status(), base.status(), box_min.status(), box_max.status()}) {
    if (!s.ok()) return UsageError(ctx, s.message(), kGraspUsage);
  }
  if (base->has_value() != flags.Has("reach")) {
    return UsageError(ctx, "--base and --reach go together", kGraspUsage);
  }
  if (box_min->has_value() != box_max->has_value()) {
    return UsageError(ctx, "--box-min and --box-max go together", kGraspUsage);
  }
  auto reach = flags.GetDouble("reach", 0.0);
  if (!reach.ok() || (flags.Has("reach") && !(*reach > 0))) {
    return UsageError(ctx, "--reach must be a positive number of metres",
                      kGraspUsage);
  }
  std::optional<api::WireWorkspace> workspace;
  if (base->has_value() || box_min->has_value()) {
    api::WireWorkspace w;
    w.base = *base;
    w.max_reach = *reach;
    w.box_min = *box_min;
    w.box_max = *box_max;
    workspace = w;
  }
  std::optional<std::string> affordance = flags.Get("affordance");
  return ForEachFile(
      ctx, flags.positional(), flags.GetOr("frame", "world"),
      [&](const api::WireCloud& cloud) {
        api::PlanGraspRequest r;
        r.cloud = cloud;
        r.table_normal = *normal;
        r.affordance = affordance;
        r.workspace = workspace;
        const Json body = api::ToJson(r, EncodingFor(cloud));
        return Call(ctx, "POST", "/v1/grasps/plan", &body);
      },
      [&](const std::string& file, const Json& body) -> std::optional<Failure> {
        auto r = api::ParsePlanGraspResponse(body);
        if (!r.ok()) return BadAnswer(r.status());
        if (!r->found || !r->grasp) {
          std::printf("%s: no grasp (%s)\n", file.c_str(), r->reason.c_str());
          return std::nullopt;
        }
        std::printf("%s: grasp for affordance %s, frame %s\n", file.c_str(),
                    r->affordance.name.c_str(), r->frame.c_str());
        PrintCandidate("best", *r->grasp);
        for (size_t i = 0; i < r->alternatives.size(); ++i) {
          PrintCandidate(("alternative " + std::to_string(i + 1)).c_str(),
                         r->alternatives[i]);
        }
        return std::nullopt;
      });
}

constexpr const char* kCategoriesUsage =
    "usage: engram --server URL categories [NAME]\n"
    "The categories with their view and correction counts, or one category's\n"
    "views (who taught each, when, which were corrections).\n";

int Categories(Context& ctx, const std::vector<std::string>& args) {
  Parsed p = ParseFlags(ctx, kCategoriesUsage, args, {});
  if (p.exit) return *p.exit;
  const Flags& flags = *p.flags;
  if (flags.positional().size() > 1) {
    return UsageError(ctx, "give at most one NAME", kCategoriesUsage);
  }
  if (flags.positional().size() == 1) {
    const std::string& name = flags.positional()[0];
    Answer a =
        Call(ctx, "GET", "/v1/categories/" + client::EncodePathSegment(name));
    if (!a.ok) return Report(ctx, a.failure, "");
    if (ctx.options.json) {
      PrintJson(a.body);
      return kExitOk;
    }
    std::printf("%s: %s views, %s corrections\n", name.c_str(),
                a.body.value("views", Json()).dump().c_str(),
                a.body.value("corrections", Json()).dump().c_str());
    const Json list = a.body.value("view_list", Json::array());
    for (const Json& v : list) {
      if (!v.is_object()) continue;
      std::printf("  view %s  %s points  by %s at %s%s\n",
                  v.value("id", Json()).dump().c_str(),
                  v.value("points", Json()).dump().c_str(),
                  v.value("taught_by", std::string("?")).c_str(),
                  v.value("taught_at", std::string("?")).c_str(),
                  v.value("correction", false) ? "  (correction)" : "");
    }
    return kExitOk;
  }
  Answer a = Call(ctx, "GET", "/v1/categories");
  if (!a.ok) return Report(ctx, a.failure, "");
  if (ctx.options.json) {
    PrintJson(a.body);
    return kExitOk;
  }
  auto list = api::ParseCategoryList(a.body);
  if (!list.ok()) return Report(ctx, BadAnswer(list.status()), "");
  if (list->categories.empty()) {
    std::printf("no categories yet\n");
    return kExitOk;
  }
  std::printf("%-32s %8s %12s\n", "category", "views", "corrections");
  for (const api::CategorySummary& c : list->categories) {
    std::printf("%-32s %8llu %12llu\n", c.name.c_str(),
                static_cast<unsigned long long>(c.views),
                static_cast<unsigned long long>(c.corrections));
  }
  std::printf("%zu categories, %llu views\n", list->categories.size(),
              static_cast<unsigned long long>(list->total_views));
  return kExitOk;
}

constexpr const char* kForgetUsage =
    "usage: engram --server URL forget --category NAME\n"
    "Deletes a category and its views (admin tokens only).\n";

int Forget(Context& ctx, const std::vector<std::string>& args) {
  Parsed p = ParseFlags(ctx, kForgetUsage, args, {"category"});
  if (p.exit) return *p.exit;
  const Flags& flags = *p.flags;
  if (!flags.Has("category") || !flags.positional().empty()) {
    return UsageError(ctx, "give --category NAME", kForgetUsage);
  }
  const std::string name = *flags.Get("category");
  Answer a =
      Call(ctx, "DELETE", "/v1/categories/" + client::EncodePathSegment(name));
  if (!a.ok) return Report(ctx, a.failure, "");
  if (ctx.options.json) {
    PrintJson(a.body);
  } else {
    std::printf("deleted %s (%s views)\n", name.c_str(),
                a.body.value("views_removed", Json()).dump().c_str());
  }
  return kExitOk;
}

// A GET whose answer is printed as it is (JSON), for the lists that have no
// table of their own.
int ShowJson(Context& ctx, const std::vector<std::string>& args,
             const char* usage, const char* path) {
  Parsed p = ParseFlags(ctx, usage, args, {});
  if (p.exit) return *p.exit;
  if (!p.flags->positional().empty()) {
    return UsageError(ctx, "takes no arguments", usage);
  }
  Answer a = Call(ctx, "GET", path);
  if (!a.ok) return Report(ctx, a.failure, "");
  PrintJson(a.body);
  return kExitOk;
}

constexpr const char* kInfoUsage =
    "usage: engram --server URL info\n"
    "The server: version, who the token is, descriptor and learner\n"
    "parameters, limits and counts (GET /v1/info).\n";

int Info(Context& ctx, const std::vector<std::string>& args) {
  Parsed p = ParseFlags(ctx, kInfoUsage, args, {});
  if (p.exit) return *p.exit;
  if (!p.flags->positional().empty()) {
    return UsageError(ctx, "takes no arguments", kInfoUsage);
  }
  Answer a = Call(ctx, "GET", "/v1/info");
  if (!a.ok) return Report(ctx, a.failure, "");
  if (ctx.options.json) {
    PrintJson(a.body);
    return kExitOk;
  }
  const Json& b = a.body;
  const Json principal = b.value("principal", Json::object());
  const Json params = b.value("parameters", Json::object());
  const Json counts = b.value("counts", Json::object());
  std::printf("%s %s at %s (database %s, auth %s)\n",
              b.value("name", std::string("?")).c_str(),
              b.value("version", std::string("?")).c_str(),
              ctx.options.url.c_str(),
              b.value("database", std::string("?")).c_str(),
              b.value("auth", std::string("?")).c_str());
  std::printf("you are %s (role %s)\n",
              principal.value("name", std::string("?")).c_str(),
              principal.value("role", std::string("?")).c_str());
  std::printf("parameters: %s\n", params.dump().c_str());
  std::printf("counts: %s\n", counts.dump().c_str());
  return kExitOk;
}

constexpr const char* kExportUsage =
    "usage: engram --server URL export [--out FILE]\n"
    "The whole knowledge base (raw views, affordance instances, grasp\n"
    "templates) as one JSON bundle, to FILE or stdout (GET /v1/export).\n";

int Export(Context& ctx, const std::vector<std::string>& args) {
  Parsed p = ParseFlags(ctx, kExportUsage, args, {"out"});
  if (p.exit) return *p.exit;
  const Flags& flags = *p.flags;
  if (!flags.positional().empty()) {
    return UsageError(ctx, "takes no FILE argument; use --out FILE",
                      kExportUsage);
  }
  Answer a = Call(ctx, "GET", "/v1/export");
  if (!a.ok) return Report(ctx, a.failure, "");
  const auto count = [&](const char* key) {
    const Json* v = api::Find(a.body, key);
    return v != nullptr && v->is_array() ? v->size() : size_t{0};
  };
  const std::string summary = std::to_string(count("views")) + " views, " +
                              std::to_string(count("affordance_instances")) +
                              " affordance instances, " +
                              std::to_string(count("grasp_templates")) +
                              " grasp templates";
  if (!flags.Has("out")) {
    std::printf("%s\n", a.text.c_str());
    return kExitOk;
  }
  const std::string out = *flags.Get("out");
  {
    std::ofstream file(out, std::ios::binary | std::ios::trunc);
    file << a.text;
    file.close();
    if (!file) {
      return Report(
          ctx, {kExitFailure, InternalError(out + ": cannot write"), 0}, "");
    }
  }
  if (ctx.options.json) {
    PrintJson({{"file", out},
               {"views", count("views")},
               {"affordance_instances", count("affordance_instances")},
               {"grasp_templates", count("grasp_templates")}});
  } else {
    std::printf("exported %s to %s\n", summary.c_str(), out.c_str());
  }
  return kExitOk;
}

constexpr const char* kImportUsage =
    "usage: engram --server URL import FILE\n"
    "Adds a bundle written by `export` (views, affordance instances, grasp\n"
    "templates; all or nothing) to the server's knowledge (POST /v1/import).\n";

int Import(Context& ctx, const std::vector<std::string>& args) {
  Parsed p = ParseFlags(ctx, kImportUsage, args, {});
  if (p.exit) return *p.exit;
  const Flags& flags = *p.flags;
  if (flags.positional().size() != 1) {
    return UsageError(ctx, "give exactly one FILE", kImportUsage);
  }
  const std::string& path = flags.positional()[0];
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    return Report(ctx, {kExitFailure, NotFoundError(path + ": cannot read"), 0},
                  "");
  }
  std::stringstream text;
  text << in.rdbuf();
  StatusOr<Json> bundle = api::ParseJson(text.str());
  if (!bundle.ok()) {
    return Report(ctx,
                  {kExitFailure,
                   InvalidArgumentError(path + ": not a JSON bundle: " +
                                        bundle.status().message()),
                   0},
                  "");
  }
  Answer a = Call(ctx, "POST", "/v1/import", &*bundle);
  if (!a.ok) return Report(ctx, a.failure, path);
  if (ctx.options.json) {
    PrintJson(a.body);
    return kExitOk;
  }
  std::printf(
      "imported %s views (%s new categories), %s affordance instances, %s "
      "grasp templates\n",
      a.body.value("views", Json()).dump().c_str(),
      a.body.value("new_categories", Json()).dump().c_str(),
      a.body.value("affordance_instances", Json()).dump().c_str(),
      a.body.value("grasp_templates", Json()).dump().c_str());
  return kExitOk;
}

// ---- scenes and the world model ----

std::string Cell(const std::optional<std::string>& v) {
  return v ? *v : std::string("-");
}

// The objects as a table: TrackID, category, confidence, affordance, box
// centre (in the frame of the robot's scene cloud).
void PrintObjectTable(const std::vector<api::SceneObjectWire>& objects) {
  std::printf("%6s  %-20s %10s  %-20s %s\n", "track", "category", "confidence",
              "affordance", "box centre (x y z, m)");
  for (const api::SceneObjectWire& o : objects) {
    std::printf("%6lld  %-20s %10s  %-20s %s%s\n",
                static_cast<long long>(o.track_id), Cell(o.category).c_str(),
                o.confidence ? Fixed(*o.confidence).c_str() : "-",
                Cell(o.affordance).c_str(), Vec(o.box.center).c_str(),
                o.missed > 0
                    ? ("  (missed " + std::to_string(o.missed) + ")").c_str()
                    : "");
  }
}

StatusOr<api::SceneCloudWire> LoadSceneCloud(const std::string& path,
                                             const std::string& frame) {
  perception::CloudReadOptions keep;
  keep.keep_non_finite = true;
  ASSIGN_OR_RETURN(perception::CloudReadResult read,
                   perception::ReadPointCloudFile(path, keep));
  perception::PointCloud& cloud = read.cloud;
  const bool organized =
      cloud.height > 1 && cloud.width > 0 &&
      static_cast<size_t>(cloud.width) * cloud.height == cloud.size();
  if (!organized) cloud = perception::DropNonFinite(cloud);
  api::SceneCloudWire w;
  w.cloud.frame = frame;
  w.cloud.points.reserve(cloud.size());
  for (const auto& pt : cloud.points) {
    w.cloud.points.push_back({pt.x(), pt.y(), pt.z()});
  }
  w.cloud.colors = cloud.colors;
  if (organized) {
    w.width = cloud.width;
    w.height = cloud.height;
  }
  return w;
}

constexpr const char* kSceneUsage =
    "usage: engram --server URL scene --robot R FILE [--table-normal x,y,z]\n"
    "       [--frame F] [--include-indices]\n"
    "Posts FILE (.pcd, .ply; an organized PCD keeps its layout and NaN\n"
    "points) as what robot R's camera sees (POST /v1/robots/R/scenes) and\n"
    "prints the objects on the table: TrackID, category, confidence,\n"
    "affordance, box centre (in the cloud's frame). --json: the answer.\n";

int Scene(Context& ctx, const std::vector<std::string>& args) {
  std::vector<std::string> rest;
  bool indices = false;
  for (const std::string& a : args) {
    if (a == "--include-indices") {
      indices = true;
    } else {
      rest.push_back(a);
    }
  }
  Parsed p = ParseFlags(ctx, kSceneUsage, rest, {"robot", "table-normal"});
  if (p.exit) return *p.exit;
  const Flags& flags = *p.flags;
  const std::string robot = flags.GetOr("robot", "");
  if (robot.empty()) {
    return UsageError(ctx, "--robot R is required", kSceneUsage);
  }
  if (flags.positional().size() != 1) {
    return UsageError(ctx, "give exactly one FILE", kSceneUsage);
  }
  auto normal = TableNormal(flags);
  if (!normal.ok()) {
    return UsageError(ctx, normal.status().message(), kSceneUsage);
  }
  const std::string& file = flags.positional()[0];
  StatusOr<api::SceneCloudWire> cloud =
      LoadSceneCloud(file, flags.GetOr("frame", "world"));
  if (!cloud.ok()) return Report(ctx, {kExitFailure, cloud.status(), 0}, "");
  api::SceneRequest r;
  r.table_normal = *normal;
  r.include_indices = indices;
  const api::CloudEncoding encoding = cloud->cloud.colors.empty()
                                          ? api::CloudEncoding::kXyz32
                                          : api::CloudEncoding::kXyzRgb32;
  r.cloud = *std::move(cloud);
  const Json body = api::ToJson(r, encoding);
  Answer a =
      Call(ctx, "POST",
           "/v1/robots/" + client::EncodePathSegment(robot) + "/scenes", &body);
  if (!a.ok) return Report(ctx, a.failure, file);
  if (ctx.options.json) {
    PrintJson(a.body);
    return kExitOk;
  }
  StatusOr<api::SceneResponse> out = api::ParseSceneResponse(a.body);
  if (!out.ok()) return Report(ctx, BadAnswer(out.status()), file);
  std::printf("%s: robot %s, frame %lld, %zu object%s", file.c_str(),
              out->robot.c_str(), static_cast<long long>(out->frame),
              out->objects.size(), out->objects.size() == 1 ? "" : "s");
  if (out->table) {
    std::printf(" on the table (normal %s)", Vec(out->table->normal).c_str());
  }
  std::printf(", %.1f ms\n", out->timing_ms.total);
  PrintObjectTable(out->objects);
  return kExitOk;
}

constexpr const char* kObjectsUsage =
    "usage: engram --server URL objects --robot R [--track N]\n"
    "Robot R's world model: the tracked objects with TrackID, category,\n"
    "confidence, affordance and box centre (GET /v1/robots/R/objects), or\n"
    "one object with --track N. Without --robot: the robots that have sent\n"
    "scenes (GET /v1/robots). --json: the answer.\n";

int Objects(Context& ctx, const std::vector<std::string>& args) {
  Parsed p = ParseFlags(ctx, kObjectsUsage, args, {"robot", "track"});
  if (p.exit) return *p.exit;
  const Flags& flags = *p.flags;
  if (!flags.positional().empty()) {
    return UsageError(ctx, "takes no FILE arguments", kObjectsUsage);
  }
  const std::string robot = flags.GetOr("robot", "");
  if (robot.empty()) {
    if (flags.Has("track")) {
      return UsageError(ctx, "--track needs --robot R", kObjectsUsage);
    }
    Answer a = Call(ctx, "GET", "/v1/robots");
    if (!a.ok) return Report(ctx, a.failure, "");
    if (ctx.options.json) {
      PrintJson(a.body);
      return kExitOk;
    }
    const Json* robots = api::Find(a.body, "robots");
    if (robots == nullptr || !robots->is_array()) {
      return Report(ctx, BadAnswer(DataLossError("no \"robots\" array")), "");
    }
    std::printf("%-24s %8s %8s  %s\n", "robot", "frames", "objects", "updated");
    for (const Json& r : *robots) {
      std::printf("%-24s %8s %8s  %s\n",
                  r.value("robot", std::string("?")).c_str(),
                  r.value("frames", Json()).dump().c_str(),
                  r.value("objects", Json()).dump().c_str(),
                  r.value("updated", std::string("?")).c_str());
    }
    return kExitOk;
  }
  std::string path =
      "/v1/robots/" + client::EncodePathSegment(robot) + "/objects";
  if (flags.Has("track")) {
    auto track = flags.GetInt("track", 0);
    if (!track.ok() || *track < 0) {
      return UsageError(ctx, "--track must be a TrackID (an integer >= 0)",
                        kObjectsUsage);
    }
    path += "/" + std::to_string(*track);
  }
  Answer a = Call(ctx, "GET", path);
  if (!a.ok) return Report(ctx, a.failure, "");
  if (ctx.options.json) {
    PrintJson(a.body);
    return kExitOk;
  }
  if (flags.Has("track")) {
    StatusOr<api::SceneObjectWire> o = api::ParseSceneObject(a.body, "");
    if (!o.ok()) return Report(ctx, BadAnswer(o.status()), "");
    PrintObjectTable({*o});
    std::printf("box dimensions %s m, %llu points, frames %lld..%lld\n",
                Vec(o->box.dimensions).c_str(),
                static_cast<unsigned long long>(o->points),
                static_cast<long long>(o->first_frame),
                static_cast<long long>(o->last_frame));
    return kExitOk;
  }
  StatusOr<api::ObjectListResponse> out = api::ParseObjectListResponse(a.body);
  if (!out.ok()) return Report(ctx, BadAnswer(out.status()), "");
  std::printf("robot %s, frame %lld: %zu object%s\n", out->robot.c_str(),
              static_cast<long long>(out->frame), out->objects.size(),
              out->objects.size() == 1 ? "" : "s");
  PrintObjectTable(out->objects);
  return kExitOk;
}

constexpr const char* kAffordancesUsage =
    "usage: engram --server URL affordances\n"
    "Every affordance with its instance and grasp template counts, as JSON.\n";
constexpr const char* kGraspsUsage =
    "usage: engram --server URL grasps\n"
    "Every stored grasp template (pose, affordance, provenance), as JSON.\n";

struct RemoteCommand {
  const char* name;
  const char* summary;
  int (*run)(Context&, const std::vector<std::string>&);
};

const std::vector<RemoteCommand>& RemoteCommands() {
  static const std::vector<RemoteCommand> commands = {
      {"info", "the server, your token's role, parameters and counts", &Info},
      {"ask", "ask-category: category and affordance of views", &Ask},
      {"teach", "teach-category: add views to a category",
       [](Context& c, const std::vector<std::string>& a) {
         return TeachOrCorrect(c, a, false);
       }},
      {"correct", "correct-category: the answer was wrong, it is NAME",
       [](Context& c, const std::vector<std::string>& a) {
         return TeachOrCorrect(c, a, true);
       }},
      {"teach-affordance", "teach the grasp affordance of views",
       &TeachAffordance},
      {"teach-grasp", "teach a grasp: end-effector pose on an object",
       &TeachGrasp},
      {"grasp", "plan a grasp: end-effector pose for an object", &Grasp},
      {"scene", "post a scene for a robot; print its objects", &Scene},
      {"objects", "a robot's world model (tracked objects), or the robots",
       &Objects},
      {"categories", "list the categories, or one category's views",
       &Categories},
      {"affordances", "list the affordances (JSON)",
       [](Context& c, const std::vector<std::string>& a) {
         return ShowJson(c, a, kAffordancesUsage, "/v1/affordances");
       }},
      {"grasps", "list the grasp templates (JSON)",
       [](Context& c, const std::vector<std::string>& a) {
         return ShowJson(c, a, kGraspsUsage, "/v1/grasps");
       }},
      {"forget", "delete a category and its views (admin)", &Forget},
      {"export", "the whole knowledge base as one JSON bundle", &Export},
      {"import", "add a bundle written by export", &Import},
  };
  return commands;
}

constexpr const char* kGlobalUsage =
    "usage: engram --server URL [--token TOKEN] [--json] [--timeout S]\n"
    "              COMMAND [ARGS]\n"
    "Runs COMMAND against a live engramd. URL is http://HOST[:PORT] (port\n"
    "8080 by default). TOKEN defaults to $ENGRAM_TOKEN (prefer it: command\n"
    "lines are visible to other users). --json prints one JSON document.\n"
    "--timeout: seconds per request (default 30).\n"
    "Exit codes: 0 ok, 1 local failure (unreadable file), 2 usage error,\n"
    "3 the server answered with an error, 4 no answer (cannot connect,\n"
    "connection lost, timeout).\n";

void PrintRemoteUsage(FILE* out) {
  std::fputs(kGlobalUsage, out);
  std::fprintf(out, "\ncommands:\n");
  for (const RemoteCommand& c : RemoteCommands()) {
    std::fprintf(out, "  %-17s %s\n", c.name, c.summary);
  }
  std::fprintf(out, "  %-17s %s\n", "eval",
               "the simulated teacher against the server (engram eval "
               "--help)");
}

int GlobalUsageError(const std::string& why) {
  std::fprintf(stderr, "engram: %s\n\n", why.c_str());
  PrintRemoteUsage(stderr);
  return kExitUsage;
}

}  // namespace

StatusOr<ServerAddress> ParseServerUrl(const std::string& url) {
  std::string rest = url;
  const std::string scheme = "http://";
  if (rest.rfind("https://", 0) == 0) {
    return InvalidArgumentError(
        "--server: https is not supported by this client; put engramd "
        "behind a TLS proxy on the robot's side, or use http:// on a "
        "trusted network");
  }
  if (rest.rfind(scheme, 0) == 0) {
    rest = rest.substr(scheme.size());
  } else if (rest.find("://") != std::string::npos) {
    return InvalidArgumentError("--server: '" + url +
                                "': only http:// URLs are supported");
  }
  while (!rest.empty() && rest.back() == '/') rest.pop_back();
  if (rest.find('/') != std::string::npos ||
      rest.find('?') != std::string::npos) {
    return InvalidArgumentError("--server: '" + url +
                                "': give http://HOST[:PORT] without a path");
  }
  ServerAddress a;
  std::string port;
  if (!rest.empty() && rest.front() == '[') {
    const size_t close = rest.find(']');
    if (close == std::string::npos) {
      return InvalidArgumentError("--server: '" + url + "': unclosed '['");
    }
    a.host = rest.substr(1, close - 1);
    const std::string after = rest.substr(close + 1);
    if (!after.empty()) {
      if (after[0] != ':') {
        return InvalidArgumentError("--server: '" + url + "': bad port");
      }
      port = after.substr(1);
    }
  } else {
    const size_t colon = rest.rfind(':');
    a.host = rest.substr(0, colon);
    if (colon != std::string::npos) port = rest.substr(colon + 1);
  }
  if (a.host.empty()) {
    return InvalidArgumentError("--server: '" + url + "': no host");
  }
  if (!port.empty()) {
    StatusOr<long long> p = ParseInt(port);
    if (!p.ok() || *p < 1 || *p > 65535) {
      return InvalidArgumentError("--server: '" + url +
                                  "': the port must be 1..65535");
    }
    a.port = static_cast<int>(*p);
  }
  return a;
}

bool IsGlobalRemoteFlag(const std::string& arg) {
  for (const char* f : {"--server", "--token", "--json", "--timeout"}) {
    const std::string flag = f;
    if (arg == flag || arg.rfind(flag + "=", 0) == 0) return true;
  }
  return false;
}

int RunRemoteMode(const std::vector<std::string>& args) {
  RemoteOptions options;
  std::optional<std::string> server, token;
  std::string timeout = "30";
  size_t i = 0;
  for (; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (!IsGlobalRemoteFlag(a)) break;
    if (a == "--json") {
      options.json = true;
      continue;
    }
    std::string name = a, value;
    const size_t eq = a.find('=');
    if (eq != std::string::npos) {
      name = a.substr(0, eq);
      value = a.substr(eq + 1);
    } else {
      if (i + 1 >= args.size()) return GlobalUsageError(a + " needs a value");
      value = args[++i];
    }
    if (name == "--server") server = value;
    if (name == "--token") token = value;
    if (name == "--timeout") timeout = value;
  }
  if (!server) {
    return GlobalUsageError("--token, --json and --timeout need --server URL");
  }
  StatusOr<ServerAddress> address = ParseServerUrl(*server);
  if (!address.ok()) return GlobalUsageError(address.status().message());
  StatusOr<double> seconds = ParseDouble(timeout);
  if (!seconds.ok() || !(*seconds > 0) || *seconds > 3600) {
    return GlobalUsageError(
        "--timeout must be a number of seconds in (0, 3600]");
  }
  options.url = *server;
  options.address = *address;
  options.timeout_ms = static_cast<int>(std::lround(*seconds * 1000));
  if (!token) {
    const char* env = std::getenv("ENGRAM_TOKEN");
    if (env != nullptr) token = env;
  }
  options.token = token.value_or("");

  if (i >= args.size()) return GlobalUsageError("give a COMMAND");
  const std::string command = args[i];
  std::vector<std::string> rest(args.begin() + static_cast<long>(i) + 1,
                                args.end());
  if (command == "help" || command == "--help" || command == "-h") {
    PrintRemoteUsage(stdout);
    return kExitOk;
  }
  if (command == "eval") {
    rest.push_back("--server");
    rest.push_back(*server);
    if (!options.token.empty()) {
      rest.push_back("--token");
      rest.push_back(options.token);
    }
    rest.push_back("--timeout");
    rest.push_back(timeout);
    return RunEval(rest);
  }
  for (const RemoteCommand& c : RemoteCommands()) {
    if (command != c.name) continue;
    Context ctx;
    ctx.options = options;
    ctx.command = command;
    client::ClientOptions co;
    co.host = options.address.host;
    co.port = options.address.port;
    co.token = options.token;
    co.timeout_ms = options.timeout_ms;
    ctx.client = std::make_unique<client::Client>(co);
    return c.run(ctx, rest);
  }
  return GlobalUsageError("'" + command +
                          "' does not run against a server (it is local, or "
                          "unknown)");
}

}  // namespace engram::tools
