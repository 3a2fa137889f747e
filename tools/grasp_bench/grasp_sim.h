// GraspSimulator: one object on a table and a parallel-jaw gripper, in
// MuJoCo, with a ray-cast depth camera and a scripted pick-and-place.
//
// The grasp benchmark (docs/grasp_bench.md) measures engram's grasps in
// physics: the gripper moves to the pose engram returns, closes, lifts, carries
// the object sideways and holds it; the grasp succeeds when the object is still
// between the fingers at the end. This class owns the MuJoCo model (built
// as MJCF in code: a table, the object's convex parts, the gripper) and two
// states: the scene (the object settled at rest, the gripper parked far
// above) and a working copy that every grasp starts from the scene, so the
// same grasp on the same scene always gives the same outcome.
//
// The gripper is a Robotiq-2F-85-like jaw: a palm and two fingers on
// prismatic joints, 8.5 cm opening, a force-limited position actuator per
// finger (20 N) and rubber pads (friction 1.0, with torsional friction since
// pads have area). The palm is a free body welded (a soft MuJoCo weld
// constraint, as a compliant arm) to a kinematic mocap target that the
// controller moves, so the table and the object push back on it.
//
// Frame G, the end effector, is the one engram's grasp memory uses: origin
// at the tool centre point between the pads, z_G the approach axis (from
// palm to fingertips), y_G the closing axis, x_G = y_G x z_G. The world W has
// z up with the table top at z = 0.
//
// Not thread-safe: one simulator per thread (MuJoCo itself is reentrant, the
// states here are not shared).
#ifndef ENGRAM_TOOLS_GRASP_BENCH_GRASP_SIM_H_
#define ENGRAM_TOOLS_GRASP_BENCH_GRASP_SIM_H_

#include <Eigen/Core>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "common/random.h"
#include "common/status.h"
#include "perception/point_cloud.h"
#include "perception/pose.h"
#include "tools/datagen/depth_camera.h"
#include "tools/grasp_bench/bench_object.h"

namespace engram::grasp_bench {

struct GripperParams {
  /// Distance between the pads when open, metres (Robotiq 2F-85: 0.085).
  double max_opening = 0.085;
  /// Force limit of each finger's actuator, newtons (2F-85: 20 to 235).
  double finger_force = 20.0;
  /// Sliding and torsional (metres) friction of the rubber pads.
  double pad_friction = 1.0;
  double pad_torsional_friction = 0.01;
  /// Finger box: length along z_G, width along x_G, thickness along y_G.
  double finger_length = 0.055;
  double finger_width = 0.022;
  double finger_thickness = 0.01;
  /// From the tool centre point to the fingertips, along z_G, metres.
  double tcp_to_tip = 0.015;
  /// Palm box half extents (x_G, y_G, z_G), metres; it sits behind the
  /// fingers.
  Eigen::Vector3d palm_half_extents{0.03, 0.058, 0.02};
  double palm_mass = 0.4;
  double finger_mass = 0.05;
};

/// OK, or InvalidArgument naming the field.
Status ValidateParams(const GripperParams& params);

struct SceneParams {
  /// MuJoCo time step, seconds.
  double timestep = 0.002;
  double table_friction = 0.5;
  double object_friction = 0.7;
  /// Rolling friction between table and object, metres (MuJoCo condim 6):
  /// without it a lying can never stops rolling.
  double rolling_friction = 0.001;
  /// MuJoCo solref time constant of every contact, seconds (at least twice
  /// the time step). MuJoCo's default, 0.02, lets 20 N pads sink 5 mm into
  /// an object; 0.004 keeps it under a millimetre.
  double contact_timeconst = 0.004;
  /// MuJoCo's no-slip solver passes (0 turns it off).
  int noslip_iterations = 3;
  GripperParams gripper;
};

/// The scripted pick-and-place and what counts as which failure.
struct GraspMotion {
  /// The gripper starts this far back along its approach axis, metres.
  double pregrasp_distance = 0.10;
  double approach_time = 0.8;
  double close_time = 0.8;
  double lift_height = 0.10;
  double lift_time = 1.0;
  /// The sideways carry, in W.
  Eigen::Vector3d carry_W{0.0, 0.30, 0.0};
  double carry_time = 1.5;
  double hold_time = 1.0;
  /// A normal force between the gripper and the table above this, newtons,
  /// is a collision (a real arm's collision detection would stop).
  double table_force_limit = 25.0;
  /// The gripper farther than this from its commanded position at the end of
  /// the approach was blocked: a collision, metres.
  double blocked_distance = 0.015;
  /// Approach axes pointing upwards by more than this angle above horizontal
  /// would come from under the table: unreachable, radians.
  double max_upward_approach = 0.35;
  /// The arm's reach: the tool centre point must lie within `arm_reach` of
  /// `arm_base_W` (a Kinova Jaco reaches 0.9 m).
  Eigen::Vector3d arm_base_W{-0.45, 0.0, 0.0};
  double arm_reach = 0.9;
  /// Success: the object's centre of mass rose by at least this, metres,
  /// and it touches both pads at the end.
  double min_rise = 0.05;
  /// Keep key frames (for pictures).
  bool record = false;
};

enum class GraspOutcome {
  kSuccess,
  /// No template to plan from (engram said so).
  kNoTemplate,
  /// The affordance was recognised as Unknown.
  kUnknownAffordance,
  /// Out of the arm's reach, from under the table, or the pre-grasp pose is
  /// in collision.
  kUnreachable,
  /// The gripper hit the table (force above the limit) or was blocked on
  /// its way to the grasp pose.
  kCollision,
  /// The fingers closed without holding the object (on air, or pushed it
  /// away).
  kMissed,
  /// Held after closing, lost during the lift, the carry or the hold.
  kSlipped,
};

/// "success", "no_template", "unknown_affordance", "unreachable",
/// "collision", "missed", "slipped".
std::string_view GraspOutcomeName(GraspOutcome outcome);

/// A key frame of a simulated grasp.
struct GraspFrame {
  std::string phase;
  double time = 0.0;
  perception::Pose X_WG;
  perception::Pose X_WO;
  /// Distance between the pads, metres.
  double opening = 0.0;
};

struct GraspExecution {
  GraspOutcome outcome = GraspOutcome::kMissed;
  /// Why, in words ("table force 41.2 N during approach", ...).
  std::string detail;
  /// Both pads touched the object at the end of closing.
  bool held_after_close = false;
  double max_table_force = 0.0;
  /// Rise of the object's centre of mass at the end, metres.
  double object_rise = 0.0;
  /// Distance between the pads at the end, metres.
  double final_opening = 0.0;
  /// Simulated seconds.
  double simulated_time = 0.0;
  /// Filled when GraspMotion::record.
  std::vector<GraspFrame> frames;
};

/// A resting pose of the object on the table, found by dropping it.
struct StablePose {
  /// The seed's name ("upright", "lying").
  std::string name;
  /// X_WO at rest near the table centre.
  perception::Pose X_WO;
};

class GraspSimulator {
 public:
  /// Builds the MuJoCo model of `object` on the table with the gripper
  /// parked 1 m above it. InvalidArgument if the object or the params are
  /// invalid; Internal with MuJoCo's message if the model does not compile.
  static StatusOr<std::unique_ptr<GraspSimulator>> Create(
      const BenchObject& object, const SceneParams& params = {});
  ~GraspSimulator();
  GraspSimulator(const GraspSimulator&) = delete;
  GraspSimulator& operator=(const GraspSimulator&) = delete;

