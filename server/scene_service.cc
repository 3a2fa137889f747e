#include "server/scene_service.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "common/check.h"
#include "common/clock.h"
#include "common/names.h"
#include "perception/cloud_io.h"

namespace engram::server {
namespace {

using Clock = std::chrono::steady_clock;

std::string TrackName(int64_t id) { return "track " + std::to_string(id); }

}  // namespace

SceneService::SceneService(KnowledgeService* knowledge, SceneOptions options)
    : knowledge_(knowledge),
      options_(std::move(options)),
      memory_(options_.tracker, options_.forget_robots_after) {}

uint64_t SceneService::KnowledgeGeneration() const {
  // Every teach, correction, deletion and import, of this replica or
  // another, is a change of the log the learners apply in order.
  return static_cast<uint64_t>(knowledge_->applied_change());
}

StatusOr<SceneResult> SceneService::PostScene(const std::string& robot,
                                              SceneInput input) {
  const Clock::time_point start = Clock::now();
  KS_CHECK(IsValidName(robot)) << "PostScene: robot '" << robot << "'";
  SceneResult out;
  out.robot = robot;
  double t = ThreadCpuSeconds();
  auto lap = [&t] {
    const double now = ThreadCpuSeconds();
    const double ms = 1e3 * (now - t);
    t = now;
    return ms;
  };
  auto scene =
      std::make_shared<const perception::PointCloud>(std::move(input.cloud));

  perception::DetectionParams params = options_.detection;
  if (input.up) params.up = *input.up;
  if (input.viewpoint) params.viewpoint = *input.viewpoint;
  StatusOr<perception::SceneDetection> detection =
      perception::DetectObjects(*scene, params);
  if (!detection.ok() && detection.status().code() != StatusCode::kNotFound) {
    return detection.status().WithContext(kCloudInput);
  }
  if (detection.ok()) {
    const perception::DetectionTimings& dt = detection->timings;
    out.timing_ms.filter = 1e3 * dt.filter;
    out.timing_ms.plane = 1e3 * dt.plane;
    out.timing_ms.clusters = 1e3 * (dt.clusters + dt.objects);
    out.table = TableEstimate{detection->table.normal,
                              detection->table.pose.translation()};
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
  std::shared_ptr<RobotMemory> memory = memory_.GetOrCreate(robot);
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
    object.frame = input.frame;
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
  memory->scene_frame = input.frame;
  memory->updated = std::chrono::system_clock::now();
  out.epoch = memory->epoch;
  out.frame = update.frame;
  out.objects.reserve(update.track_ids.size());
  for (size_t i = 0; i < update.track_ids.size(); ++i) {
    out.objects.push_back(Snapshot(memory->objects.at(update.track_ids[i]),
                                   input.include_indices));
  }
  out.timing_ms.total =
      1e3 * std::chrono::duration<double>(Clock::now() - start).count();
  return out;
}

ObjectSnapshot SceneService::Snapshot(const TrackedObject& o, bool indices) {
  ObjectSnapshot w;
  w.track_id = o.track.id;
  w.box = o.box;
  w.points = o.view.size();
  if (o.recognition) {
    w.category = o.recognition->category;
    if (w.category) {
      w.known = o.recognition->known;
      w.nearest = o.recognition->nearest;
      w.confidence = o.recognition->confidence;
      if (!o.recognition->scores.empty()) {
        w.posterior = o.recognition->scores.front().posterior;
      }
    }
    w.scores = o.recognition->scores;
    w.affordance = o.recognition->affordance.name;
  }
  w.first_frame = o.track.first_frame;
  w.last_frame = o.track.last_frame;
  w.missed = o.track.missed;
  if (indices) w.indices = o.indices;
  return w;
}

StatusOr<std::shared_ptr<RobotMemory>> SceneService::FindRobot(
    const std::string& robot, const std::optional<std::string>& epoch) const {
  KS_CHECK(IsValidName(robot)) << "robot '" << robot << "'";
  std::shared_ptr<RobotMemory> memory = memory_.Find(robot);
  if (epoch && (memory == nullptr || memory->epoch != *epoch)) {
    const std::string current = memory == nullptr
                                    ? "none: it has sent no scene here"
                                    : "'" + memory->epoch + "'";
    return AbortedError("stale epoch: the request's epoch '" + *epoch +
                        "' is not the current epoch of robot '" + robot +
                        "' (" + current +
                        "); its tracks are gone, post a scene for new "
                        "TrackIDs");
  }
  if (memory == nullptr) {
    return NotFoundError("robot '" + robot + "' has sent no scene");
  }
  return memory;
}

StatusOr<ObjectList> SceneService::ListObjects(const std::string& robot) const {
  ASSIGN_OR_RETURN(std::shared_ptr<RobotMemory> memory, FindRobot(robot));
  std::lock_guard<std::mutex> lock(memory->mu);
  ObjectList out;
  out.robot = robot;
  out.epoch = memory->epoch;
  out.frame = memory->tracker.frame();
  for (const auto& [id, object] : memory->objects) {
    out.objects.push_back(Snapshot(object, false));
  }
  return out;
}

StatusOr<ObjectSnapshot> SceneService::GetObject(
    const std::string& robot, int64_t track_id,
    const std::optional<std::string>& epoch) const {
  ASSIGN_OR_RETURN(std::shared_ptr<RobotMemory> memory,
                   FindRobot(robot, epoch));
  std::lock_guard<std::mutex> lock(memory->mu);
  auto it = memory->objects.find(track_id);
  if (it == memory->objects.end()) {
    return NotFoundError("robot '" + robot + "' has no " + TrackName(track_id));
  }
  ObjectSnapshot out = Snapshot(it->second, false);
  out.epoch = memory->epoch;
  return out;
}

namespace {

RobotSummary Summary(const std::string& name, const RobotMemory& memory) {
  std::lock_guard<std::mutex> lock(memory.mu);
  return {name, memory.tracker.frame(), memory.objects.size(), memory.updated};
}

}  // namespace

std::vector<RobotSummary> SceneService::ListRobots() const {
  std::vector<RobotSummary> out;
  for (const std::string& name : memory_.Robots()) {
    // A robot may be forgotten between the two calls.
    if (std::shared_ptr<RobotMemory> memory = memory_.Find(name)) {
      out.push_back(Summary(name, *memory));
    }
  }
  return out;
}

StatusOr<RobotSummary> SceneService::GetRobot(const std::string& robot) const {
  ASSIGN_OR_RETURN(std::shared_ptr<RobotMemory> memory, FindRobot(robot));
  return Summary(robot, *memory);
}

StatusOr<std::shared_ptr<const DisplayScene>> SceneService::LatestScene(
    const std::string& robot, std::optional<int64_t> after) const {
  ASSIGN_OR_RETURN(std::shared_ptr<RobotMemory> memory, FindRobot(robot));
  std::shared_ptr<const perception::PointCloud> scene;
  int64_t frame = 0;
  {
    std::lock_guard<std::mutex> lock(memory->mu);
    scene = memory->scene;
    frame = memory->tracker.frame();
    if (after && *after == frame) {
      return std::shared_ptr<const DisplayScene>();
    }
    if (memory->display && memory->display->frame == frame) {
      return memory->display;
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
  auto answer = std::make_shared<const DisplayScene>(
      DisplayScene{frame, std::move(display)});
  {
    // Built outside the lock; a newer frame that arrived meanwhile keeps its
    // own cache slot free (its display is built on its first request).
    std::lock_guard<std::mutex> lock(memory->mu);
    if (memory->tracker.frame() == frame) memory->display = answer;
  }
  return answer;
}

StatusOr<SceneService::ViewCopy> SceneService::CopyView(
    const std::string& robot, int64_t track_id,
    const std::optional<std::string>& epoch) const {
  ASSIGN_OR_RETURN(std::shared_ptr<RobotMemory> memory,
                   FindRobot(robot, epoch));
  std::lock_guard<std::mutex> lock(memory->mu);
  auto it = memory->objects.find(track_id);
  if (it == memory->objects.end()) {
    return NotFoundError("robot '" + robot + "' has no " + TrackName(track_id));
  }
  return ViewCopy{it->second.view, it->second.table_normal, it->second.frame,
                  memory->epoch};
}

void SceneService::Refresh(const std::string& robot, int64_t track_id,
                           const std::string& epoch) {
  StatusOr<ViewCopy> view = CopyView(robot, track_id, epoch);
  if (!view.ok()) return;
  const uint64_t generation = KnowledgeGeneration();
  StatusOr<Recognition> r = knowledge_->Recognize(
      view->view, view->frame, view->table_normal, options_.top);
  if (!r.ok()) return;
  std::shared_ptr<RobotMemory> memory = memory_.Find(robot);
  if (memory == nullptr || memory->epoch != epoch) return;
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
    bool correction, const std::string& actor,
    const std::optional<std::string>& epoch) {
  ASSIGN_OR_RETURN(ViewCopy v, CopyView(robot, track_id, epoch));
  ASSIGN_OR_RETURN(
      TeachViewResult out,
      knowledge_->TeachView(category, v.view, v.frame, correction, actor));
  Refresh(robot, track_id, v.epoch);
  return out;
}

StatusOr<Recognition> SceneService::Recognize(
    const std::string& robot, int64_t track_id, int top,
    const std::optional<std::string>& epoch) {
  ASSIGN_OR_RETURN(ViewCopy v, CopyView(robot, track_id, epoch));
  return knowledge_->Recognize(v.view, v.frame, v.table_normal, top);
}

StatusOr<AffordanceTeachResult> SceneService::TeachAffordance(
    const std::string& robot, int64_t track_id, const std::string& affordance,
    const std::string& actor, const std::optional<std::string>& epoch) {
  ASSIGN_OR_RETURN(ViewCopy v, CopyView(robot, track_id, epoch));
  ASSIGN_OR_RETURN(AffordanceTeachResult out,
                   knowledge_->TeachAffordance(affordance, v.view, v.frame,
                                               v.table_normal, actor));
  Refresh(robot, track_id, v.epoch);
  return out;
}

StatusOr<GraspTeachResult> SceneService::TeachGrasp(
    const std::string& robot, int64_t track_id, const std::string& affordance,
    const perception::Pose& X_WG, const std::string& actor,
    const std::optional<std::string>& epoch) {
  ASSIGN_OR_RETURN(ViewCopy v, CopyView(robot, track_id, epoch));
  return knowledge_->TeachGrasp(affordance, v.view, v.frame, v.table_normal,
                                X_WG, actor);
}

StatusOr<GraspPlanResult> SceneService::PlanGrasp(
    const std::string& robot, int64_t track_id,
    const std::optional<std::string>& affordance,
    const std::optional<models::Workspace>& workspace,
    const std::optional<std::string>& epoch) const {
  ASSIGN_OR_RETURN(ViewCopy v, CopyView(robot, track_id, epoch));
  return knowledge_->PlanGrasp(v.view, v.frame, v.table_normal, affordance,
                               workspace);
}

}  // namespace engram::server
