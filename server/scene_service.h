// SceneService: the scene use cases (docs/design.md sections 1 and 7,
// docs/scenes.md), beside KnowledgeService.
//
// A robot posts what its camera sees; the service detects the table and the
// objects on it (perception::DetectObjects), associates them with the
// robot's tracks (perception::SceneTracker) in its working memory, and
// recognises category and affordance once per track, again only when the
// view changed enough or the shared knowledge changed. Every teaching action
// can then name an object by TrackID: it uses the track's latest view and
// calls KnowledgeService, so what one robot teaches is durable and every
// robot recognises it; tracks stay per robot.
//
// It takes and answers domain values (server/scene_results.h); the wire
// layer (server/wire_scene.h) decodes the requests and encodes the
// answers.
//
// Epochs (server/working_memory.h): every answer about a robot's tracks
// names the epoch of its working memory. The by-TrackID use cases take the
// epoch the robot last saw, optionally: when given and it is not the
// current one (this process was restarted, another replica answers now, or
// the robot was forgotten), they fail with Aborted "stale epoch: ..."
// naming both (HTTP 409), before looking the track up; without one they act
// on whatever track has the number now.
//
// Thread-safe: robots are independent (one mutex each, held for the whole
// processing of that robot's scene or teaching action); the knowledge
// service has its own locking.
#ifndef ENGRAM_SERVER_SCENE_SERVICE_H_
#define ENGRAM_SERVER_SCENE_SERVICE_H_

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "common/status.h"
#include "models/grasp_memory.h"
#include "perception/detection.h"
#include "perception/good.h"
#include "perception/pose.h"
#include "perception/scene_tracker.h"
#include "server/knowledge_service.h"
#include "server/scene_results.h"
#include "server/working_memory.h"

namespace engram::server {

struct SceneOptions {
  perception::DetectionParams detection;
  perception::TrackerParams tracker;
  RefreshParams refresh;
  /// GOOD of each detection, the tracker's shape cue (bins 5: 75 values,
  /// enough to tell a mug from a box and cheap).
  int shape_bins = 5;
  /// GET .../scene answers at most this many points (pixel stride for an
  /// organized scene, voxel grid otherwise).
  size_t display_points = 60'000;
  /// Categories listed in each object's scores.
  int top = 5;
  /// A robot that has posted no scene for this long is forgotten, tracks
  /// and scenes freed (its next scene starts new tracks); zero: never.
  std::chrono::milliseconds forget_robots_after = std::chrono::hours(1);
};

// Robot names, like the knowledge service's names, are valid by the rule
// of common/names.h (a precondition of every use case, KS_CHECKed): the
// wire layer checks them once per request (server/wire_scene.h).
class SceneService {
 public:
  /// @pre knowledge outlives the service.
  explicit SceneService(KnowledgeService* knowledge, SceneOptions options = {});

  /// POST /v1/robots/{robot}/scenes: detects, tracks, recognises. A scene
  /// where detection finds no table is answered with no table and no
  /// objects (the robot's tracks count a missed frame); InvalidArgument
  /// "cloud: ..." (kCloudInput) when detection rejects the cloud. The answer's
  /// timings cover detection, descriptors and recognition; its decode time is
  /// the caller's to fill.
  StatusOr<SceneResult> PostScene(const std::string& robot, SceneInput input);

  /// The robot's world model. NotFound when the robot has sent no scene.
  StatusOr<ObjectList> ListObjects(const std::string& robot) const;
  /// One tracked object, with its epoch; Aborted for a stale `epoch`, then
  /// NotFound naming the robot or the track.
  StatusOr<ObjectSnapshot> GetObject(
      const std::string& robot, int64_t track_id,
      const std::optional<std::string>& epoch = std::nullopt) const;
  /// Every robot that has sent a scene, sorted by name.
  std::vector<RobotSummary> ListRobots() const;
  /// One robot's summary; NotFound when it has sent no scene.
  StatusOr<RobotSummary> GetRobot(const std::string& robot) const;
  /// The latest scene for display (shared: built once per frame however
  /// many consoles poll it), or null when `after` is the latest frame.
  /// NotFound when the robot has sent no scene.
  StatusOr<std::shared_ptr<const DisplayScene>> LatestScene(
      const std::string& robot, std::optional<int64_t> after) const;

  /// By TrackID, each with the track's latest view. Errors: Aborted for a
  /// stale `epoch`, NotFound for an unknown robot or track, then those of
  /// the KnowledgeService call, whose preconditions hold for the names here
  /// too.
  StatusOr<TeachViewResult> TeachCategory(
      const std::string& robot, int64_t track_id, const std::string& category,
      bool correction, const std::string& actor,
      const std::optional<std::string>& epoch = std::nullopt);
  StatusOr<Recognition> Recognize(
      const std::string& robot, int64_t track_id, int top,
      const std::optional<std::string>& epoch = std::nullopt);
  StatusOr<AffordanceTeachResult> TeachAffordance(
      const std::string& robot, int64_t track_id, const std::string& affordance,
      const std::string& actor,
      const std::optional<std::string>& epoch = std::nullopt);
  /// X_WG in the frame of the robot's scene cloud.
  StatusOr<GraspTeachResult> TeachGrasp(
      const std::string& robot, int64_t track_id, const std::string& affordance,
      const perception::Pose& X_WG, const std::string& actor,
      const std::optional<std::string>& epoch = std::nullopt);
  StatusOr<GraspPlanResult> PlanGrasp(
      const std::string& robot, int64_t track_id,
      const std::optional<std::string>& affordance,
      const std::optional<models::Workspace>& workspace,
      const std::optional<std::string>& epoch = std::nullopt) const;

  /// The process part of every epoch this service gives
  /// (WorkingMemory::epoch).
  const std::string& process_epoch() const { return memory_.epoch(); }

 private:
  struct ViewCopy {
    perception::PointCloud view;
    Eigen::Vector3d table_normal;
    std::string frame;
    std::string epoch;
  };
  StatusOr<ViewCopy> CopyView(const std::string& robot, int64_t track_id,
                              const std::optional<std::string>& epoch) const;
  // Recognises the track again now (after a teach through it), if the
  // robot's memory is still that of `epoch`.
  void Refresh(const std::string& robot, int64_t track_id,
               const std::string& epoch);
  uint64_t KnowledgeGeneration() const;
  static ObjectSnapshot Snapshot(const TrackedObject& o, bool indices);
  // The robot's memory: Aborted for an `epoch` that is not its, then
  // NotFound when it has sent no scene.
  StatusOr<std::shared_ptr<RobotMemory>> FindRobot(
      const std::string& robot,
      const std::optional<std::string>& epoch = std::nullopt) const;

  KnowledgeService* knowledge_;
  SceneOptions options_;
  mutable WorkingMemory memory_;
};

}  // namespace engram::server

#endif  // ENGRAM_SERVER_SCENE_SERVICE_H_
