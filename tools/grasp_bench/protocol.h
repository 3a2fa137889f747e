// The paper's pick-and-place protocol over the simulator.
//
// Kasaei et al. (ICRA 2019, section IV-B; docs/design.md section 9)
// teach the affordance and a grasp of objects 1 to 6, try each of 40
// objects four times, then teach objects 7 and 8 and try again, comparing
// three ways of choosing the grasp template:
//   no_affordance  the most similar template over all templates;
//   shafii2016     the templates of the most similar stored view (Shafii et
//                  al. 2016);
//   engram         affordance first (instance-based, Unknown above a
//                  threshold), then the templates of that affordance.
// Here each taught object is shown in each of its stable poses (the paper's
// affordance labels are the objects' numbers; a pose is part of the label,
// "aff02_lying", since each stable pose may afford a different grasp), its
// grasp found by a demonstration search in the simulator. Each trial puts
// the object in one of its stable poses at a seeded position and yaw, the
// depth camera renders the partial view, engram is asked for a grasp, and
// the simulator executes it. Every method sees the same trial scenes.
//
// engram is reached through EngramBackend: in process (the models called
// directly, as the server would) or, when a server exists, over HTTP.
//
// Deterministic: the same objects and params give the same records. Not
// thread-safe (one benchmark per thread).
#ifndef ENGRAM_TOOLS_GRASP_BENCH_PROTOCOL_H_
#define ENGRAM_TOOLS_GRASP_BENCH_PROTOCOL_H_

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "common/status.h"
#include "models/affordance_memory.h"
#include "models/grasp_memory.h"
#include "perception/point_cloud.h"
#include "perception/pose.h"
#include "tools/datagen/depth_camera.h"
#include "tools/grasp_bench/bench_object.h"
#include "tools/grasp_bench/demonstration.h"
#include "tools/grasp_bench/grasp_sim.h"

