#include "tools/grasp_bench/protocol.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <utility>

#include "common/random.h"
#include "perception/good.h"

namespace engram::grasp_bench {
namespace {

using Eigen::Isometry3d;
using Eigen::Vector3d;
using perception::PointCloud;
using perception::Pose;

constexpr double kPi = 3.14159265358979323846;

// Independent, reproducible streams per purpose and object.
uint64_t StreamSeed(uint64_t seed, uint64_t purpose, uint64_t object,
                    uint64_t index) {
  uint64_t h = seed * 0x9E3779B97F4A7C15ull;
  for (uint64_t v : {purpose, object, index}) {
    h ^= v + 0x9E3779B97F4A7C15ull + (h << 6) + (h >> 2);
  }
  return h;
}

enum Purpose : uint64_t {
  kScenes = 1,
  kViews = 2,
  kTeachScene = 3,
  kTeachView = 4
};

// The stable pose turned by `yaw` about the vertical and moved by `offset`.
Pose Yawed(const Pose& stable, double yaw, const Vector3d& offset) {
  const Eigen::Quaterniond turn(Eigen::AngleAxisd(yaw, Vector3d::UnitZ()));
  Pose p;
  p.orientation = (turn * stable.orientation).normalized();
  p.position = turn * stable.position + offset;
  return p;
}

// The best candidate and the alternatives of a found plan.
std::vector<models::GraspCandidate*> AllCandidates(models::GraspPlan& plan) {
  std::vector<models::GraspCandidate*> out;
  if (!plan.found) return out;
  out.push_back(&plan.best);
  for (models::GraspCandidate& c : plan.alternatives) out.push_back(&c);
  return out;
}

class InProcessBackend final : public EngramBackend {
 public:
  InProcessBackend(const models::GraspParams& grasp,
                   const models::AffordanceParams& affordance)
      : grasp_params_(grasp), affordances_(affordance) {}

  Status TeachAffordance(const PointCloud& view, const Vector3d& up,
                         const std::string& affordance) override {
    ASSIGN_OR_RETURN(
        perception::GoodDescriptor good,
        perception::ComputeTableGood(view, up, grasp_params_.good));
    return affordances_.Teach(next_id_++, affordance, good.histogram);
  }

  Status TeachGrasp(const PointCloud& view, const Vector3d& up,
                    const Pose& X_WG, const std::string& affordance) override {
    ASSIGN_OR_RETURN(
        models::GraspTemplate t,
        models::MakeGraspTemplate(view, up, X_WG, affordance, grasp_params_));
    return grasps_.Add(next_id_++, std::move(t));
  }

  StatusOr<GraspAnswer> Grasp(const PointCloud& view, const Vector3d& up,
                              GraspMethod method,
                              const models::Workspace& workspace) override {
    GraspAnswer answer;
    models::GraspParams p = grasp_params_;
    std::string affordance;
    switch (method) {
      case GraspMethod::kEngram: {
        p.selection = models::GraspSelection::kByAffordance;
        affordance = models::kUnknownAffordance;
        if (affordances_.size() > 0) {
          ASSIGN_OR_RETURN(
              perception::GoodDescriptor good,
              perception::ComputeTableGood(view, up, grasp_params_.good));
          ASSIGN_OR_RETURN(models::AffordanceAnswer recognised,
                           affordances_.Recognize(good.histogram));
          affordance = recognised.affordance;
          answer.affordance_distance = recognised.distance;
          answer.nearest_affordance = recognised.nearest_affordance;
        }
        break;
      }
      case GraspMethod::kNoAffordance:
        p.selection = models::GraspSelection::kAllTemplates;
        break;
      case GraspMethod::kShafii2016:
        p.selection = models::GraspSelection::kMostSimilarView;
        break;
    }
    ASSIGN_OR_RETURN(answer.plan,
                     grasps_.Plan(view, up, affordance, workspace, p));
    answer.affordance =
        method == GraspMethod::kEngram ? affordance : answer.plan.affordance;
    return answer;
  }

