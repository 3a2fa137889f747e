#include "tools/grasp_bench/scene_mjcf.h"

#include <cmath>
#include <cstdio>
#include <iterator>
#include <sstream>

namespace engram::grasp_bench {
namespace {

using Eigen::Quaterniond;
using Eigen::Vector3d;

constexpr double kPi = 3.14159265358979323846;

std::string Num(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.9g", v);
  return buffer;
}

std::string Vec(const Vector3d& v) {
  return Num(v.x()) + " " + Num(v.y()) + " " + Num(v.z());
}

// MuJoCo quaternions are (w, x, y, z).
std::string Quat(const Quaterniond& q) {
  return Num(q.w()) + " " + Num(q.x()) + " " + Num(q.y()) + " " + Num(q.z());
}

}  // namespace

perception::Pose ParkedGripperPose() {
  perception::Pose X_WG;
  X_WG.position = Vector3d(0.0, 0.0, 1.0);
  X_WG.orientation = Quaterniond(Eigen::AngleAxisd(kPi, Vector3d::UnitX()));
  return X_WG;
}

Status ValidateParams(const GripperParams& g) {
  const double positive[] = {
      g.max_opening,  g.finger_force,     g.pad_friction, g.finger_length,
      g.finger_width, g.finger_thickness, g.palm_mass,    g.finger_mass};
  const char* names[] = {"max_opening",   "finger_force", "pad_friction",
                         "finger_length", "finger_width", "finger_thickness",
                         "palm_mass",     "finger_mass"};
  for (size_t i = 0; i < std::size(positive); ++i) {
    if (!(positive[i] > 0.0) || !std::isfinite(positive[i])) {
      return InvalidArgumentError(std::string("gripper.") + names[i] +
                                  " must be positive and finite");
    }
  }
  if (!(g.pad_torsional_friction >= 0.0) ||
      !std::isfinite(g.pad_torsional_friction)) {
    return InvalidArgumentError(
        "gripper.pad_torsional_friction must be >= 0 and finite");
  }
  if (!(g.tcp_to_tip >= 0.0) || g.tcp_to_tip >= g.finger_length) {
    return InvalidArgumentError(
        "gripper.tcp_to_tip must be in [0, finger_length)");
  }
  if (!g.palm_half_extents.allFinite() ||
      !(g.palm_half_extents.array() > 0.0).all() ||
      g.palm_half_extents.y() < 0.5 * g.max_opening + g.finger_thickness) {
    return InvalidArgumentError(
        "gripper.palm_half_extents must be positive, y at least half the "
        "opening plus a finger");
  }
  return OkStatus();
}

Status ValidateSceneParams(const SceneParams& params) {
  RETURN_IF_ERROR(ValidateParams(params.gripper));
  if (!(params.timestep > 0.0) || params.timestep > 0.01) {
    return InvalidArgumentError("scene.timestep must be in (0, 0.01]");
  }
  if (params.noslip_iterations < 0 || params.noslip_iterations > 100) {
    return InvalidArgumentError("scene.noslip_iterations must be 0..100");
  }
  if (!(params.contact_timeconst >= 2.0 * params.timestep) ||
      !std::isfinite(params.contact_timeconst)) {
    return InvalidArgumentError(
        "scene.contact_timeconst must be at least twice the time step");
  }
  if (!(params.table_friction > 0.0) || !(params.object_friction > 0.0)) {
    return InvalidArgumentError(
        "scene.table_friction and object_friction must be positive");
  }
  return OkStatus();
}

StatusOr<std::string> SceneMjcf(const BenchObject& object,
                                const SceneParams& params) {
  RETURN_IF_ERROR(ValidateObject(object));
  RETURN_IF_ERROR(ValidateSceneParams(params));
  const GripperParams& g = params.gripper;
  std::ostringstream x;
  x << "<mujoco model=\"engram_grasp_bench\">\n"
    << "  <compiler angle=\"radian\"/>\n"
    // Elliptic cones with a high impratio and a few no-slip iterations are
    // MuJoCo's recommended setting for grasping: friction then holds
    // without the creep of soft contacts.
    << "  <option timestep=\"" << Num(params.timestep)
    << "\" cone=\"elliptic\" impratio=\"10\" noslip_iterations=\""
    << params.noslip_iterations
    << "\"/>\n"
    // Sizes: over all 40 objects and every grasp of the benchmark the peak
    // use was 58 contacts, 198 constraint rows and 5544 stack fields. Left
    // to MuJoCo, the stack is sized from njmax (2000 rows gave 160 MB per
    // state, and a second to allocate).
    << "  <size nconmax=\"200\" njmax=\"800\" nstack=\"300000\"/>\n"
    << "  <default>\n    <geom solref=\"" << Num(params.contact_timeconst)
    << " 1\" solimp=\"0.95 0.99 0.001\"/>\n  </default>\n"
    << "  <asset>\n";
  for (size_t i = 0; i < object.parts.size(); ++i) {
    const CollisionPart& p = object.parts[i];
    if (p.shape != PartShape::kConvexHull) continue;
    x << "    <mesh name=\"hull" << i << "\" vertex=\"";
    for (const Vector3d& v : p.hull_vertices_O) x << Vec(v) << " ";
    x << "\"/>\n";
  }
  x << "  </asset>\n  <worldbody>\n"
    << "    <light pos=\"0 0 2\" dir=\"0 0 -1\"/>\n"
    // The table top is a plane: MuJoCo has dedicated plane colliders with
    // several contact points per primitive, where a box table gives lying
    // cylinders one contact point and they rock and roll away.
    << "    <geom name=\"table\" type=\"plane\" size=\"0.8 0.8 0.01\" "
       "pos=\"0 0 0\" group=\""
    << kTableGroup << "\" condim=\"6\" friction=\""
    << Num(params.table_friction) << " 0.005 " << Num(params.rolling_friction)
    << "\" rgba=\"0.6 0.5 0.4 1\"/>\n";
  x << "    <body name=\"object\" pos=\"0 0 0.3\">\n"
    << "      <freejoint name=\"object_free\"/>\n";
  for (size_t i = 0; i < object.parts.size(); ++i) {
    const CollisionPart& p = object.parts[i];
    x << "      <geom group=\"" << kObjectGroup << "\" friction=\""
      << Num(params.object_friction)
      << " 0.005 0.0001\" rgba=\"0.2 0.5 0.8 1\" ";
    if (p.shape == PartShape::kConvexHull) {
      x << "type=\"mesh\" mesh=\"hull" << i << "\"";
    } else {
      const char* type = "box";
      std::string size = Vec(p.size);
      switch (p.shape) {
        case PartShape::kBox:
          type = "box";
          break;
        case PartShape::kCylinder:
          type = "cylinder";
          size = Num(p.size.x()) + " " + Num(p.size.y());
          break;
        case PartShape::kCapsule:
          type = "capsule";
          size = Num(p.size.x()) + " " + Num(p.size.y());
          break;
        case PartShape::kSphere:
          type = "sphere";
          size = Num(p.size.x());
          break;
        case PartShape::kEllipsoid:
          type = "ellipsoid";
          break;
        case PartShape::kConvexHull:
          break;
      }
      x << "type=\"" << type << "\" size=\"" << size << "\" pos=\""
        << Vec(p.X_OP.translation()) << "\" quat=\""
        << Quat(Quaterniond(p.X_OP.linear()).normalized()) << "\"";
    }
    x << "/>\n";
  }
  x << "    </body>\n";

  // The gripper: its body frame is G (origin at the tool centre point).
  const double half_open = 0.5 * g.max_opening;
  const double finger_centre_z = g.tcp_to_tip - 0.5 * g.finger_length;
  const double palm_centre_z =
      g.tcp_to_tip - g.finger_length - g.palm_half_extents.z();
  const std::string pad_friction =
      Num(g.pad_friction) + " " + Num(g.pad_torsional_friction) + " 0.0001";
  const perception::Pose parked = ParkedGripperPose();
  const std::string parked_pos = Vec(parked.position);
  const std::string parked_quat = Quat(parked.orientation);
  x << "    <body name=\"target\" mocap=\"true\" pos=\"" << parked_pos
    << "\" quat=\"" << parked_quat << "\"/>\n"
    << "    <body name=\"gripper\" pos=\"" << parked_pos << "\" quat=\""
    << parked_quat << "\">\n"
    << "      <freejoint name=\"gripper_free\"/>\n"
    << "      <geom name=\"palm\" type=\"box\" group=\"" << kGripperGroup
    << "\" size=\"" << Vec(g.palm_half_extents) << "\" pos=\"0 0 "
    << Num(palm_centre_z) << "\" mass=\"" << Num(g.palm_mass)
    << "\" rgba=\"0.3 0.3 0.3 1\"/>\n";
  for (int side = 0; side < 2; ++side) {
    const double s = side == 0 ? 1.0 : -1.0;
    const char* name = side == 0 ? "left" : "right";
    x << "      <body name=\"finger_" << name << "\">\n"
      << "        <joint name=\"finger_" << name
      << "\" type=\"slide\" axis=\"0 " << Num(-s)
      << " 0\" limited=\"true\" range=\"0 " << Num(half_open)
      << "\" damping=\"100\" armature=\"0.01\"/>\n"
      << "        <geom name=\"pad_" << name << "\" type=\"box\" group=\""
      << kGripperGroup << "\" size=\""
      << Vec(Vector3d(0.5 * g.finger_width, 0.5 * g.finger_thickness,
                      0.5 * g.finger_length))
      << "\" pos=\"0 " << Num(s * (half_open + 0.5 * g.finger_thickness)) << " "
      << Num(finger_centre_z) << "\" mass=\"" << Num(g.finger_mass)
      << "\" condim=\"4\" friction=\"" << pad_friction
      << "\" rgba=\"0.1 0.1 0.1 1\"/>\n"
      << "      </body>\n";
  }
  x << "    </body>\n  </worldbody>\n"
    << "  <contact>\n"
    << "    <exclude body1=\"finger_left\" body2=\"finger_right\"/>\n"
    << "  </contact>\n"
    << "  <equality>\n"
    << "    <weld body1=\"target\" body2=\"gripper\" solref=\"0.01 1\"/>\n"
    << "  </equality>\n"
    << "  <actuator>\n";
  for (const char* name : {"left", "right"}) {
    x << "    <position name=\"finger_" << name << "\" joint=\"finger_" << name
      << "\" kp=\"10000\" ctrllimited=\"true\" ctrlrange=\"0 " << Num(half_open)
      << "\" forcelimited=\"true\" forcerange=\"" << Num(-g.finger_force) << " "
      << Num(g.finger_force) << "\"/>\n";
  }
  x << "  </actuator>\n</mujoco>\n";
  return x.str();
}

}  // namespace engram::grasp_bench
