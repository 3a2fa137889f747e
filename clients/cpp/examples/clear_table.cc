// clear_table: grasp the nearest object until the table is empty (the
// paper's clear_table demonstration, Kasaei et al., ICRA 2019), as a robot
// node written against the C++ client.
//
//   export ENGRAM_URL=http://127.0.0.1:8080 ENGRAM_TOKEN=<teacher token>
//   engram_example_clear_table --robot r1 --objects 3 --seed 1
//       --engram path/to/engram
//
// The world is simulated by the data generator: every scene is `engram
// datagen --mode scenes` of one table layout, rendered again with --remove
// for the objects taken away, so the next scene lacks exactly the object
// that was grasped. The teacher first names each tracked object (by
// TrackID, its category from the generator's ground truth), teaches its
// affordance and demonstrates a top-down grasp; then the loop reads the
// world model, keeps the objects seen in the latest frame (missed == 0),
// plans a grasp for the one nearest the camera, takes it away, and posts
// the next scene, until no object is left. The same steps as
// clients/python/examples/clear_table.py.
//
// Exit code 0 when the table was cleared; 1 when the server refused, a plan
// found no grasp or the generator failed; 2 for bad arguments; 4 when the
// server did not answer.
#include <unistd.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "clients/cpp/examples/example_util.h"

namespace {

using engram::Status;
using engram::StatusOr;
using engram::api::Json;
using engram::api::Vec3;

constexpr const char* kExample = "clear_table";
constexpr const char* kCategories = "can,cereal_box,jar";
constexpr const char* kAffordance = "top_grasp";

double Norm(const Vec3& v) {
  return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
}

double Distance(const Vec3& a, const Vec3& b) {
  return Norm({a[0] - b[0], a[1] - b[1], a[2] - b[2]});
}

std::string Format(const Vec3& v) {
  char buf[96];
  std::snprintf(buf, sizeof(buf), "(%.3f, %.3f, %.3f)", v[0], v[1], v[2]);
  return buf;
}

Vec3 Cross(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
          a[0] * b[1] - a[1] * b[0]};
}

// A gripper pose at `position` whose +z (the approach axis) points along
// the unit `direction` (Shepperd's method for the quaternion).
engram::api::WirePose Approaching(const Vec3& position, const Vec3& z) {
  const Vec3 helper = std::abs(z[0]) < 0.9 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
  Vec3 x = Cross(helper, z);
  const double n = Norm(x);
  for (double& v : x) v /= n;
  const Vec3 y = Cross(z, x);
  const double m[3][3] = {
      {x[0], y[0], z[0]}, {x[1], y[1], z[1]}, {x[2], y[2], z[2]}};
  std::array<double, 4> q;  // x, y, z, w
  const double trace = m[0][0] + m[1][1] + m[2][2];
  if (trace > 0) {
    const double s = 2.0 * std::sqrt(trace + 1.0);
    q = {(m[2][1] - m[1][2]) / s, (m[0][2] - m[2][0]) / s,
         (m[1][0] - m[0][1]) / s, 0.25 * s};
  } else if (m[0][0] > m[1][1] && m[0][0] > m[2][2]) {
    const double s = 2.0 * std::sqrt(1.0 + m[0][0] - m[1][1] - m[2][2]);
    q = {0.25 * s, (m[0][1] + m[1][0]) / s, (m[0][2] + m[2][0]) / s,
         (m[2][1] - m[1][2]) / s};
  } else if (m[1][1] > m[2][2]) {
    const double s = 2.0 * std::sqrt(1.0 + m[1][1] - m[0][0] - m[2][2]);
    q = {(m[0][1] + m[1][0]) / s, 0.25 * s, (m[1][2] + m[2][1]) / s,
         (m[0][2] - m[2][0]) / s};
  } else {
    const double s = 2.0 * std::sqrt(1.0 + m[2][2] - m[0][0] - m[1][1]);
    q = {(m[0][2] + m[2][0]) / s, (m[1][2] + m[2][1]) / s, 0.25 * s,
         (m[1][0] - m[0][1]) / s};
  }
  const double qn =
      std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  engram::api::WirePose pose;
  pose.position = position;
  pose.orientation = {q[0] / qn, q[1] / qn, q[2] / qn, q[3] / qn};
  return pose;
}

// The teacher's demonstration: 6 cm above the top of the object's box,
// approaching down the table normal.
engram::api::WirePose TopDownGrasp(const engram::api::SceneObjectWire& o,
                                   const Vec3& up) {
  const double half = 0.5 * std::max({o.box.dimensions[0], o.box.dimensions[1],
                                      o.box.dimensions[2]});
  Vec3 p;
  for (int i = 0; i < 3; ++i) p[i] = o.box.center[i] + (half + 0.06) * up[i];
  return Approaching(p, {-up[0], -up[1], -up[2]});
}

struct TruthObject {
  int index = 0;
  std::string category;
  Vec3 centre{0, 0, 0};
};

