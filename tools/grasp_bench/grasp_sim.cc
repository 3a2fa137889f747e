#include "tools/grasp_bench/grasp_sim.h"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <utility>

#include "tools/grasp_bench/ray_cast_camera.h"

namespace engram::grasp_bench {
namespace {

using Eigen::Isometry3d;
using Eigen::Matrix3d;
using Eigen::Quaterniond;
using Eigen::Vector3d;
using perception::Pose;

constexpr double kPi = 3.14159265358979323846;
// Lowest point of a placed object above the table, metres.
constexpr double kDropClearance = 0.001;

}  // namespace

// ---------------------------------------------------------------------------
// The MuJoCo side.

struct GraspSimulator::Mujoco {
  mjModel* model = nullptr;
  mjData* scene = nullptr;  // the settled scene every grasp starts from
  mjData* work = nullptr;   // scratch state
  int object_body = -1;
  int gripper_body = -1;
  int target_mocap = -1;
  int object_qpos = -1;
  int object_qvel = -1;
  int gripper_qpos = -1;
  int gripper_qvel = -1;
  int finger_qpos[2] = {-1, -1};
  int pad_geom[2] = {-1, -1};
  int table_geom = -1;
  std::vector<int> object_geoms;

  ~Mujoco() {
    if (work) mj_deleteData(work);
    if (scene) mj_deleteData(scene);
    if (model) mj_deleteModel(model);
  }

  bool IsGripperGeom(int geom) const {
    return model->geom_group[geom] == kGripperGroup;
  }
  bool IsObjectGeom(int geom) const {
    return model->geom_bodyid[geom] == object_body;
  }

  Pose BodyPose(const mjData* d, int body) const {
    Pose p;
    p.position = Vector3d(d->xpos[3 * body], d->xpos[3 * body + 1],
                          d->xpos[3 * body + 2]);
    p.orientation = Quaterniond(d->xquat[4 * body], d->xquat[4 * body + 1],
                                d->xquat[4 * body + 2], d->xquat[4 * body + 3])
                        .normalized();
    return p;
  }

  void SetFreeJoint(mjData* d, int qpos, int qvel, const Pose& pose) const {
    for (int k = 0; k < 3; ++k) d->qpos[qpos + k] = pose.position[k];
    d->qpos[qpos + 3] = pose.orientation.w();
    d->qpos[qpos + 4] = pose.orientation.x();
    d->qpos[qpos + 5] = pose.orientation.y();
    d->qpos[qpos + 6] = pose.orientation.z();
    for (int k = 0; k < 6; ++k) d->qvel[qvel + k] = 0.0;
  }

  void SetTarget(mjData* d, const Vector3d& p, const Quaterniond& q) const {
    for (int k = 0; k < 3; ++k) d->mocap_pos[3 * target_mocap + k] = p[k];
    d->mocap_quat[4 * target_mocap] = q.w();
    d->mocap_quat[4 * target_mocap + 1] = q.x();
    d->mocap_quat[4 * target_mocap + 2] = q.y();
    d->mocap_quat[4 * target_mocap + 3] = q.z();
  }

  // Puts the gripper (body and target) at X_WG, open, at rest.
  void PlaceGripper(mjData* d, const Pose& X_WG) const {
    SetFreeJoint(d, gripper_qpos, gripper_qvel, X_WG);
    SetTarget(d, X_WG.position, X_WG.orientation);
    for (int side = 0; side < 2; ++side) {
      d->qpos[finger_qpos[side]] = 0.0;
      d->ctrl[side] = 0.0;
    }
    for (int k = 0; k < model->nv; ++k) {
      if (k < gripper_qvel || k >= gripper_qvel + 6) continue;
      d->qvel[k] = 0.0;
    }
  }

