// The scene commands of remote mode: scene (post what a robot's camera sees,
// print the objects on the table) and objects (a robot's world model, or
// the robots).
#include <cstdio>

#include "api/scene_messages.h"
#include "perception/cloud_io.h"
#include "tools/remote/remote_commands.h"

namespace engram::tools::remote {
namespace {

constexpr const char* kSceneUsage =
    "usage: engram --server URL scene --robot R FILE [--table-normal x,y,z]\n"
    "       [--frame F] [--include-indices]\n"
    "Posts FILE (.pcd, .ply; an organized PCD keeps its layout and NaN\n"
    "points) as what robot R's camera sees (POST /v1/robots/R/scenes) and\n"
    "prints the objects on the table: TrackID, category, confidence,\n"
    "affordance, box centre (in the cloud's frame). --json: the answer.\n";

constexpr const char* kObjectsUsage =
    "usage: engram --server URL objects --robot R [--track N]\n"
    "Robot R's world model: the tracked objects with TrackID, category,\n"
    "confidence, affordance and box centre (GET /v1/robots/R/objects), or\n"
    "one object with --track N. Without --robot: the robots that have sent\n"
    "scenes (GET /v1/robots). --json: the answer.\n";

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

// A scene file: an organized cloud (width x height = its points) keeps its
// layout and its NaN points; any other drops the non-finite ones.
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

// GET /v1/robots: the robots that have sent scenes.
int ShowRobots(Context& ctx) {
  Answer<Json> a = Await(ctx, ctx.client->ListRobots());
  if (a.failure) return Report(ctx, *a.failure, "");
  if (ctx.options.json) {
    PrintJson(a.json);
    return kExitOk;
  }
  const Json* robots = api::Find(*a.value, "robots");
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

}  // namespace

int Scene(Context& ctx, const Args& args) {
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
  r.cloud = *std::move(cloud);
  return Show(ctx, Await(ctx, ctx.client->PostScene(robot, r)), file,
              [&](const api::SceneResponse& out) {
                std::printf(
                    "%s: robot %s, frame %lld, %zu object%s", file.c_str(),
                    out.robot.c_str(), static_cast<long long>(out.frame),
                    out.objects.size(), out.objects.size() == 1 ? "" : "s");
                if (out.table) {
                  std::printf(" on the table (normal %s)",
                              Vec(out.table->normal).c_str());
                }
                std::printf(", %.1f ms\n", out.timing_ms.total);
                PrintObjectTable(out.objects);
              });
}

int Objects(Context& ctx, const Args& args) {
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
    return ShowRobots(ctx);
  }
  if (flags.Has("track")) {
    auto track = flags.GetInt("track", 0);
    if (!track.ok() || *track < 0) {
      return UsageError(ctx, "--track must be a TrackID (an integer >= 0)",
                        kObjectsUsage);
    }
    return Show(ctx, Await(ctx, ctx.client->GetObject(robot, *track)), "",
                [](const api::SceneObjectWire& o) {
                  PrintObjectTable({o});
                  std::printf(
                      "box dimensions %s m, %llu points, frames %lld..%lld\n",
                      Vec(o.box.dimensions).c_str(),
                      static_cast<unsigned long long>(o.points),
                      static_cast<long long>(o.first_frame),
                      static_cast<long long>(o.last_frame));
                });
  }
  return Show(ctx, Await(ctx, ctx.client->ListObjects(robot)), "",
              [](const api::ObjectListResponse& out) {
                std::printf(
                    "robot %s, frame %lld: %zu object%s\n", out.robot.c_str(),
                    static_cast<long long>(out.frame), out.objects.size(),
                    out.objects.size() == 1 ? "" : "s");
                PrintObjectTable(out.objects);
              });
}

}  // namespace engram::tools::remote
