// The affordance and grasp commands of remote mode: teach-affordance,
// teach-grasp, grasp (plan a grasp), and the lists of affordances and of
// grasp templates.
#include <cstdio>

#include "perception/pose.h"
#include "tools/remote/remote_commands.h"

namespace engram::tools::remote {
namespace {

constexpr const char* kTeachAffordanceUsage =
    "usage: engram --server URL teach-affordance --affordance NAME FILE...\n"
    "       [--table-normal x,y,z] [--frame F]\n"
    "teach-affordance: each object, in the pose it has, affords NAME.\n";

constexpr const char* kTeachGraspUsage =
    "usage: engram --server URL teach-grasp --affordance NAME\n"
    "       --pose x,y,z,qx,qy,qz,qw FILE [--table-normal x,y,z] [--frame F]\n"
    "teach-grasp: --pose is the end-effector pose X_WG in the cloud's frame\n"
    "(metres; quaternion in ROS order x, y, z, w; approach along its +z).\n";

constexpr const char* kGraspUsage =
    "usage: engram --server URL grasp FILE [--table-normal x,y,z]\n"
    "       [--affordance NAME] [--base x,y,z --reach R]\n"
    "       [--box-min x,y,z --box-max x,y,z] [--frame F]\n"
    "grasp: the end-effector pose to grasp the object (POST\n"
    "/v1/grasps/plan), with ranked alternatives; reachable = within R of\n"
    "the base and/or inside the box.\n";

constexpr const char* kAffordancesUsage =
    "usage: engram --server URL affordances\n"
    "Every affordance with its instance and grasp template counts, as JSON.\n";

constexpr const char* kGraspsUsage =
    "usage: engram --server URL grasps\n"
    "Every stored grasp template (pose, affordance, provenance), as JSON.\n";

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

// A list whose answer is printed as it is (JSON), for the lists that have
// no table of their own.
int ShowJson(Context& ctx, const Args& args, const char* usage,
             StatusOr<Json> (client::Client::*list)()) {
  Parsed p = ParseFlags(ctx, usage, args, {});
  if (p.exit) return *p.exit;
  if (!p.flags->positional().empty()) {
    return UsageError(ctx, "takes no arguments", usage);
  }
  return Show(ctx, Await(ctx, (ctx.client.get()->*list)()), "",
              [](const Json& body) { PrintJson(body); });
}

}  // namespace

int TeachAffordance(Context& ctx, const Args& args) {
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
  return ForEachFile(
      ctx, flags.positional(), flags.GetOr("frame", "world"),
      [&](const api::WireCloud& cloud) {
        return ctx.client->TeachAffordance(
            affordance,
            ViewRequest<api::TeachAffordanceRequest>(cloud, *normal));
      },
      [&](const std::string& file, const api::TeachAffordanceResponse& r) {
        std::printf("%s: affordance %s (instance %lld; %llu instances)\n",
                    file.c_str(), r.affordance.c_str(),
                    static_cast<long long>(r.instance_id),
                    static_cast<unsigned long long>(r.affordance_instances));
      });
}

int TeachGrasp(Context& ctx, const Args& args) {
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
        auto r = ViewRequest<api::TeachGraspRequest>(cloud, *normal);
        r.affordance = affordance;
        r.pose.position = {v[0], v[1], v[2]};
        r.pose.orientation = {v[3], v[4], v[5], v[6]};
        return ctx.client->TeachGrasp(r);
      },
      [&](const std::string& file, const api::TeachGraspResponse& r) {
        std::printf(
            "%s: grasp template %lld for %s (key point %s; radius %s m)\n",
            file.c_str(), static_cast<long long>(r.template_id),
            r.affordance.c_str(), Vec(r.key_point).c_str(),
            Fixed(r.radius).c_str());
      });
}

int Grasp(Context& ctx, const Args& args) {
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
  const std::optional<api::WireWorkspace> workspace =
      GraspWorkspace(*base, *reach, *box_min, *box_max);
  std::optional<std::string> affordance = flags.Get("affordance");
  return ForEachFile(
      ctx, flags.positional(), flags.GetOr("frame", "world"),
      [&](const api::WireCloud& cloud) {
        auto r = ViewRequest<api::PlanGraspRequest>(cloud, *normal);
        r.affordance = affordance;
        r.workspace = workspace;
        return ctx.client->PlanGrasp(r);
      },
      [&](const std::string& file, const api::PlanGraspResponse& r) {
        if (!r.found || !r.grasp) {
          std::printf("%s: no grasp (%s)\n", file.c_str(), r.reason.c_str());
          return;
        }
        std::printf("%s: grasp for affordance %s, frame %s\n", file.c_str(),
                    r.affordance.name.c_str(), r.frame.c_str());
        PrintCandidate("best", *r.grasp);
        for (size_t i = 0; i < r.alternatives.size(); ++i) {
          PrintCandidate(("alternative " + std::to_string(i + 1)).c_str(),
                         r.alternatives[i]);
        }
      });
}

int Affordances(Context& ctx, const Args& args) {
  return ShowJson(ctx, args, kAffordancesUsage,
                  &client::Client::ListAffordances);
}

int Grasps(Context& ctx, const Args& args) {
  return ShowJson(ctx, args, kGraspsUsage, &client::Client::ListGrasps);
}

}  // namespace engram::tools::remote