  // The lowest z of the object's geometry in the state d (after
  // kinematics).
  double ObjectLowestZ(const mjData* d) const {
    double lowest = std::numeric_limits<double>::infinity();
    for (int g : object_geoms) {
      const double* xpos = d->geom_xpos + 3 * g;
      Matrix3d R;
      for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) R(r, c) = d->geom_xmat[9 * g + 3 * r + c];
      }
      const double* size = model->geom_size + 3 * g;
      // Extent of the geometry along -z: its support in that direction.
      const Vector3d down_local = R.transpose() * Vector3d(0.0, 0.0, -1.0);
      double support = 0.0;
      switch (model->geom_type[g]) {
        case mjGEOM_SPHERE:
          support = size[0];
          break;
        case mjGEOM_CAPSULE:
          support = size[0] + size[1] * std::abs(down_local.z());
          break;
        case mjGEOM_CYLINDER:
          support = size[1] * std::abs(down_local.z()) +
                    size[0] * std::sqrt(std::max(
                                  0.0, 1.0 - down_local.z() * down_local.z()));
          break;
        case mjGEOM_ELLIPSOID:
          support = Vector3d(size[0] * down_local.x(), size[1] * down_local.y(),
                             size[2] * down_local.z())
                        .norm();
          break;
        case mjGEOM_BOX:
          support = size[0] * std::abs(down_local.x()) +
                    size[1] * std::abs(down_local.y()) +
                    size[2] * std::abs(down_local.z());
          break;
        case mjGEOM_MESH: {
          const int mesh = model->geom_dataid[g];
          const int first = model->mesh_vertadr[mesh];
          const int count = model->mesh_vertnum[mesh];
          support = -std::numeric_limits<double>::infinity();
          for (int v = first; v < first + count; ++v) {
            const Vector3d p(model->mesh_vert[3 * v],
                             model->mesh_vert[3 * v + 1],
                             model->mesh_vert[3 * v + 2]);
            support = std::max(support, p.dot(down_local));
          }
          break;
        }
        default:
          support = model->geom_rbound[g];
          break;
      }
      lowest = std::min(lowest, xpos[2] - support);
    }
    return lowest;
  }

  double ObjectSpeed(const mjData* d, double* angular) const {
    const Vector3d v(d->qvel[object_qvel], d->qvel[object_qvel + 1],
                     d->qvel[object_qvel + 2]);
    const Vector3d w(d->qvel[object_qvel + 3], d->qvel[object_qvel + 4],
                     d->qvel[object_qvel + 5]);
    *angular = w.norm();
    return v.norm();
  }

  Vector3d ObjectCom(const mjData* d) const {
    return Vector3d(d->xipos[3 * object_body], d->xipos[3 * object_body + 1],
                    d->xipos[3 * object_body + 2]);
  }

  // Contacts of interest in the current state.
  struct ContactSummary {
    bool pad_touches_object[2] = {false, false};
    double table_force = 0.0;  // gripper against table, newtons
    bool gripper_touches_object = false;
    double min_gripper_distance = std::numeric_limits<double>::infinity();
  };

  ContactSummary Contacts(const mjData* d) const {
    ContactSummary s;
    for (int i = 0; i < d->ncon; ++i) {
      const mjContact& c = d->contact[i];
      const int g1 = c.geom1;
      const int g2 = c.geom2;
      const bool gripper1 = IsGripperGeom(g1);
      const bool gripper2 = IsGripperGeom(g2);
      if (!gripper1 && !gripper2) continue;
      const int other = gripper1 ? g2 : g1;
      const int mine = gripper1 ? g1 : g2;
      s.min_gripper_distance = std::min(s.min_gripper_distance, c.dist);
      if (IsObjectGeom(other)) {
        s.gripper_touches_object = true;
        for (int side = 0; side < 2; ++side) {
          if (mine == pad_geom[side]) s.pad_touches_object[side] = true;
        }
      } else if (other == table_geom) {
        mjtNum f[6];
        mj_contactForce(model, d, i, f);
        s.table_force += std::abs(f[0]);
      }
    }
    return s;
  }
};

GraspSimulator::GraspSimulator(BenchObject object, SceneParams params,
                               std::unique_ptr<Mujoco> mujoco)
    : object_(std::move(object)),
      params_(std::move(params)),
      mj_(std::move(mujoco)) {}