// A table-top world rendered by `engram datagen`: one layout (seed),
// objects taken away one at a time.
class GeneratedWorld {
 public:
  GeneratedWorld(std::string engram, int seed, int objects, std::string workdir)
      : engram_(std::move(engram)),
        seed_(seed),
        objects_(objects),
        workdir_(std::move(workdir)) {}

  // Writes the current scene and reads its ground truth.
  Status Render() {
    const std::string out = workdir_ + "/step_" + std::to_string(step_++);
    std::string cmd = "'" + engram_ + "' datagen '" + out +
                      "' --mode scenes --scenes 1 --objects " +
                      std::to_string(objects_) + "," +
                      std::to_string(objects_) + " --categories " +
                      kCategories + " --seed " + std::to_string(seed_);
    if (!removed_.empty()) {
      cmd += " --remove ";
      for (size_t i = 0; i < removed_.size(); ++i) {
        cmd += (i ? "," : "") + std::to_string(removed_[i]);
      }
    }
    cmd += " > '" + out + ".log' 2>&1";
    if (std::system(cmd.c_str()) != 0) {
      return engram::InternalError("engram datagen failed (see " + out +
                                   ".log)");
    }
    pcd_ = out + "/scene_1.pcd";
    std::ifstream in(out + "/scene_1.json");
    ASSIGN_OR_RETURN(truth_, engram::api::ParseJson(std::string(
                                 std::istreambuf_iterator<char>(in),
                                 std::istreambuf_iterator<char>())));
    return engram::OkStatus();
  }

  const std::string& pcd() const { return pcd_; }

  Vec3 TableNormal() const {
    const Json& n = truth_.at("table_normal");
    return {n[0].get<double>(), n[1].get<double>(), n[2].get<double>()};
  }

  std::vector<TruthObject> OnTable() const {
    std::vector<TruthObject> out;
    for (const Json& o : truth_.at("objects")) {
      const Json& m = o.at("X_CO");  // row-major 4x4, camera <- object
      const Json& lo = o.at("object_bounds_O").at("min");
      const Json& hi = o.at("object_bounds_O").at("max");
      double c[3];
      for (int i = 0; i < 3; ++i) {
        c[i] = 0.5 * (lo[i].get<double>() + hi[i].get<double>());
      }
      TruthObject t;
      t.index = (o.at("label").get<int>() - 20) / 10;
      t.category = o.at("category").get<std::string>();
      for (int r = 0; r < 3; ++r) {
        t.centre[r] =
            m[4 * r].get<double>() * c[0] + m[4 * r + 1].get<double>() * c[1] +
            m[4 * r + 2].get<double>() * c[2] + m[4 * r + 3].get<double>();
      }
      out.push_back(t);
    }
    return out;
  }

  TruthObject Nearest(const Vec3& p) const {
    const std::vector<TruthObject> all = OnTable();
    TruthObject best = all.front();
    for (const TruthObject& t : all) {
      if (Distance(t.centre, p) < Distance(best.centre, p)) best = t;
    }
    return best;
  }

  // The gripper closed at `p`: the object there leaves the table.
  StatusOr<TruthObject> TakeAway(const Vec3& p) {
    if (OnTable().empty()) {
      return engram::FailedPreconditionError("nothing left to take away");
    }
    const TruthObject taken = Nearest(p);
    removed_.push_back(taken.index);
    RETURN_IF_ERROR(Render());
    return taken;
  }

 private:
  std::string engram_;
  int seed_;
  int objects_;
  std::string workdir_;
  int step_ = 0;
  std::vector<int> removed_;
  Json truth_;
  std::string pcd_;
};

StatusOr<engram::api::SceneResponse> PostScene(engram::client::Client& c,
                                               const std::string& robot,
                                               const GeneratedWorld& world) {
  engram::api::SceneRequest r;
  ASSIGN_OR_RETURN(r.cloud.cloud,
                   engram::examples::PcdCloud(world.pcd(), "camera"));
  r.table_normal = world.TableNormal();
  return c.PostScene(robot, r);
}

