// WorkingMemory: each robot's tracked objects, the world model
// (docs/design.md section 7, docs/scenes.md).
//
// Why: a robot names objects by TrackID across frames, and reads "what is on
// my table" (the paper's clear_table task) without sending anything. Per
// robot it holds the tracker, the active tracks with their latest view
// (points, box, table normal), their latest recognition (category,
// posterior, affordance), the frame counter and the latest scene cloud (for
// display), as domain values (server/knowledge_results.h,
// server/scene_results.h) that the wire layer encodes. Recognition is
// cached on the track and refreshed only when the view changed enough
// (NeedsRecognition) or the shared knowledge changed.
// Robots never see each other's memory; the knowledge (learners) is shared
// and lives in KnowledgeService. In memory only: a restart forgets the
// tracks (a robot re-sends its scene at 30 Hz), not the knowledge. A robot
// that has posted no scene for `forget_after` is forgotten with its memory
// (a robot name costs what its scenes hold, up to the point limit each, and
// any robot token may name a new one).
//
// Epochs: a robot's TrackIDs mean something only in the memory that gave
// them. Each RobotMemory carries an epoch, "<process>.<n>": <process> is
// this WorkingMemory's own, drawn once when it is made (the start time in
// Unix seconds, 8 hex digits, then 64 bits of std::random_device, 16 hex
// digits), so that no two engramd processes, replicas of one fleet or one
// replica before and after a restart, share one; <n> counts the robot
// memories this WorkingMemory has made (1, 2, ...), so that a robot that is
// forgotten and comes back gets a new epoch too. A robot that sends an
// epoch back with a TrackID learns that its tracks are gone instead of
// acting on another track of the same number (docs/fleet.md).
//
// Thread-safety: WorkingMemory's map is guarded by its own mutex; each
// RobotMemory is guarded by its `mu`, which callers hold while they read or
// change it, so robots never wait for each other.
#ifndef ENGRAM_SERVER_WORKING_MEMORY_H_
#define ENGRAM_SERVER_WORKING_MEMORY_H_

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "perception/oriented_box.h"
#include "perception/point_cloud.h"
#include "perception/scene_tracker.h"
#include "server/knowledge_results.h"
#include "server/scene_results.h"

namespace engram::server {

/// When a track's cached recognition is recomputed.
struct RefreshParams {
  /// The box centre moved more than this since the last recognition,
  /// metres.
  double min_move = 0.03;
  /// The box turned more than this about any axis, degrees.
  double min_turn_deg = 15.0;
  /// The point count changed by more than this fraction (occlusion, a new
  /// side coming into view).
  double min_points_change = 0.3;
};

struct TrackedObject {
  perception::Track track;
  /// Latest view: the object's points, its upright box and the table's up
  /// direction, in the frame `frame` of the robot's latest scene.
  perception::PointCloud view;
  perception::OrientedBox box;
  Eigen::Vector3d table_normal = Eigen::Vector3d::UnitZ();
  std::string frame = "world";
  /// Indices of the view's points in the latest scene (empty when the track
  /// was missed in it).
  std::vector<int> indices;

  /// The cached recognition and the view it was computed from.
  std::optional<Recognition> recognition;
  Eigen::Isometry3d recognised_pose = Eigen::Isometry3d::Identity();
  size_t recognised_points = 0;
  uint64_t recognised_generation = 0;
};

/// True when `object` has no recognition yet, the knowledge generation
/// differs from the one it was recognised with, or its view moved, turned
/// or changed size beyond `params`.
bool NeedsRecognition(const TrackedObject& object, uint64_t generation,
                      const RefreshParams& params);

struct RobotMemory {
  RobotMemory(const perception::TrackerParams& tracker_params,
              std::string epoch_in)
      : epoch(std::move(epoch_in)), tracker(tracker_params) {}

  /// This memory's epoch (see above); never changes, read without `mu`.
  const std::string epoch;

  /// Guards everything below.
  mutable std::mutex mu;
  perception::SceneTracker tracker;
  /// Active tracks by ID.
  std::map<int64_t, TrackedObject> objects;
  /// The latest scene (shared so that a display request copies no points
  /// under the lock).
  std::shared_ptr<const perception::PointCloud> scene;
  /// The latest scene thinned for display (SceneService::LatestScene),
  /// built once per frame however many consoles poll it; null until then
  /// or when it is of an older frame than the tracker's.
  std::shared_ptr<const DisplayScene> display;
  std::string scene_frame = "world";
  std::chrono::system_clock::time_point updated;
};

class WorkingMemory {
 public:
  using Clock = std::function<std::chrono::steady_clock::time_point()>;

  /// `forget_after` zero: robots are never forgotten. `clock` is the time
  /// idleness is measured in (tests pass their own).
  explicit WorkingMemory(
      const perception::TrackerParams& tracker_params = {},
      std::chrono::milliseconds forget_after = std::chrono::hours(1),
      Clock clock = std::chrono::steady_clock::now)
      : tracker_params_(tracker_params),
        forget_after_(forget_after),
        clock_(std::move(clock)),
        epoch_(NewProcessEpoch()) {}

  /// The process part of every epoch this WorkingMemory gives: 24 hex
  /// digits, the start time then 64 random bits.
  const std::string& epoch() const { return epoch_; }
  /// A new process epoch (what the constructor draws).
  static std::string NewProcessEpoch();

  /// The memory of `robot` for a scene it posts now, created empty (with a
  /// new epoch) on first use; first forgets every other robot idle for longer
  /// than forget_after. A caller's pointer keeps a forgotten robot's memory
  /// alive until it lets go.
  std::shared_ptr<RobotMemory> GetOrCreate(const std::string& robot);
  /// The memory of `robot`, or null if it has sent no scene (or was
  /// forgotten). Reading does not count as activity.
  std::shared_ptr<RobotMemory> Find(const std::string& robot) const;
  /// Robot names, sorted.
  std::vector<std::string> Robots() const;

 private:
  struct Entry {
    std::shared_ptr<RobotMemory> memory;
    std::chrono::steady_clock::time_point last_scene;
  };

  perception::TrackerParams tracker_params_;
  std::chrono::milliseconds forget_after_;
  Clock clock_;
  const std::string epoch_;
  mutable std::mutex mu_;
  std::map<std::string, Entry> robots_;
  /// Robot memories made so far (the <n> of their epochs).
  uint64_t made_ = 0;
};

}  // namespace engram::server

#endif  // ENGRAM_SERVER_WORKING_MEMORY_H_