GraspSimulator::~GraspSimulator() = default;

StatusOr<std::unique_ptr<GraspSimulator>> GraspSimulator::Create(
    const BenchObject& object, const SceneParams& params) {
  ASSIGN_OR_RETURN(const std::string xml, SceneMjcf(object, params));
  // The model is compiled from memory (MuJoCo's virtual file system): no
  // temporary files.
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  const char* kFile = "engram_grasp_bench.xml";
  if (mj_makeEmptyFileVFS(vfs.get(), kFile, static_cast<int>(xml.size())) !=
      0) {
    return InternalError("MuJoCo VFS: cannot make the scene file");
  }
  const int index = mj_findFileVFS(vfs.get(), kFile);
  std::memcpy(vfs->filedata[index], xml.data(), xml.size());
  char error[1024] = "";
  mjModel* model = mj_loadXML(kFile, vfs.get(), error, sizeof(error));
  mj_deleteVFS(vfs.get());
  if (model == nullptr) {
    return InternalError("MuJoCo cannot compile the scene of object " +
                         std::to_string(object.number) + " (" + object.name +
                         "): " + error);
  }
  auto mj = std::make_unique<Mujoco>();
  mj->model = model;
  mj->object_body = mj_name2id(model, mjOBJ_BODY, "object");
  mj->gripper_body = mj_name2id(model, mjOBJ_BODY, "gripper");
  const int target = mj_name2id(model, mjOBJ_BODY, "target");
  KS_CHECK(mj->object_body >= 0 && mj->gripper_body >= 0 && target >= 0);
  mj->target_mocap = model->body_mocapid[target];
  const int object_joint = mj_name2id(model, mjOBJ_JOINT, "object_free");
  const int gripper_joint = mj_name2id(model, mjOBJ_JOINT, "gripper_free");
  mj->object_qpos = model->jnt_qposadr[object_joint];
  mj->object_qvel = model->jnt_dofadr[object_joint];
  mj->gripper_qpos = model->jnt_qposadr[gripper_joint];
  mj->gripper_qvel = model->jnt_dofadr[gripper_joint];
  const char* fingers[] = {"finger_left", "finger_right"};
  const char* pads[] = {"pad_left", "pad_right"};
  for (int side = 0; side < 2; ++side) {
    const int joint = mj_name2id(model, mjOBJ_JOINT, fingers[side]);
    mj->finger_qpos[side] = model->jnt_qposadr[joint];
    mj->pad_geom[side] = mj_name2id(model, mjOBJ_GEOM, pads[side]);
  }
  mj->table_geom = mj_name2id(model, mjOBJ_GEOM, "table");
  for (int g = 0; g < model->ngeom; ++g) {
    if (model->geom_bodyid[g] == mj->object_body) mj->object_geoms.push_back(g);
  }
  // The parts' volumes give the inertia at density 1000; scale the body to
  // the object's real mass.
  const double compiled_mass = model->body_mass[mj->object_body];
  KS_CHECK(compiled_mass > 0.0);
  const double k = object.mass / compiled_mass;
  model->body_mass[mj->object_body] *= k;
  for (int a = 0; a < 3; ++a) model->body_inertia[3 * mj->object_body + a] *= k;
  mj->scene = mj_makeData(model);
  mj->work = mj_makeData(model);
  mj_setConst(model, mj->scene);
  mj_forward(model, mj->scene);
  mj_copyData(mj->work, model, mj->scene);
  return std::unique_ptr<GraspSimulator>(
      new GraspSimulator(object, params, std::move(mj)));
}