// 0 cleared, 1 not (printed), or a Status for a refusal.
StatusOr<int> ClearTable(engram::client::Client& c, GeneratedWorld& world,
                         const std::string& robot, int max_steps) {
  RETURN_IF_ERROR(world.Render());
  ASSIGN_OR_RETURN(engram::api::SceneResponse first,
                   PostScene(c, robot, world));
  if (!first.table) return engram::NotFoundError("the scene shows no table");
  const Vec3 up = first.table->normal;
  std::printf(
      "scene %lld: %zu objects on the table (the generator placed %zu; "
      "detection may split one in two, and both parts leave with it)\n",
      static_cast<long long>(first.frame), first.objects.size(),
      world.OnTable().size());
  for (const engram::api::SceneObjectWire& o : first.objects) {
    const TruthObject truth = world.Nearest(o.box.center);
    ASSIGN_OR_RETURN(auto taught_category,
                     c.TeachTrack(robot, o.track_id, truth.category));
    (void)taught_category;
    RETURN_IF_ERROR(
        c.TeachTrackAffordance(robot, o.track_id, kAffordance).status());
    ASSIGN_OR_RETURN(
        engram::api::TeachGraspResponse grasp,
        c.TeachTrackGrasp(robot, o.track_id, TopDownGrasp(o, up), kAffordance));
    std::printf("  taught track %lld: %s, %s (grasp template %lld)\n",
                static_cast<long long>(o.track_id), truth.category.c_str(),
                kAffordance, static_cast<long long>(grasp.template_id));
  }
  for (int step = 1; step <= max_steps; ++step) {
    ASSIGN_OR_RETURN(engram::api::ObjectListResponse world_model,
                     c.ListObjects(robot));
    std::vector<engram::api::SceneObjectWire> seen;
    for (const auto& o : world_model.objects) {
      if (o.missed == 0) seen.push_back(o);
    }
    if (seen.empty()) {
      std::printf("table clear after %d grasps\n", step - 1);
      return 0;
    }
    const engram::api::SceneObjectWire* target = &seen.front();
    for (const auto& o : seen) {
      if (Norm(o.box.center) < Norm(target->box.center)) target = &o;
    }
    ASSIGN_OR_RETURN(engram::api::PlanGraspResponse plan,
                     c.PlanTrackGrasp(robot, target->track_id));
    const std::string category = target->category.value_or("?");
    if (!plan.found || !plan.grasp) {
      std::fprintf(stderr, "step %d: no grasp for track %lld (%s): %s\n", step,
                   static_cast<long long>(target->track_id), category.c_str(),
                   plan.reason.c_str());
      return 1;
    }
    std::printf(
        "step %d: %zu on the table; nearest is track %lld (%s, %.2f) at %s, "
        "%.2f m; grasp at %s (%s, template %lld)\n",
        step, seen.size(), static_cast<long long>(target->track_id),
        category.c_str(), target->confidence.value_or(0.0),
        Format(target->box.center).c_str(), Norm(target->box.center),
        Format(plan.grasp->pose.position).c_str(), plan.affordance.name.c_str(),
        static_cast<long long>(plan.grasp->template_id));
    const int64_t track = target->track_id;
    ASSIGN_OR_RETURN(TruthObject taken, world.TakeAway(plan.grasp->key_point));
    ASSIGN_OR_RETURN(engram::api::SceneResponse after,
                     PostScene(c, robot, world));
    std::string left;
    bool still_there = false;
    for (const auto& o : after.objects) {
      left += (left.empty() ? "" : ", ") + std::to_string(o.track_id);
      if (o.track_id == track) still_there = true;
    }
    std::printf("  removed the %s; scene %lld shows tracks [%s]\n",
                taken.category.c_str(), static_cast<long long>(after.frame),
                left.c_str());
    if (still_there) {
      std::fprintf(stderr,
                   "step %d: track %lld is still on the table: the grasp "
                   "took another object\n",
                   step, static_cast<long long>(track));
      return 1;
    }
  }
  std::fprintf(stderr, "the table is not clear after %d steps\n", max_steps);
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  auto cl = engram::examples::ParseCommandLine(argc, argv);
  if (!cl.ok()) {
    std::fprintf(stderr, "%s: %s\n", kExample, cl.status().message().c_str());
    return 2;
  }
  const std::string robot = cl->Option("robot").value_or("clear_table_robot");
  const char* engram_env = std::getenv("ENGRAM");
  const std::string engram = cl->Option("engram").value_or(
      engram_env != nullptr ? engram_env : "engram");
  const int objects = std::atoi(cl->Option("objects").value_or("3").c_str());
  const int seed = std::atoi(cl->Option("seed").value_or("1").c_str());
  if (objects < 1 || objects > 6 || !cl->positional.empty()) {
    std::fprintf(stderr,
                 "usage: %s [--robot R] [--objects 1..6] [--seed S] "
                 "[--engram PATH] [--url URL] [--token T] [--timeout S]\n",
                 kExample);
    return 2;
  }
  if (access(engram.c_str(), X_OK) != 0) {
    std::fprintf(stderr, "%s: --engram: %s is not an executable\n", kExample,
                 engram.c_str());
    return 2;
  }
  char tmpl[] = "/tmp/engram_clear_table_XXXXXX";
  if (mkdtemp(tmpl) == nullptr) {
    std::fprintf(stderr, "%s: cannot make a temporary folder\n", kExample);
    return 1;
  }
  const std::string workdir = tmpl;
  GeneratedWorld world(engram, seed, objects, workdir);
  engram::client::Client client(cl->client);
  StatusOr<int> result = ClearTable(client, world, robot, 2 * objects);
  std::error_code ec;
  std::filesystem::remove_all(workdir, ec);
  if (!result.ok()) return engram::examples::Fail(kExample, result.status());
  return *result;
}