 private:
  models::GraspParams grasp_params_;
  models::AffordanceMemory affordances_;
  models::GraspMemory grasps_;
  int64_t next_id_ = 1;
};

// What the protocol keeps of each object between phases. Its simulator is
// rebuilt per phase (0.1 s) rather than kept: 40 live MuJoCo states would
// hold most of a gigabyte.
struct ObjectState {
  const BenchObject* object = nullptr;
  std::unique_ptr<GraspSimulator> sim;
  std::vector<StablePose> stable;
  std::vector<std::pair<std::string, Pose>> scenes;
  std::vector<Pose> settled;
  std::vector<PointCloud> views;
};

std::string Percent(int ok, int all) {
  char text[32];
  std::snprintf(text, sizeof(text), "%d/%d", ok, all);
  return text;
}

}  // namespace

models::GraspParams CameraFrameGraspParams() {
  models::GraspParams params;
  params.viewpoint = Vector3d::Zero();
  return params;
}

std::string_view GraspMethodName(GraspMethod method) {
  switch (method) {
    case GraspMethod::kNoAffordance:
      return "no_affordance";
    case GraspMethod::kShafii2016:
      return "shafii2016";
    case GraspMethod::kEngram:
      return "engram";
  }
  return "?";
}

StatusOr<GraspMethod> ParseGraspMethod(std::string_view name) {
  for (GraspMethod m : {GraspMethod::kNoAffordance, GraspMethod::kShafii2016,
                        GraspMethod::kEngram}) {
    if (name == GraspMethodName(m)) return m;
  }
  return InvalidArgumentError(
      "method must be no_affordance, shafii2016 or engram, not '" +
      std::string(name) + "'");
}

std::unique_ptr<EngramBackend> MakeInProcessBackend(
    const models::GraspParams& grasp,
    const models::AffordanceParams& affordance) {
  return std::make_unique<InProcessBackend>(grasp, affordance);
}

std::string AffordanceLabel(int object, const std::string& pose) {
  char text[16];
  std::snprintf(text, sizeof(text), "aff%02d_", object);
  return text + pose;
}

Status ValidateParams(const BenchmarkParams& p) {
  if (p.trials_per_object < 1 || p.trials_per_object > 100) {
    return InvalidArgumentError("trials_per_object must be 1..100");
  }
  if (p.rounds < 1 || p.rounds > 2) {
    return InvalidArgumentError("rounds must be 1 or 2");
  }
  if (p.methods.empty()) return InvalidArgumentError("methods is empty");
  if (!(p.position_jitter >= 0.0) || p.position_jitter > 0.2) {
    return InvalidArgumentError("position_jitter must be in [0, 0.2] m");
  }
  if (!(p.view_voxel >= 0.0) || p.view_voxel > 0.05) {
    return InvalidArgumentError("view_voxel must be in [0, 0.05] m");
  }
  if (!p.camera_eye.allFinite() || !p.camera_target.allFinite() ||
      (p.camera_eye - p.camera_target).norm() < 0.1) {
    return InvalidArgumentError(
        "camera_eye and camera_target must be finite and 0.1 m apart");
  }
  if (p.demonstration.max_attempts < 1) {
    return InvalidArgumentError("demonstration.max_attempts must be >= 1");
  }
  RETURN_IF_ERROR(models::ValidateParams(p.grasp));
  return ValidateParams(p.scene.gripper);
}

std::vector<std::pair<std::string, Pose>> TrialScenes(
    const std::vector<StablePose>& stable, int count, double jitter,
    uint64_t seed) {
  KS_CHECK(!stable.empty());
  Rng rng(seed);
  std::vector<std::pair<std::string, Pose>> scenes;
  for (int t = 0; t < count; ++t) {
    const StablePose& s = stable[static_cast<size_t>(t) % stable.size()];
    const double yaw = rng.Uniform(-kPi, kPi);
    const Vector3d offset(rng.Uniform(-jitter, jitter),
                          rng.Uniform(-jitter, jitter), 0.0);
    scenes.emplace_back(s.name, Yawed(s.X_WO, yaw, offset));
  }
  return scenes;
}

StatusOr<BenchmarkResult> RunGraspBenchmark(
    const std::vector<BenchObject>& objects, const BenchmarkParams& params,
    EngramBackend& backend,
    const std::function<void(const std::string&)>& progress) {
  RETURN_IF_ERROR(ValidateParams(params));
  const auto wall_start = std::chrono::steady_clock::now();
  std::map<int, size_t> index_of;
  for (size_t i = 0; i < objects.size(); ++i) {
    if (!index_of.emplace(objects[i].number, i).second) {
      return InvalidArgumentError("object number " +
                                  std::to_string(objects[i].number) +
                                  " appears twice");
    }
  }
  std::vector<std::vector<int>> taught_per_round = {params.round_one_taught,
                                                    params.round_two_taught};
  for (int r = 0; r < params.rounds; ++r) {
    for (int n : taught_per_round[static_cast<size_t>(r)]) {
      if (index_of.count(n) == 0) {
        return InvalidArgumentError("taught object " + std::to_string(n) +
                                    " is not among the objects");
      }
    }
  }
  auto say = [&](const std::string& line) {
    if (progress) progress(line);
  };
  const Isometry3d X_WC =
      datagen::LookAt(params.camera_eye, params.camera_target);
  // engram is sent what the robot's camera sees, in the camera's frame C
  // (so the normals of the grasp memory point at the sensor, the origin),
  // and its poses are brought back into the world frame W.
  const Isometry3d X_CW = X_WC.inverse();
  const Vector3d up = X_CW.linear() * Vector3d::UnitZ();
  models::Workspace workspace;
  workspace.base_position = X_CW * params.motion.arm_base_W;
  workspace.max_reach = params.motion.arm_reach;
  auto to_camera = [&](const PointCloud& view_W) {
    PointCloud view_C = view_W;
    for (Eigen::Vector3d& p : view_C.points) p = X_CW * p;
    return view_C;
  };
  auto pose_in_world = [&](const Pose& X_CG) {
    return Pose::FromIsometry(X_WC * X_CG.ToIsometry());
  };
  auto pose_in_camera = [&](const Pose& X_WG) {
    return Pose::FromIsometry(X_CW * X_WG.ToIsometry());
  };

  BenchmarkResult result;
  using Clock = std::chrono::steady_clock;
  auto seconds_since = [](Clock::time_point t) {
    return std::chrono::duration<double>(Clock::now() - t).count();
  };
  auto render = [&](ObjectState& s, uint64_t seed) -> StatusOr<PointCloud> {
    Rng rng(seed);
    ASSIGN_OR_RETURN(PointCloud view,
                     s.sim->RenderView(params.camera, X_WC, rng));
    if (params.view_voxel > 0.0) {
      view = perception::VoxelDownsample(view, params.view_voxel);
    }
    return view;
  };

  // Every object: its simulator, stable poses, trial scenes and views.
  const auto prepare_start = Clock::now();
  std::vector<ObjectState> states(objects.size());
  for (size_t i = 0; i < objects.size(); ++i) {
    ObjectState& s = states[i];
    s.object = &objects[i];
    const uint64_t number = static_cast<uint64_t>(objects[i].number);
    ASSIGN_OR_RETURN(s.sim, GraspSimulator::Create(objects[i], params.scene));
    ASSIGN_OR_RETURN(s.stable, s.sim->FindStablePoses());
    s.scenes =
        TrialScenes(s.stable, params.trials_per_object, params.position_jitter,
                    StreamSeed(params.seed, kScenes, number, 0));
    for (size_t t = 0; t < s.scenes.size(); ++t) {
      ASSIGN_OR_RETURN(Pose settled, s.sim->PlaceObject(s.scenes[t].second));
      s.settled.push_back(settled);
      ASSIGN_OR_RETURN(PointCloud view,
                       render(s, StreamSeed(params.seed, kViews, number, t)));
      if (params.record_frames) {
        result.views.push_back({objects[i].number, static_cast<int>(t), view});
      }
      s.views.push_back(std::move(view));
    }
    s.sim.reset();
  }

  result.prepare_seconds = seconds_since(prepare_start);
  GraspMotion motion = params.motion;
  motion.record = params.record_frames;
  for (int round = 1; round <= params.rounds; ++round) {
    // Teaching: every stable pose of the objects taught in this round.
    const auto teach_start = Clock::now();
    for (int n : taught_per_round[static_cast<size_t>(round - 1)]) {
      ObjectState& s = states[index_of.at(n)];
      ASSIGN_OR_RETURN(s.sim, GraspSimulator::Create(*s.object, params.scene));
      for (size_t k = 0; k < s.stable.size(); ++k) {
        TeachRecord record;
        record.round = round;
        record.object = n;
        record.object_name = s.object->name;
        record.pose = s.stable[k].name;
        record.affordance = AffordanceLabel(n, s.stable[k].name);
        Rng scene_rng(
            StreamSeed(params.seed, kTeachScene, static_cast<uint64_t>(n), k));
        const Pose teach_pose = Yawed(
            s.stable[k].X_WO, scene_rng.Uniform(-kPi, kPi), Vector3d::Zero());
        RETURN_IF_ERROR(s.sim->PlaceObject(teach_pose).status());
        ASSIGN_OR_RETURN(PointCloud view,
                         render(s, StreamSeed(params.seed, kTeachView,
                                              static_cast<uint64_t>(n), k)));
        record.view_points = view.size();
        const PointCloud view_C = to_camera(view);
        RETURN_IF_ERROR(backend.TeachAffordance(view_C, up, record.affordance));
        auto accept = [&](const Pose& X_WG) {
          return models::MakeGraspTemplate(view_C, up, pose_in_camera(X_WG),
                                           record.affordance, params.grasp)
              .ok();
        };
        auto demo =
            FindDemonstration(*s.sim, view, params.demonstration, accept);
        if (demo.ok()) {
          RETURN_IF_ERROR(backend.TeachGrasp(
              view_C, up, pose_in_camera(demo->grasp.X_WG), record.affordance));
          record.taught = true;
          record.grasp = demo->grasp;
          record.attempts = demo->attempts;
          record.detail = demo->execution.detail;
        } else {
          record.detail = demo.status().message();
        }
        say("round " + std::to_string(round) + " taught " + record.affordance +
            ": " +
            (record.taught ? record.grasp.kind + " grasp after " +
                                 std::to_string(record.attempts) + " tries"
                           : record.detail));
        result.teaching.push_back(std::move(record));
      }
      s.sim.reset();
    }

    result.teach_seconds += seconds_since(teach_start);

    // Trials.
    for (ObjectState& s : states) {
      ASSIGN_OR_RETURN(s.sim, GraspSimulator::Create(*s.object, params.scene));
      std::map<GraspMethod, int> successes;
      for (size_t t = 0; t < s.scenes.size(); ++t) {
        RETURN_IF_ERROR(s.sim->PlaceObject(s.scenes[t].second).status());
        const PointCloud& view = s.views[t];
        for (GraspMethod method : params.methods) {
          TrialRecord record;
          record.round = round;
          record.method = method;
          record.object = s.object->number;
          record.object_name = s.object->name;
          record.source = s.object->source;
          record.trial = static_cast<int>(t);
          record.pose = s.scenes[t].first;
          record.X_WO = s.settled[t];
          record.view_points = view.size();
          const auto plan_start = Clock::now();
          ASSIGN_OR_RETURN(
              GraspAnswer answer,
              backend.Grasp(to_camera(view), up, method, workspace));
          for (models::GraspCandidate* c : AllCandidates(answer.plan)) {
            c->X_WG = pose_in_world(c->X_WG);
            c->key_point_W = X_WC * c->key_point_W;
          }
          result.plan_seconds += seconds_since(plan_start);
          const auto execute_start = Clock::now();
          record.affordance = answer.affordance;
          record.affordance_distance = answer.affordance_distance;
          record.nearest_affordance = answer.nearest_affordance;
          if (!answer.plan.found) {
            record.detail = answer.plan.reason;
            if (answer.affordance == models::kUnknownAffordance) {
              record.outcome = GraspOutcome::kUnknownAffordance;
            } else if (answer.plan.unreachable > 0 ||
                       answer.plan.below_table > 0) {
              record.outcome = GraspOutcome::kUnreachable;
            } else {
              record.outcome = GraspOutcome::kNoTemplate;
            }
          } else {
            std::vector<models::GraspCandidate> candidates = {answer.plan.best};
            if (params.use_alternatives) {
              candidates.insert(candidates.end(),
                                answer.plan.alternatives.begin(),
                                answer.plan.alternatives.end());
            }
            for (size_t c = 0; c < candidates.size(); ++c) {
              ASSIGN_OR_RETURN(GraspExecution run,
                               s.sim->ExecuteGrasp(candidates[c].X_WG, motion));
              result.simulated_seconds += run.simulated_time;
              record.candidate = static_cast<int>(c);
              record.score = candidates[c].score;
              record.template_id = candidates[c].template_id;
              record.X_WG = candidates[c].X_WG;
              record.outcome = run.outcome;
              record.detail = run.detail;
              record.execution = std::move(run);
              if (record.outcome != GraspOutcome::kUnreachable) break;
            }
          }
          result.execute_seconds += seconds_since(execute_start);
          if (record.outcome == GraspOutcome::kSuccess) ++successes[method];
          result.trials.push_back(std::move(record));
        }
      }
      std::string line = "round " + std::to_string(round) + " object " +
                         std::to_string(s.object->number) + " " +
                         s.object->name + ":";
      for (GraspMethod method : params.methods) {
        line += " " + std::string(GraspMethodName(method)) + " " +
                Percent(successes[method], static_cast<int>(s.scenes.size()));
      }
      say(line);
      s.sim.reset();
    }
  }
  result.wall_seconds = seconds_since(wall_start);
  return result;
}

}  // namespace engram::grasp_bench