StatusOr<Pose> GraspSimulator::PlaceObject(const Pose& X_WO,
                                           double settle_time) {
  RETURN_IF_ERROR(perception::ValidatePose(X_WO, "X_WO"));
  if (!(settle_time >= 0.0) || settle_time > 60.0) {
    return InvalidArgumentError("settle_time must be in [0, 60] seconds");
  }
  const mjModel* m = mj_->model;
  mjData* d = mj_->work;
  mj_resetData(m, d);
  Pose start = X_WO;
  start.orientation.normalize();
  mj_->SetFreeJoint(d, mj_->object_qpos, mj_->object_qvel, start);
  mj_->PlaceGripper(d, ParkedGripperPose());
  mj_forward(m, d);
  start.position.z() += kDropClearance - mj_->ObjectLowestZ(d);
  mj_->SetFreeJoint(d, mj_->object_qpos, mj_->object_qvel, start);
  mj_forward(m, d);

  // Settle: until the object has been still for 0.2 s, or time is up.
  const int steps = static_cast<int>(std::ceil(settle_time / m->opt.timestep));
  const int still_needed = static_cast<int>(0.2 / m->opt.timestep);
  int still = 0;
  for (int i = 0; i < steps && still < still_needed; ++i) {
    mj_step(m, d);
    double angular = 0.0;
    const double linear = mj_->ObjectSpeed(d, &angular);
    still = (linear < 0.002 && angular < 0.05) ? still + 1 : 0;
  }
  mj_forward(m, d);
  const Pose settled = mj_->BodyPose(d, mj_->object_body);
  double angular = 0.0;
  const double linear = mj_->ObjectSpeed(d, &angular);
  const Vector3d com = mj_->ObjectCom(d);
  if (com.head<2>().norm() > 0.7 || com.z() < 0.0) {
    return FailedPreconditionError("object " + object_.name +
                                   " fell off the table while settling");
  }
  if (settle_time > 0.0 && (linear > 0.01 || angular > 0.2)) {
    return FailedPreconditionError("object " + object_.name +
                                   " did not come to rest (speed " +
                                   std::to_string(linear) + " m/s, " +
                                   std::to_string(angular) + " rad/s)");
  }
  // The scene starts at rest.
  for (int k = 0; k < m->nv; ++k) d->qvel[k] = 0.0;
  d->time = 0.0;
  mj_forward(m, d);
  mj_copyData(mj_->scene, m, d);
  return settled;
}

StatusOr<std::vector<StablePose>> GraspSimulator::FindStablePoses(
    double max_time) {
  std::vector<StablePose> poses;
  std::vector<Vector3d> ups;  // the table normal seen in O, per pose
  std::string last_error;
  for (const PoseSeed& seed : object_.pose_seeds) {
    Pose X_WO;
    X_WO.orientation = seed.R_WO;
    auto settled = PlaceObject(X_WO, max_time);
    if (!settled.ok()) {
      last_error = settled.status().message();
      continue;
    }
    const Vector3d up_O = settled->orientation.conjugate() * Vector3d::UnitZ();
    bool seen = false;
    for (const Vector3d& u : ups) {
      if (u.dot(up_O) > std::cos(15.0 * kPi / 180.0)) seen = true;
    }
    if (seen) continue;
    ups.push_back(up_O);
    StablePose pose;
    pose.name = seed.name;
    pose.X_WO = *settled;
    poses.push_back(pose);
  }
  if (poses.empty()) {
    return FailedPreconditionError("no stable pose for object " + object_.name +
                                   ": " + last_error);
  }
  return poses;
}

Pose GraspSimulator::ObjectPose() const {
  return mj_->BodyPose(mj_->scene, mj_->object_body);
}

