// SceneTracker: one robot's association of each frame's detected objects
// with its tracks, so that an object keeps its TrackID while it moves.
//
// Why: a robot names an object by TrackID in every teaching action
// (docs/design.md sections 1 and 7), so the ID must survive motion,
// occlusion for a few frames and the arrival or removal of other objects.
// Each track carries a constant-velocity estimate of its box centre (an
// alpha-beta filter: the measured centre corrects the prediction with gain
// alpha, the velocity with gain beta). Association cost of a detection and
// a track: distance from the predicted centre over `max_distance`, plus the
// relative difference of the upright box dimensions, plus the L1 difference
// of the shape descriptors (GOOD, sum 3, so at most 6) when both have one,
// each weighted; pairs beyond the gates are never matched. Pairs are taken
// greedily in ascending cost (with few objects per table this equals the
// optimal assignment except in contrived ties; docs/scenes.md). A track not
// matched for more than `max_missed` consecutive frames ends; a detection
// matched to no track starts a new one with the next ID (IDs are never
// reused).
//
// Not thread-safe: one tracker per robot, guarded by its owner.
#ifndef ENGRAM_PERCEPTION_SCENE_TRACKER_H_
#define ENGRAM_PERCEPTION_SCENE_TRACKER_H_

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "common/status.h"

namespace engram::perception {

struct TrackerParams {
  /// Largest distance between a track's predicted centre and a detection's
  /// centre for them to match, metres (a 3 cm step per frame, and twice
  /// that after a dropped frame, stays well inside it).
  double max_distance = 0.10;
  /// Largest relative difference of box dimensions (per axis, over the
  /// larger of the two) for a match.
  double max_size_change = 0.6;
  /// Largest L1 difference of shape descriptors for a match (of 6).
  double max_shape_distance = 3.0;
  /// Weights of the size and shape terms in the cost (the distance term
  /// has weight 1).
  double size_weight = 0.5;
  double shape_weight = 0.25;
  /// Alpha-beta filter gains on the centre and the velocity.
  double alpha = 0.7;
  double beta = 0.3;
  /// A track missed more than this many consecutive frames ends.
  int max_missed = 3;
};

/// OK, or InvalidArgument naming the first bad field.
Status ValidateTrackerParams(const TrackerParams& params);

/// One detected object of a frame, as the tracker sees it.
struct TrackObservation {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  /// Upright box side lengths (x >= y, z along the table normal), metres.
  Eigen::Vector3d dimensions = Eigen::Vector3d::Zero();
  /// Shape descriptor (GOOD); empty when not computed.
  std::vector<float> shape;
};

struct Track {
  int64_t id = 0;
  /// Filtered centre and velocity (metres, metres per frame).
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  Eigen::Vector3d dimensions = Eigen::Vector3d::Zero();
  std::vector<float> shape;
  int64_t first_frame = 0;
  int64_t last_frame = 0;
  /// Consecutive frames without a detection (0 when seen this frame).
  int missed = 0;
  /// Frames in which it was detected.
  int64_t hits = 0;
};

struct TrackerUpdate {
  int64_t frame = 0;
  /// For each observation, in order, the ID of its track.
  std::vector<int64_t> track_ids;
  /// Tracks started and ended by this frame.
  std::vector<int64_t> created;
  std::vector<int64_t> ended;
};

class SceneTracker {
 public:
  /// @pre ValidateTrackerParams(params) is OK (checked: KS_CHECK).
  explicit SceneTracker(const TrackerParams& params = {});

  /// Advances one frame: predicts every track, associates `observations`,
  /// corrects the matched tracks, starts tracks for the unmatched
  /// observations and ends the tracks missed too long. InvalidArgument
  /// naming "/objects/<i>" for a non-finite centre or dimensions (nothing
  /// changes then).
  StatusOr<TrackerUpdate> Update(
      const std::vector<TrackObservation>& observations);

  /// The association cost of `observation` with `track`, or a negative
  /// value when a gate refuses the pair. Exposed for tests.
  double Cost(const Track& track, const TrackObservation& observation) const;

  /// Active tracks (including those missed up to max_missed frames),
  /// ascending ID.
  const std::vector<Track>& tracks() const { return tracks_; }
  /// Frames processed so far (the last frame's number; 0 before the first).
  int64_t frame() const { return frame_; }

 private:
  TrackerParams params_;
  std::vector<Track> tracks_;
  int64_t frame_ = 0;
  int64_t next_id_ = 1;
};

}  // namespace engram::perception

#endif  // ENGRAM_PERCEPTION_SCENE_TRACKER_H_