namespace engram::grasp_bench {

enum class GraspMethod { kNoAffordance, kShafii2016, kEngram };

/// "no_affordance", "shafii2016", "engram".
std::string_view GraspMethodName(GraspMethod method);
StatusOr<GraspMethod> ParseGraspMethod(std::string_view name);

/// What engram answered to a grasp request.
struct GraspAnswer {
  /// The recognised affordance (engram's method; for the others the
  /// template's affordance the plan used), or "Unknown".
  std::string affordance;
  /// Euclidean distance of the nearest stored view and its affordance,
  /// also when the answer is Unknown (engram's method; the nearest's label
  /// is empty over HTTP, whose answer does not carry it).
  double affordance_distance = 0.0;
  std::string nearest_affordance;
  models::GraspPlan plan;
};

/// The robot's side of engram: teach and grasp. Implementations keep the
/// knowledge taught so far.
class EngramBackend {
 public:
  virtual ~EngramBackend() = default;
  /// teach-affordance: `view` (points in W, `up` the table normal) affords
  /// `affordance`.
  virtual Status TeachAffordance(const perception::PointCloud& view,
                                 const Eigen::Vector3d& up,
                                 const std::string& affordance) = 0;
  /// teach-grasp: X_WG grasps the object of `view`.
  virtual Status TeachGrasp(const perception::PointCloud& view,
                            const Eigen::Vector3d& up,
                            const perception::Pose& X_WG,
                            const std::string& affordance) = 0;
  /// grasp: the end-effector pose for the object of `view`.
  virtual StatusOr<GraspAnswer> Grasp(const perception::PointCloud& view,
                                      const Eigen::Vector3d& up,
                                      GraspMethod method,
                                      const models::Workspace& workspace) = 0;
};

/// The grasp memory's defaults with the viewpoint at the origin: the views
/// the protocol sends are in the camera's frame.
models::GraspParams CameraFrameGraspParams();

/// engram in process: an AffordanceMemory and a GraspMemory, fed exactly as
/// the server feeds them (table-frame GOOD of the view for affordances,
/// MakeGraspTemplate for grasps).
std::unique_ptr<EngramBackend> MakeInProcessBackend(
    const models::GraspParams& grasp = CameraFrameGraspParams(),
    const models::AffordanceParams& affordance = {});

struct BenchmarkParams {
  uint64_t seed = 1;
  int trials_per_object = 4;
  /// Taught before round 1, and added before round 2.
  std::vector<int> round_one_taught = {1, 2, 3, 4, 5, 6};
  std::vector<int> round_two_taught = {7, 8};
  /// 1 or 2.
  int rounds = 2;
  std::vector<GraspMethod> methods = {GraspMethod::kNoAffordance,
                                      GraspMethod::kShafii2016,
                                      GraspMethod::kEngram};
  /// Trial scenes: the object at a stable pose (trial t uses pose
  /// t mod count), yaw uniform, position uniform in a square of this half
  /// side around the table centre, metres.
  double position_jitter = 0.04;
  SceneParams scene;
  /// The robot's head camera: datagen's Kinect model, looking from `eye` at
  /// `target`.
  datagen::DepthCameraParams camera;
  Eigen::Vector3d camera_eye{-0.5, -0.1, 0.55};
  Eigen::Vector3d camera_target{0.0, 0.0, 0.04};
  GraspMotion motion;
  DemonstrationParams demonstration;
  /// The grasp memory's parameters: a demonstration is kept only if
  /// MakeGraspTemplate accepts it with these (as teach-grasp would). The
  /// in-process backend is made with these and `affordance`.
  /// The protocol sends engram the views in the camera's frame, so the
  /// default viewpoint of the normals is the origin.
  models::GraspParams grasp = CameraFrameGraspParams();
  models::AffordanceParams affordance;
  /// When the arm cannot reach the best grasp (from under the table, or the
  /// pre-grasp pose in collision), try the plan's alternatives in order:
  /// the paper's "most similar template that is reachable".
  bool use_alternatives = true;
  /// Voxel size of the view sent to engram, metres; 0 sends it as rendered.
  double view_voxel = 0.0;
  /// Record key frames of every execution and keep the trial views (for
  /// pictures).
  bool record_frames = false;
};

/// OK, or InvalidArgument naming the field.
Status ValidateParams(const BenchmarkParams& params);

struct TeachRecord {
  int round = 1;
  int object = 0;
  std::string object_name;
  std::string pose;
  std::string affordance;
  bool taught = false;
  /// The demonstration search's result or error.
  std::string detail;
  CandidateGrasp grasp;
  int attempts = 0;
  size_t view_points = 0;
};

struct TrialRecord {
  int round = 1;
  GraspMethod method = GraspMethod::kEngram;
  int object = 0;
  std::string object_name;
  std::string source;
  int trial = 0;
  std::string pose;
  perception::Pose X_WO;
  size_t view_points = 0;
  GraspOutcome outcome = GraspOutcome::kMissed;
  std::string detail;
  std::string affordance;
  double affordance_distance = 0.0;
  std::string nearest_affordance;
  /// The executed plan candidate: 0 the best, k the k-th alternative, -1
  /// none.
  int candidate = -1;
  double score = 0.0;
  int64_t template_id = -1;
  perception::Pose X_WG;
  GraspExecution execution;
};

/// The partial view of one trial scene (kept when record_frames is set).
struct TrialView {
  int object = 0;
  int trial = 0;
  perception::PointCloud view;
};

struct BenchmarkResult {
  std::vector<TeachRecord> teaching;
  std::vector<TrialRecord> trials;
  std::vector<TrialView> views;
  double wall_seconds = 0.0;
  /// Wall seconds spent building the scenes (models, stable poses, trial
  /// views), teaching (demonstration searches included), in engram's grasp
  /// answers, and executing the trials' grasps.
  double prepare_seconds = 0.0;
  double teach_seconds = 0.0;
  double plan_seconds = 0.0;
  double execute_seconds = 0.0;
  /// Simulated seconds of the trials' executions (demonstrations excluded).
  double simulated_seconds = 0.0;
};

/// Runs the protocol on `objects` (numbers must be unique; the taught
/// numbers must be among them) with engram behind `backend`. `progress`
/// (optional) receives one line per object and round. InvalidArgument for
/// bad params or objects; errors of the simulator or the backend are
/// returned (a failed grasp is a record, not an error).
StatusOr<BenchmarkResult> RunGraspBenchmark(
    const std::vector<BenchObject>& objects, const BenchmarkParams& params,
    EngramBackend& backend,
    const std::function<void(const std::string&)>& progress = nullptr);

/// The trial scenes of `object`: `count` poses X_WO (stable pose, yaw,
/// position), deterministic for the seed. `stable` must not be empty.
std::vector<std::pair<std::string, perception::Pose>> TrialScenes(
    const std::vector<StablePose>& stable, int count, double jitter,
    uint64_t seed);

/// The affordance label the benchmark teaches for `object` in `pose`
/// ("aff02_lying").
std::string AffordanceLabel(int object, const std::string& pose);

}  // namespace engram::grasp_bench

#endif  // ENGRAM_TOOLS_GRASP_BENCH_PROTOCOL_H_