StatusOr<perception::PointCloud> GraspSimulator::RenderView(
    const datagen::DepthCameraParams& camera, const Isometry3d& X_WC, Rng& rng,
    bool with_table) const {
  RETURN_IF_ERROR(ValidateRayCastCamera(camera, X_WC));
  const mjModel* m = mj_->model;
  const mjData* d = mj_->scene;

  // Only the pixels that can see the object are cast (the box around its
  // geoms' bounding spheres, projected), unless the table is wanted too.
  datagen::PixelRect rect{0, 0, camera.width, camera.height};
  if (!with_table) {
    Eigen::AlignedBox3d box;
    for (int g : mj_->object_geoms) {
      const Vector3d c(d->geom_xpos[3 * g], d->geom_xpos[3 * g + 1],
                       d->geom_xpos[3 * g + 2]);
      box.extend(c + Vector3d::Constant(m->geom_rbound[g]));
      box.extend(c - Vector3d::Constant(m->geom_rbound[g]));
    }
    rect = datagen::ProjectedRect(box, X_WC, camera, 2);
  }
  const int w = rect.u1 - rect.u0;
  const int h = rect.v1 - rect.v0;
  if (w <= 0 || h <= 0) return perception::PointCloud();

  // The exact depth (the ray direction has unit z in the camera frame, so
  // mj_ray's distance is the depth) and the geom hit, per pixel; the sensor
  // model is applied to them afterwards.
  mjtByte groups[mjNGROUP] = {0};
  groups[kTableGroup] = 1;
  groups[kObjectGroup] = 1;
  const Vector3d eye = X_WC.translation();
  const Matrix3d R_WC = X_WC.linear();
  const size_t n = static_cast<size_t>(w) * static_cast<size_t>(h);
  RayHits hits;
  hits.rect = rect;
  hits.depth.assign(n, -1.0);
  hits.surface.assign(n, -1);
  hits.on_object.assign(n, 0);
  for (int v = rect.v0; v < rect.v1; ++v) {
    for (int u = rect.u0; u < rect.u1; ++u) {
      const Vector3d dir_W = R_WC * CameraRay(camera, u, v);
      int hit = -1;
      const mjtNum t =
          mj_ray(m, d, eye.data(), dir_W.data(), groups, 1, -1, &hit);
      if (t < 0.0 || hit < 0) continue;
      const size_t i = static_cast<size_t>(v - rect.v0) * w + (u - rect.u0);
      hits.depth[i] = t;
      hits.surface[i] = hit;
      hits.on_object[i] = mj_->IsObjectGeom(hit) ? 1 : 0;
    }
  }
  return SenseRayHits(camera, X_WC, hits, rng, with_table);
}

