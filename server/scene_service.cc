#include "server/scene_service.h"

#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <ctime>

#include "api/base64.h"
#include "api/float_cloud_codec.h"
#include "perception/cloud_io.h"
#include "server/cloud_decode.h"
#include "server/wire_knowledge.h"

namespace engram::server {
namespace {

using Clock = std::chrono::steady_clock;

// CPU seconds of the calling thread, as DetectionTimings reports its
// stages, so that the stages of one answer add up on one core.
double ThreadSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) +
         1e-9 * static_cast<double>(ts.tv_nsec);
}

api::Vec3 ToVec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

std::string Rfc3339(std::chrono::system_clock::time_point t) {
  const std::time_t tt = std::chrono::system_clock::to_time_t(t);
  std::tm tm{};
  gmtime_r(&tt, &tm);
  char buf[32];
  std::strftime(buf, sizeof(buf), "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

std::string TrackName(int64_t id) { return "track " + std::to_string(id); }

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

}  // namespace

SceneService::SceneService(KnowledgeService* knowledge, SceneOptions options)
    : knowledge_(knowledge),
      options_(std::move(options)),
      memory_(options_.tracker) {}

uint64_t SceneService::KnowledgeGeneration() const {
  // Any teach, correction, deletion or import changes one of these counts;
  // the combination changes with them (a delete followed by exactly
  // compensating teaches between two frames is the blind spot).
  const KnowledgeSummary k = knowledge_->Summary();
  uint64_t h = 1469598103934665603ull;
  for (size_t v : {k.categories, k.views, k.corrections, k.affordance_instances,
                   k.grasp_templates}) {
    h = (h ^ static_cast<uint64_t>(v)) * 1099511628211ull;
  }
  return h;
}

StatusOr<api::SceneResponse> SceneService::PostScene(const std::string& robot,
                                                     std::string_view body) {
  const Clock::time_point start = Clock::now();
  const double t0 = ThreadSeconds();
  RETURN_IF_ERROR(api::ValidateName(robot, "/robot"));
  ASSIGN_OR_RETURN(api::SceneRequest request,
                   api::ParseSceneRequestBody(body, knowledge_->limits()));
  const double parse = ThreadSeconds() - t0;
  ASSIGN_OR_RETURN(api::SceneResponse out, PostScene(robot, request));
  out.timing_ms.decode += 1e3 * parse;
  out.timing_ms.total =
      1e3 * std::chrono::duration<double>(Clock::now() - start).count();
  return out;
}

StatusOr<api::SceneResponse> SceneService::PostScene(
    const std::string& robot, const api::SceneRequest& request) {
  const Clock::time_point start = Clock::now();
  RETURN_IF_ERROR(api::ValidateName(robot, "/robot"));
  api::SceneResponse out;
  out.robot = robot;
  double t = ThreadSeconds();
  auto lap = [&t] {
    const double now = ThreadSeconds();
    const double ms = 1e3 * (now - t);
    t = now;
    return ms;
  };
  ASSIGN_OR_RETURN(perception::PointCloud cloud,
                   SceneCloud(request.cloud, knowledge_->limits()));
  auto scene = std::make_shared<const perception::PointCloud>(std::move(cloud));
  out.timing_ms.decode = lap();

  perception::DetectionParams params = options_.detection;
  if (request.table_normal) {
    const api::Vec3& n = *request.table_normal;
    params.up = Eigen::Vector3d(n[0], n[1], n[2]);
  } else if (request.sensor_pose) {
    StatusOr<Eigen::Quaterniond> q =
        perception::QuaternionFromXyzw(request.sensor_pose->orientation);
    if (!q.ok()) return q.status().WithContext("/sensor_pose/orientation");
    params.up = q->toRotationMatrix().transpose() * Eigen::Vector3d::UnitZ();
  }
  if (request.viewpoint) {
    const api::Vec3& v = *request.viewpoint;
    params.viewpoint = Eigen::Vector3d(v[0], v[1], v[2]);
  }
  StatusOr<perception::SceneDetection> detection =
      perception::DetectObjects(*scene, params);
  if (!detection.ok() && detection.status().code() != StatusCode::kNotFound) {
    return detection.status().WithContext("/cloud");
  }
  if (detection.ok()) {
    const perception::DetectionTimings& dt = detection->timings;
    out.timing_ms.filter = 1e3 * dt.filter;
    out.timing_ms.plane = 1e3 * dt.plane;
    out.timing_ms.clusters = 1e3 * (dt.clusters + dt.objects);
    out.table = api::TableWire{ToVec(detection->table.normal),
                               ToVec(detection->table.pose.translation())};
  }
  lap();
  std::vector<perception::DetectedObject> detected;
  if (detection.ok()) detected = std::move(detection->objects);
  const Eigen::Vector3d up =
      detection.ok() ? detection->table.normal : Eigen::Vector3d::UnitZ();

  // The tracker's shape cue.
  perception::GoodParams shape_params;
  shape_params.bins = options_.shape_bins;
  std::vector<perception::TrackObservation> observations(detected.size());
  for (size_t i = 0; i < detected.size(); ++i) {
    observations[i].center = detected[i].box.center();
    observations[i].dimensions = detected[i].box.dimensions;
    StatusOr<perception::GoodDescriptor> good =
        perception::ComputeGood(detected[i].points, shape_params);
    if (good.ok()) observations[i].shape = std::move(good->histogram);
  }
  out.timing_ms.descriptors = lap();

  const uint64_t generation = KnowledgeGeneration();
  RobotMemory* memory = memory_.GetOrCreate(robot);
  std::lock_guard<std::mutex> lock(memory->mu);
  ASSIGN_OR_RETURN(perception::TrackerUpdate update,
                   memory->tracker.Update(observations));
  for (int64_t ended : update.ended) memory->objects.erase(ended);
  for (auto& [id, object] : memory->objects) object.indices.clear();
  for (const perception::Track& track : memory->tracker.tracks()) {
    memory->objects[track.id].track = track;
  }
  for (size_t i = 0; i < detected.size(); ++i) {
    TrackedObject& object = memory->objects[update.track_ids[i]];
    object.view = std::move(detected[i].points);
    object.box = detected[i].box;
    object.indices = std::move(detected[i].indices);
    object.table_normal = up;
    object.frame = request.cloud.cloud.frame;
    if (NeedsRecognition(object, generation, options_.refresh)) {
      StatusOr<Recognition> r = knowledge_->Recognize(
          object.view, object.frame, object.table_normal, options_.top);
      if (r.ok()) {
        object.recognition = *std::move(r);
        object.recognised_pose = object.box.pose;
        object.recognised_points = object.view.size();
        object.recognised_generation = generation;
      }
    }
  }
  out.timing_ms.recognition = lap();
  memory->scene = std::move(scene);
  memory->scene_frame = request.cloud.cloud.frame;
  memory->updated = std::chrono::system_clock::now();
  out.frame = update.frame;
  for (size_t i = 0; i < update.track_ids.size(); ++i) {
    out.objects.push_back(ToWire(memory->objects.at(update.track_ids[i]),
                                 request.include_indices));
  }
  out.timing_ms.total =
      1e3 * std::chrono::duration<double>(Clock::now() - start).count();
  return out;
}

api::SceneObjectWire SceneService::ToWire(const TrackedObject& o,
                                          bool indices) const {
  api::SceneObjectWire w;
  w.track_id = o.track.id;
  w.box.center = ToVec(o.box.center());
  w.box.dimensions = ToVec(o.box.dimensions);
  w.box.orientation =
      perception::QuaternionXyzw(Eigen::Quaterniond(o.box.pose.linear()));
  w.points = o.view.size();
  if (o.recognition) {
    w.category = o.recognition->category;
    if (w.category && !o.recognition->scores.empty()) {
      w.confidence = o.recognition->scores.front().posterior;
    }
    w.scores = wire::ToWire(o.recognition->scores);
    w.affordance = o.recognition->affordance.name;
  }
  w.first_frame = o.track.first_frame;
  w.last_frame = o.track.last_frame;
  w.missed = o.track.missed;
  if (indices)
    w.indices = std::vector<int64_t>(o.indices.begin(), o.indices.end());
  return w;
}

StatusOr<RobotMemory*> SceneService::FindRobot(const std::string& robot) const {
  RETURN_IF_ERROR(api::ValidateName(robot, "/robot"));
  RobotMemory* memory = memory_.Find(robot);
  if (memory == nullptr) {
    return NotFoundError("robot '" + robot + "' has sent no scene");
  }
  return memory;
}

StatusOr<api::ObjectListResponse> SceneService::ListObjects(
    const std::string& robot) const {
  ASSIGN_OR_RETURN(RobotMemory * memory, FindRobot(robot));
  std::lock_guard<std::mutex> lock(memory->mu);
  api::ObjectListResponse out;
  out.robot = robot;
  out.frame = memory->tracker.frame();
  for (const auto& [id, object] : memory->objects) {
    out.objects.push_back(ToWire(object, false));
  }
  return out;
}

StatusOr<api::SceneObjectWire> SceneService::GetObject(const std::string& robot,
                                                       int64_t track_id) const {
  ASSIGN_OR_RETURN(RobotMemory * memory, FindRobot(robot));
  std::lock_guard<std::mutex> lock(memory->mu);
  auto it = memory->objects.find(track_id);
  if (it == memory->objects.end()) {
    return NotFoundError("robot '" + robot + "' has no " + TrackName(track_id));
  }
  return ToWire(it->second, false);
}

namespace {

api::RobotSummaryWire Summary(const std::string& name,
                              const RobotMemory& memory) {
  std::lock_guard<std::mutex> lock(memory.mu);
  return {name, memory.tracker.frame(), memory.objects.size(),
          Rfc3339(memory.updated)};
}

}  // namespace

std::vector<api::RobotSummaryWire> SceneService::ListRobots() const {
  std::vector<api::RobotSummaryWire> out;
  for (const std::string& name : memory_.Robots()) {
    out.push_back(Summary(name, *memory_.Find(name)));
  }
  return out;
}

StatusOr<api::RobotSummaryWire> SceneService::GetRobot(
    const std::string& robot) const {
  ASSIGN_OR_RETURN(RobotMemory * memory, FindRobot(robot));
  return Summary(robot, *memory);
}

StatusOr<std::optional<api::Json>> SceneService::LatestScene(
    const std::string& robot, std::optional<int64_t> after) const {
  ASSIGN_OR_RETURN(RobotMemory * memory, FindRobot(robot));
  std::shared_ptr<const perception::PointCloud> scene;
  int64_t frame = 0;
  {
    std::lock_guard<std::mutex> lock(memory->mu);
    scene = memory->scene;
    frame = memory->tracker.frame();
    if (after && *after == frame) return std::optional<api::Json>();
    if (memory->display && memory->display_frame == frame) {
      return std::optional<api::Json>(*memory->display);
    }
  }
  perception::PointCloud display;
  if (scene && scene->is_organized()) {
    // A depth image: every k-th pixel of every k-th row, the smallest k
    // that keeps the valid points within the limit. O(pixels), where voxel
    // grids over a 640x480 scene took most of a 100 ms display request.
    size_t valid = 0;
    for (const Eigen::Vector3d& p : scene->points) valid += p.allFinite();
    size_t k = 1;
    while (valid / (k * k) > options_.display_points) ++k;
    std::vector<int> keep;
    keep.reserve(valid / (k * k) + scene->width);
    for (size_t v = 0; v < scene->height; v += k) {
      for (size_t u = 0; u < scene->width; u += k) {
        const size_t i = v * scene->width + u;
        if (scene->points[i].allFinite()) keep.push_back(static_cast<int>(i));
      }
    }
    display = perception::Select(*scene, keep);
  } else if (scene) {
    display = perception::DropNonFinite(*scene);
  }
  // Unorganized (or still too many): coarser voxels until the limit holds.
  for (double leaf = 0.004; display.size() > options_.display_points;
       leaf *= 1.5) {
    display = perception::VoxelDownsample(*scene, leaf);
  }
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
  auto answer = std::make_shared<const api::Json>(
      api::Json{{"frame", frame},
                {"encoding", "xyzrgb32"},
                {"count", display.size()},
                {"data", api::Base64Encode(bytes)}});
  {
    // Built outside the lock; a newer frame that arrived meanwhile keeps its
    // own cache slot free (its display is built on its first request).
    std::lock_guard<std::mutex> lock(memory->mu);
    if (memory->tracker.frame() == frame) {
      memory->display = answer;
      memory->display_frame = frame;
    }
  }
  return std::optional<api::Json>(*answer);
}

StatusOr<SceneService::ViewCopy> SceneService::CopyView(
    const std::string& robot, int64_t track_id) const {
  ASSIGN_OR_RETURN(RobotMemory * memory, FindRobot(robot));
  std::lock_guard<std::mutex> lock(memory->mu);
  auto it = memory->objects.find(track_id);
  if (it == memory->objects.end()) {
    return NotFoundError("robot '" + robot + "' has no " + TrackName(track_id));
  }
  return ViewCopy{it->second.view, it->second.table_normal, it->second.frame};
}

void SceneService::Refresh(const std::string& robot, int64_t track_id) {
  StatusOr<ViewCopy> view = CopyView(robot, track_id);
  if (!view.ok()) return;
  const uint64_t generation = KnowledgeGeneration();
  StatusOr<Recognition> r = knowledge_->Recognize(
      view->view, view->frame, view->table_normal, options_.top);
  if (!r.ok()) return;
  RobotMemory* memory = memory_.Find(robot);
  std::lock_guard<std::mutex> lock(memory->mu);
  auto it = memory->objects.find(track_id);
  if (it == memory->objects.end()) return;
  it->second.recognition = *std::move(r);
  it->second.recognised_pose = it->second.box.pose;
  it->second.recognised_points = it->second.view.size();
  it->second.recognised_generation = generation;
}

StatusOr<TeachViewResult> SceneService::TeachCategory(
    const std::string& robot, int64_t track_id, const std::string& category,
    bool correction, const std::string& actor) {
  ASSIGN_OR_RETURN(ViewCopy v, CopyView(robot, track_id));
  ASSIGN_OR_RETURN(
      TeachViewResult out,
      knowledge_->TeachView(category, v.view, v.frame, correction, actor));
  Refresh(robot, track_id);
  return out;
}

StatusOr<Recognition> SceneService::Recognize(const std::string& robot,
                                              int64_t track_id, int top) {
  ASSIGN_OR_RETURN(ViewCopy v, CopyView(robot, track_id));
  return knowledge_->Recognize(v.view, v.frame, v.table_normal, top);
}

StatusOr<AffordanceTeachResult> SceneService::TeachAffordance(
    const std::string& robot, int64_t track_id, const std::string& affordance,
    const std::string& actor) {
  ASSIGN_OR_RETURN(ViewCopy v, CopyView(robot, track_id));
  ASSIGN_OR_RETURN(AffordanceTeachResult out,
                   knowledge_->TeachAffordance(affordance, v.view, v.frame,
                                               v.table_normal, actor));
  Refresh(robot, track_id);
  return out;
}

StatusOr<GraspTeachResult> SceneService::TeachGrasp(
    const std::string& robot, int64_t track_id, const std::string& affordance,
    const perception::Pose& X_WG, const std::string& actor) {
  ASSIGN_OR_RETURN(ViewCopy v, CopyView(robot, track_id));
  return knowledge_->TeachGrasp(affordance, v.view, v.frame, v.table_normal,
                                X_WG, actor);
}

StatusOr<GraspPlanResult> SceneService::PlanGrasp(
    const std::string& robot, int64_t track_id,
    const std::optional<std::string>& affordance,
    const std::optional<models::Workspace>& workspace) const {
  ASSIGN_OR_RETURN(ViewCopy v, CopyView(robot, track_id));
  return knowledge_->PlanGrasp(v.view, v.frame, v.table_normal, affordance,
                               workspace);
}

}  // namespace engram::server