  /// Drops the object in each of its pose seeds at the table centre (lowest
  /// point 1 mm above the table) and lets it settle for up to `max_time`
  /// simulated seconds. Returns the distinct resting poses in seed order:
  /// two are the same when the table normal, seen in O, differs by less than
  /// 15 degrees. Seeds that do not come to rest are skipped;
  /// FailedPrecondition if none does. Leaves the last settled pose as the
  /// scene.
  StatusOr<std::vector<StablePose>> FindStablePoses(double max_time = 3.0);

  /// Puts the object at X_WO, raised or lowered so that its lowest point is
  /// 1 mm above the table, settles it for up to `settle_time` seconds and
  /// keeps the result as the scene. Returns the settled X_WO.
  /// InvalidArgument for a bad pose; FailedPrecondition if the object left
  /// the table or kept moving.
  StatusOr<perception::Pose> PlaceObject(const perception::Pose& X_WO,
                                         double settle_time = 1.0);

  /// The object's pose in the scene.
  perception::Pose ObjectPose() const;

  /// A depth image of the scene from the camera at X_WC, back-projected to
  /// points in W. The rays are MuJoCo's own (mj_ray) against the simulated
  /// geometry; the sensor model is the data generator's (datagen's
  /// DepthCameraParams: depth noise growing with z^2, disparity
  /// quantisation, no return at grazing incidence, judged here from the
  /// neighbouring pixels since mj_ray gives no normal). Only the object's
  /// points are returned (segmented by which geometry each ray hit: the
  /// simulated ground truth) unless `with_table`. The gripper is invisible
  /// to the camera. Deterministic for the rng's state. InvalidArgument for
  /// bad camera parameters or pose.
  StatusOr<perception::PointCloud> RenderView(
      const datagen::DepthCameraParams& camera, const Eigen::Isometry3d& X_WC,
      Rng& rng, bool with_table = false) const;

  /// Runs the pick-and-place of `X_WG` (the grasp pose, frame G as above)
  /// from the scene and reports the outcome; the scene is unchanged.
  /// InvalidArgument for a bad pose or motion.
  StatusOr<GraspExecution> ExecuteGrasp(const perception::Pose& X_WG,
                                        const GraspMotion& motion = {});

  const BenchObject& object() const { return object_; }
  const SceneParams& params() const { return params_; }

 private:
  struct Mujoco;
  GraspSimulator(BenchObject object, SceneParams params,
                 std::unique_ptr<Mujoco> mujoco);

  BenchObject object_;
  SceneParams params_;
  std::unique_ptr<Mujoco> mj_;
};

/// The MJCF text of the scene (for inspection and tests). InvalidArgument as
/// GraspSimulator::Create.
StatusOr<std::string> SceneMjcf(const BenchObject& object,
                                const SceneParams& params = {});

}  // namespace engram::grasp_bench

#endif  // ENGRAM_TOOLS_GRASP_BENCH_GRASP_SIM_H_