StatusOr<GraspExecution> GraspSimulator::ExecuteGrasp(
    const Pose& X_WG, const GraspMotion& motion) {
  RETURN_IF_ERROR(perception::ValidatePose(X_WG, "X_WG"));
  RETURN_IF_ERROR(ValidateMotion(motion));
  const mjModel* m = mj_->model;
  mjData* d = mj_->work;
  mj_copyData(d, m, mj_->scene);
  GraspExecution result;

  const Quaterniond q = X_WG.orientation.normalized();
  const Vector3d approach = q * Vector3d::UnitZ();
  const Vector3d grasp = X_WG.position;
  if (auto reason = UnreachableReason(X_WG, motion)) {
    result.outcome = GraspOutcome::kUnreachable;
    result.detail = *std::move(reason);
    return result;
  }
  const Vector3d pregrasp = grasp - motion.pregrasp_distance * approach;
  Pose start;
  start.position = pregrasp;
  start.orientation = q;
  mj_->PlaceGripper(d, start);
  mj_forward(m, d);
  {
    const auto contacts = mj_->Contacts(d);
    if (contacts.min_gripper_distance < -0.002) {
      result.outcome = GraspOutcome::kUnreachable;
      result.detail = "the pre-grasp pose is in collision";
      return result;
    }
  }
  const Vector3d com_start = mj_->ObjectCom(d);
  const double dt = m->opt.timestep;
  auto opening = [&]() {
    return params_.gripper.max_opening - d->qpos[mj_->finger_qpos[0]] -
           d->qpos[mj_->finger_qpos[1]];
  };
  auto record = [&](const char* phase) {
    if (!motion.record) return;
    GraspFrame f;
    f.phase = phase;
    f.time = d->time;
    f.X_WG = mj_->BodyPose(d, mj_->gripper_body);
    f.X_WO = mj_->BodyPose(d, mj_->object_body);
    f.opening = opening();
    result.frames.push_back(f);
  };
  // Moves the target from `from` to `to` (smooth-step profile) over
  // `duration`, calling `each` after every step; stops early when it
  // returns false.
  auto move = [&](const Vector3d& from, const Vector3d& to, double duration,
                  auto&& each) {
    const int steps = std::max(1, static_cast<int>(duration / dt));
    for (int i = 1; i <= steps; ++i) {
      const double s = SmoothStep(static_cast<double>(i) / steps);
      mj_->SetTarget(d, from + s * (to - from), q);
      mj_step(m, d);
      if (!each()) return;
    }
  };
  record("pregrasp");

  // Approach.
  move(pregrasp, grasp, motion.approach_time, [&]() {
    const auto c = mj_->Contacts(d);
    result.max_table_force = std::max(result.max_table_force, c.table_force);
    return true;
  });
  record("grasp");
  if (result.max_table_force > motion.table_force_limit) {
    result.outcome = GraspOutcome::kCollision;
    char text[96];
    std::snprintf(text, sizeof(text), "hit the table (%.1f N) on approach",
                  result.max_table_force);
    result.detail = text;
    result.simulated_time = d->time;
    return result;
  }
  mj_forward(m, d);
  const Vector3d reached = mj_->BodyPose(d, mj_->gripper_body).position;
  if ((reached - grasp).norm() > motion.blocked_distance) {
    const auto c = mj_->Contacts(d);
    result.outcome = GraspOutcome::kCollision;
    char text[128];
    std::snprintf(text, sizeof(text), "blocked %.1f cm short of the pose by %s",
                  100.0 * (reached - grasp).norm(),
                  c.table_force > 0.0 ? "the table" : "the object");
    result.detail = text;
    result.simulated_time = d->time;
    return result;
  }

  // Close.
  for (int side = 0; side < 2; ++side) {
    d->ctrl[side] = 0.5 * params_.gripper.max_opening;
  }
  move(grasp, grasp, motion.close_time, [&]() { return true; });
  {
    const auto c = mj_->Contacts(d);
    // Pads pressing on the object's top close fully: that holds nothing.
    result.held_after_close =
        c.pad_touches_object[0] && c.pad_touches_object[1] && opening() > 0.002;
  }
  record("closed");
  if (!result.held_after_close && opening() < 0.002 &&
      !mj_->Contacts(d).gripper_touches_object) {
    // Closed on air: nothing the rest of the motion could change.
    result.outcome = GraspOutcome::kMissed;
    result.detail = "closed on air";
    result.simulated_time = d->time;
    return result;
  }

  // Lift, carry, hold. Once the object lies back on the table, away from
  // the gripper, for a few tenths of a second, the outcome is settled.
  const int give_up_steps = static_cast<int>(0.3 / dt);
  int dropped_steps = 0;
  bool dropped = false;
  auto watch = [&]() {
    const bool touching = mj_->Contacts(d).gripper_touches_object;
    const bool down = mj_->ObjectCom(d).z() - com_start.z() < 0.01;
    dropped_steps = (!touching && down) ? dropped_steps + 1 : 0;
    dropped = dropped_steps >= give_up_steps;
    return !dropped;
  };
  const Vector3d lifted = grasp + Vector3d(0.0, 0.0, motion.lift_height);
  const Vector3d carried = lifted + motion.carry_W;
  move(grasp, lifted, motion.lift_time, watch);
  record("lifted");
  if (!dropped) move(lifted, carried, motion.carry_time, watch);
  record("carried");
  if (!dropped) move(carried, carried, motion.hold_time, watch);
  record("held");

  mj_forward(m, d);
  const auto end = mj_->Contacts(d);
  result.object_rise = mj_->ObjectCom(d).z() - com_start.z();
  result.final_opening = opening();
  result.simulated_time = d->time;
  GraspEndContacts end_contacts;
  end_contacts.both_pads_touch_object =
      end.pad_touches_object[0] && end.pad_touches_object[1];
  end_contacts.gripper_touches_object = end.gripper_touches_object;
  ClassifyGraspEnd(end_contacts, motion.min_rise, &result);
  return result;
}

}  // namespace engram::grasp_bench
