#include "server/wire_scene.h"

#include <array>
#include <chrono>
#include <cmath>
#include <ctime>

#include "api/base64.h"
#include "api/float_cloud_codec.h"
#include "common/clock.h"
#include "perception/cloud_io.h"
#include "server/cloud_decode.h"
#include "server/wire.h"
#include "server/wire_knowledge.h"

namespace engram::server::wire {
namespace {

using Clock = std::chrono::steady_clock;

std::string Rfc3339(std::chrono::system_clock::time_point t) {
  const std::time_t tt = std::chrono::system_clock::to_time_t(t);
  std::tm tm{};
  gmtime_r(&tt, &tm);
  char buf[32];
  std::strftime(buf, sizeof(buf), "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

// The request's cloud as a perception cloud, organized when it says so.
StatusOr<perception::PointCloud> SceneCloud(const api::SceneCloudWire& wire,
                                            const api::CloudLimits& limits) {
  perception::PointCloud cloud;
  if (wire.cloud.encoding == api::CloudEncoding::kPcd) {
    ASSIGN_OR_RETURN(cloud, ParseWirePcd(wire.cloud.pcd, "/cloud", limits));
    if (wire.height > 1) {
      if (static_cast<size_t>(wire.width) * wire.height != cloud.size()) {
        return InvalidArgumentError(
            "/cloud/width: width * height is not the PCD's point count " +
            std::to_string(cloud.size()));
      }
      cloud.width = wire.width;
      cloud.height = wire.height;
    }
    if (!cloud.is_organized()) {
      size_t dropped = 0;
      cloud = perception::DropNonFinite(cloud, &dropped);
    }
    if (cloud.size() < limits.min_points) {
      return InvalidArgumentError("/cloud/data: fewer than " +
                                  std::to_string(limits.min_points) +
                                  " finite points");
    }
    return cloud;
  }
  if (!wire.floats.empty()) {
    // The checked bytes of xyz32 / xyzrgb32 (api::ParseSceneRequestBody).
    const api::FloatCloudLayout layout = wire.floats_rgb
                                             ? api::FloatCloudLayout::kXyzRgb
                                             : api::FloatCloudLayout::kXyz;
    const size_t n = wire.floats.size() / api::FloatPointBytes(layout);
    cloud.points.resize(n);
    if (wire.floats_rgb) cloud.colors.resize(n);
    for (size_t i = 0; i < n; ++i) {
      const std::array<float, 3> xyz =
          api::ReadFloatXyz(wire.floats, layout, i);
      cloud.points[i] = perception::Point(xyz[0], xyz[1], xyz[2]);
      if (wire.floats_rgb) {
        const std::array<float, 3> rgb = api::ReadFloatRgb(wire.floats, i);
        for (size_t k = 0; k < 3; ++k) {
          cloud.colors[i][k] = static_cast<uint8_t>(std::lround(rgb[k]));
        }
      }
    }
    cloud.width = wire.width;
    cloud.height = wire.height;
    return cloud;
  }
  cloud.points.reserve(wire.cloud.points.size());
  for (const auto& p : wire.cloud.points) {
    cloud.points.emplace_back(p[0], p[1], p[2]);
  }
  cloud.colors.reserve(wire.cloud.colors.size());
  for (const auto& c : wire.cloud.colors)
    cloud.colors.push_back({c[0], c[1], c[2]});
  cloud.width = wire.width;
  cloud.height = wire.height;
  return cloud;
}

// A teaching action's body (content type, JSON) decoded by `parse`, with
// the body itself (for its epoch).
template <typename Request>
struct TrackBodyOf {
  Request request;
  api::Json body;
};
template <typename Request>
StatusOr<TrackBodyOf<Request>> TrackBody(
    const HttpRequest& request, StatusOr<Request> (*parse)(const api::Json&)) {
  ASSIGN_OR_RETURN(api::Json body, JsonBody(request));
  ASSIGN_OR_RETURN(Request r, parse(body));
  return TrackBodyOf<Request>{std::move(r), std::move(body)};
}

}  // namespace

StatusOr<std::string> RobotParam(const HttpRequest& request) {
  RETURN_IF_ERROR(api::ValidateName(request.param(0), "/robot"));
  return request.param(0);
}

StatusOr<DecodedScene> DecodeSceneBody(std::string_view body,
                                       const api::CloudLimits& limits) {
  const Clock::time_point start = Clock::now();
  const double t0 = ThreadCpuSeconds();
  ASSIGN_OR_RETURN(api::SceneRequest request,
                   api::ParseSceneRequestBody(body, limits));
  DecodedScene out;
  SceneInput& in = out.input;
  ASSIGN_OR_RETURN(in.cloud, SceneCloud(request.cloud, limits));
  in.frame = request.cloud.cloud.frame;
  if (request.table_normal) {
    in.up = ToVector(*request.table_normal);
  } else if (request.sensor_pose) {
    StatusOr<Eigen::Quaterniond> q =
        perception::QuaternionFromXyzw(request.sensor_pose->orientation);
    if (!q.ok()) return q.status().WithContext("/sensor_pose/orientation");
    // R_WS^T * z_W: the world's up in the sensor's frame.
    in.up = q->toRotationMatrix().transpose() * Eigen::Vector3d::UnitZ();
  }
  if (request.viewpoint) in.viewpoint = ToVector(*request.viewpoint);
  in.include_indices = request.include_indices;
  out.decode_ms = 1e3 * (ThreadCpuSeconds() - t0);
  out.wall_ms =
      1e3 * std::chrono::duration<double>(Clock::now() - start).count();
  return out;
}

StatusOr<DecodedScene> DecodeScene(const HttpRequest& request,
                                   const api::CloudLimits& limits) {
  if (!HasJsonContentType(request.content_type)) {
    RETURN_IF_ERROR(JsonBody(request).status());
  }
  RETURN_IF_ERROR(RobotParam(request).status());
  return DecodeSceneBody(request.body, limits);
}

api::SceneResponse ToWire(const SceneResult& r, const DecodedScene& decoded) {
  api::SceneResponse w;
  w.robot = r.robot;
  w.epoch = r.epoch;
  w.frame = r.frame;
  if (r.table) {
    w.table = api::TableWire{ToVec3(r.table->normal), ToVec3(r.table->point)};
  }
  w.objects.reserve(r.objects.size());
  for (const ObjectSnapshot& o : r.objects) w.objects.push_back(ToWire(o));
  const SceneTimings& t = r.timing_ms;
  w.timing_ms = {decoded.decode_ms,
                 t.filter,
                 t.plane,
                 t.clusters,
                 t.descriptors,
                 t.recognition,
                 decoded.wall_ms + t.total};
  return w;
}

StatusOr<std::optional<int64_t>> AfterParam(const HttpRequest& request) {
  std::optional<std::string> a = request.query_value("after");
  if (!a) return std::optional<int64_t>();
  if (a->empty() || a->size() > 18 ||
      a->find_first_not_of("0123456789") != std::string::npos) {
    return InvalidArgumentError("/after: expected a frame number, got '" + *a +
                                "'");
  }
  return std::optional<int64_t>(std::stoll(*a));
}

int64_t TrackIdParam(const HttpRequest& request) {
  return std::stoll(request.param(1));
}

StatusOr<std::optional<std::string>> EpochParam(const HttpRequest& request,
                                                const api::Json* body) {
  std::optional<std::string> epoch;
  if (body != nullptr) {
    ASSIGN_OR_RETURN(epoch, api::ParseTrackEpoch(*body));
  }
  const std::optional<std::string> query = request.query_value("epoch");
  if (query) {
    RETURN_IF_ERROR(api::ValidateTrackEpoch(*query));
    if (epoch && *epoch != *query) {
      return InvalidArgumentError("/epoch: the body's '" + *epoch +
                                  "' and the query's '" + *query + "' differ");
    }
    epoch = query;
  }
  return epoch;
}

StatusOr<TrackCategoryInput> DecodeTrackCategory(const HttpRequest& request) {
  ASSIGN_OR_RETURN(auto r, TrackBody(request, api::ParseTrackCategoryRequest));
  ASSIGN_OR_RETURN(std::string robot, RobotParam(request));
  ASSIGN_OR_RETURN(std::optional<std::string> epoch,
                   EpochParam(request, &r.body));
  return TrackCategoryInput{std::move(robot), TrackIdParam(request),
                            std::move(r.request.category), r.request.correction,
                            std::move(epoch)};
}

StatusOr<TrackRecognizeInput> DecodeTrackRecognize(const HttpRequest& request) {
  ASSIGN_OR_RETURN(auto r, TrackBody(request, api::ParseTrackRecognizeRequest));
  ASSIGN_OR_RETURN(std::string robot, RobotParam(request));
  ASSIGN_OR_RETURN(std::optional<std::string> epoch,
                   EpochParam(request, &r.body));
  return TrackRecognizeInput{std::move(robot), TrackIdParam(request), r.request,
                             std::move(epoch)};
}

StatusOr<TrackAffordanceInput> DecodeTrackAffordance(
    const HttpRequest& request) {
  ASSIGN_OR_RETURN(auto r,
                   TrackBody(request, api::ParseTrackAffordanceRequest));
  ASSIGN_OR_RETURN(std::string robot, RobotParam(request));
  ASSIGN_OR_RETURN(std::optional<std::string> epoch,
                   EpochParam(request, &r.body));
  return TrackAffordanceInput{std::move(robot), TrackIdParam(request),
                              std::move(r.request), std::move(epoch)};
}

StatusOr<TrackGraspInput> DecodeTrackGrasp(const HttpRequest& request) {
  ASSIGN_OR_RETURN(auto r, TrackBody(request, api::ParseTrackGraspRequest));
  TrackGraspInput in;
  ASSIGN_OR_RETURN(in.X_WG, ToPose(r.request.pose));
  ASSIGN_OR_RETURN(in.robot, RobotParam(request));
  in.track_id = TrackIdParam(request);
  in.affordance = std::move(r.request.affordance);
  ASSIGN_OR_RETURN(in.epoch, EpochParam(request, &r.body));
  return in;
}

StatusOr<TrackPlanInput> DecodeTrackPlan(const HttpRequest& request) {
  ASSIGN_OR_RETURN(auto r, TrackBody(request, api::ParseTrackPlanRequest));
  TrackPlanInput in;
  if (r.request.workspace) {
    ASSIGN_OR_RETURN(in.workspace, ToWorkspace(*r.request.workspace));
  }
  ASSIGN_OR_RETURN(in.robot, RobotParam(request));
  in.track_id = TrackIdParam(request);
  in.affordance = std::move(r.request.affordance);
  ASSIGN_OR_RETURN(in.epoch, EpochParam(request, &r.body));
  return in;
}

api::SceneObjectWire ToWire(const ObjectSnapshot& o) {
  api::SceneObjectWire w;
  w.track_id = o.track_id;
  w.box.center = ToVec3(o.box.center());
  w.box.dimensions = ToVec3(o.box.dimensions);
  w.box.orientation =
      perception::QuaternionXyzw(Eigen::Quaterniond(o.box.pose.linear()));
  w.points = o.points;
  w.category = o.category;
  w.known = o.known;
  w.nearest = o.nearest;
  w.confidence = o.confidence;
  w.posterior = o.posterior;
  w.scores = ToWire(o.scores);
  w.affordance = o.affordance;
  w.first_frame = o.first_frame;
  w.last_frame = o.last_frame;
  w.missed = o.missed;
  if (o.indices) {
    w.indices = std::vector<int64_t>(o.indices->begin(), o.indices->end());
  }
  w.epoch = o.epoch;
  return w;
}

api::ObjectListResponse ToWire(const ObjectList& list) {
  api::ObjectListResponse w;
  w.robot = list.robot;
  w.epoch = list.epoch;
  w.frame = list.frame;
  w.objects.reserve(list.objects.size());
  for (const ObjectSnapshot& o : list.objects) w.objects.push_back(ToWire(o));
  return w;
}

api::RobotSummaryWire ToWire(const RobotSummary& robot) {
  return {robot.robot, robot.frames, robot.objects, Rfc3339(robot.updated)};
}

std::vector<api::RobotSummaryWire> ToWire(
    const std::vector<RobotSummary>& robots) {
  std::vector<api::RobotSummaryWire> out;
  out.reserve(robots.size());
  for (const RobotSummary& r : robots) out.push_back(ToWire(r));
  return out;
}

api::Json ToJson(const DisplayScene& scene) {
  const perception::PointCloud& display = scene.cloud;
  std::string bytes;
  bytes.reserve(display.size() * 24);
  for (size_t i = 0; i < display.size(); ++i) {
    const perception::Point& p = display.points[i];
    std::array<float, 3> rgb{200.0f, 200.0f, 200.0f};
    if (display.has_colors()) {
      for (size_t k = 0; k < 3; ++k) {
        rgb[k] = static_cast<float>(display.colors[i][k]);
      }
    }
    api::AppendFloatPoint(bytes, api::FloatCloudLayout::kXyzRgb,
                          {static_cast<float>(p.x()), static_cast<float>(p.y()),
                           static_cast<float>(p.z())},
                          rgb);
  }
  return api::Json{{"frame", scene.frame},
                   {"encoding", "xyzrgb32"},
                   {"count", display.size()},
                   {"data", api::Base64Encode(bytes)}};
}

}  // namespace engram::server::wire
