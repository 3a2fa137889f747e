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
// Its parts that need no MuJoCo have their own headers: the scene's MJCF
// text and parameters (scene_mjcf.h), the scripted motion and its reach
// rule (grasp_motion.h), the outcomes and how the end state is classified
// (grasp_outcome.h), and the depth camera's sensor model applied to the
// ray hits (ray_cast_camera.h).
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
#include "tools/grasp_bench/grasp_motion.h"
#include "tools/grasp_bench/grasp_outcome.h"
#include "tools/grasp_bench/scene_mjcf.h"

namespace engram::grasp_bench {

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

}  // namespace engram::grasp_bench

#endif  // ENGRAM_TOOLS_GRASP_BENCH_GRASP_SIM_H_
