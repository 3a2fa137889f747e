#include "tools/grasp_bench/http_backend.h"

#include <utility>

#include "api/messages.h"
#include "clients/cpp/engram_client.h"

namespace engram::grasp_bench {
namespace {

api::WireCloud ToWire(const perception::PointCloud& view) {
  api::WireCloud cloud;
  cloud.frame = "world";
  cloud.points.reserve(view.size());
  for (const Eigen::Vector3d& p : view.points) {
    cloud.points.push_back({p.x(), p.y(), p.z()});
  }
  return cloud;
}

api::Vec3 ToWire(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

api::WirePose ToWire(const perception::Pose& pose) {
  api::WirePose w;
  w.position = ToWire(pose.position);
  w.orientation = perception::QuaternionXyzw(pose.orientation);
  return w;
}

StatusOr<perception::Pose> FromWire(const api::WirePose& w) {
  perception::Pose pose;
  pose.position = Eigen::Vector3d(w.position[0], w.position[1], w.position[2]);
  ASSIGN_OR_RETURN(pose.orientation,
                   perception::QuaternionFromXyzw(w.orientation));
  return pose;
}

StatusOr<models::GraspCandidate> FromWire(const api::GraspCandidateWire& w) {
  models::GraspCandidate c;
  ASSIGN_OR_RETURN(c.X_WG, FromWire(w.pose));
  c.key_point_W =
      Eigen::Vector3d(w.key_point[0], w.key_point[1], w.key_point[2]);
  c.template_id = w.template_id;
  c.score = w.score;
  return c;
}

class HttpBackend final : public EngramBackend {
 public:
  explicit HttpBackend(const HttpBackendOptions& options)
      : client_([&] {
          client::ClientOptions o;
          o.host = options.host;
          o.port = options.port;
          o.token = options.token;
          o.timeout_ms = options.timeout_ms;
          return o;
        }()) {}

  Status TeachAffordance(const perception::PointCloud& view,
                         const Eigen::Vector3d& up,
                         const std::string& affordance) override {
    api::TeachAffordanceRequest r;
    r.cloud = ToWire(view);
    r.table_normal = ToWire(up);
    return client_.TeachAffordance(affordance, r).status();
  }

  Status TeachGrasp(const perception::PointCloud& view,
                    const Eigen::Vector3d& up, const perception::Pose& X_WG,
                    const std::string& affordance) override {
    api::TeachGraspRequest r;
    r.cloud = ToWire(view);
    r.affordance = affordance;
    r.pose = ToWire(X_WG);
    r.table_normal = ToWire(up);
    return client_.TeachGrasp(r).status();
  }

  StatusOr<GraspAnswer> Grasp(const perception::PointCloud& view,
                              const Eigen::Vector3d& up, GraspMethod method,
                              const models::Workspace& workspace) override {
    if (method != GraspMethod::kEngram) {
      return UnimplementedError(
          "engramd's /v1/grasps/plan selects templates by affordance only: "
          "run " +
          std::string(GraspMethodName(method)) + " in process");
    }
    api::PlanGraspRequest r;
    r.cloud = ToWire(view);
    r.table_normal = ToWire(up);
    api::WireWorkspace w;
    if (workspace.base_position) w.base = ToWire(*workspace.base_position);
    w.max_reach = workspace.max_reach;
    if (workspace.box_min) w.box_min = ToWire(*workspace.box_min);
    if (workspace.box_max) w.box_max = ToWire(*workspace.box_max);
    r.workspace = w;
    ASSIGN_OR_RETURN(api::PlanGraspResponse response, client_.PlanGrasp(r));
    GraspAnswer answer;
    answer.affordance = response.affordance.name;
    answer.affordance_distance = response.affordance.distance.value_or(0.0);
    answer.plan.found = response.found;
    answer.plan.reason = response.reason;
    answer.plan.affordance = response.affordance.name;
    if (response.grasp) {
      ASSIGN_OR_RETURN(answer.plan.best, FromWire(*response.grasp));
    }
    for (const api::GraspCandidateWire& a : response.alternatives) {
      ASSIGN_OR_RETURN(models::GraspCandidate c, FromWire(a));
      answer.plan.alternatives.push_back(std::move(c));
    }
    // The wire answer does not count unreachable matches; its reason says
    // so.
    if (!response.found &&
        response.reason.find("reachable") != std::string::npos) {
      answer.plan.unreachable = 1;
    }
    return answer;
  }

 private:
  client::Client client_;
};

}  // namespace

std::unique_ptr<EngramBackend> MakeHttpBackend(
    const HttpBackendOptions& options) {
  return std::make_unique<HttpBackend>(options);
}

}  // namespace engram::grasp_bench
