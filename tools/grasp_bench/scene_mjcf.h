// The MJCF scene of the grasp benchmark: a table, one object's convex parts
// and a parallel-jaw gripper, written as MuJoCo XML text.
//
// The simulator (grasp_sim.h) compiles this text into its MuJoCo model; it
// is kept apart so that the scene's geometry, materials and solver settings
// can be read and tested without MuJoCo. The gripper's body frame is G, the
// end effector of engram's grasp memory (see grasp_sim.h); geoms carry a
// group that tells the table, the object and the gripper apart.
//
// Pure functions of their arguments: thread-safe.
#ifndef ENGRAM_TOOLS_GRASP_BENCH_SCENE_MJCF_H_
#define ENGRAM_TOOLS_GRASP_BENCH_SCENE_MJCF_H_

#include <Eigen/Core>
#include <string>

#include "common/status.h"
#include "perception/pose.h"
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

/// OK, or InvalidArgument naming the field.
Status ValidateSceneParams(const SceneParams& params);

/// MJCF geom groups: the table, the object, the gripper. The simulated
/// camera sees the first two.
constexpr int kTableGroup = 0;
constexpr int kObjectGroup = 1;
constexpr int kGripperGroup = 2;

/// Where the gripper waits, 1 m above the table centre, approach axis z_G
/// pointing down: X_WG of the gripper body and its mocap target in the MJCF.
perception::Pose ParkedGripperPose();

/// The MJCF text of the scene (for inspection and tests). InvalidArgument
/// (naming the field) if the object or the params are invalid.
StatusOr<std::string> SceneMjcf(const BenchObject& object,
                                const SceneParams& params = {});

}  // namespace engram::grasp_bench

#endif  // ENGRAM_TOOLS_GRASP_BENCH_SCENE_MJCF_H_
