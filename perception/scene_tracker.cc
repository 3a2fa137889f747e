#include "perception/scene_tracker.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <tuple>

#include "common/check.h"

namespace engram::perception {
namespace {

bool Finite(const Eigen::Vector3d& v) { return v.allFinite(); }

double ShapeDistance(const std::vector<float>& a, const std::vector<float>& b) {
  double d = 0.0;
  for (size_t i = 0; i < a.size(); ++i) {
    d += std::abs(static_cast<double>(a[i]) - static_cast<double>(b[i]));
  }
  return d;
}

}  // namespace

Status ValidateTrackerParams(const TrackerParams& p) {
  auto positive = [](double v) { return std::isfinite(v) && v > 0; };
  auto non_negative = [](double v) { return std::isfinite(v) && v >= 0; };
  if (!positive(p.max_distance))
    return InvalidArgumentError("max_distance: must be positive");
  if (!positive(p.max_size_change))
    return InvalidArgumentError("max_size_change: must be positive");
  if (!positive(p.max_shape_distance))
    return InvalidArgumentError("max_shape_distance: must be positive");
  if (!non_negative(p.size_weight))
    return InvalidArgumentError("size_weight: must be >= 0");
  if (!non_negative(p.shape_weight))
    return InvalidArgumentError("shape_weight: must be >= 0");
  if (!(p.alpha > 0 && p.alpha <= 1))
    return InvalidArgumentError("alpha: must be in (0, 1]");
  if (!(p.beta >= 0 && p.beta <= 1))
    return InvalidArgumentError("beta: must be in [0, 1]");
  if (p.max_missed < 0 || p.max_missed > 1000)
    return InvalidArgumentError("max_missed: must be in 0..1000");
  return OkStatus();
}

SceneTracker::SceneTracker(const TrackerParams& params) : params_(params) {
  KS_CHECK(ValidateTrackerParams(params_).ok());
}

double SceneTracker::Cost(const Track& track,
                          const TrackObservation& observation) const {
  // The prediction for this frame: missed frames extrapolate further.
  const double steps = static_cast<double>(frame_ + 1 - track.last_frame);
  const Eigen::Vector3d predicted = track.center + steps * track.velocity;
  const double distance = (observation.center - predicted).norm();
  if (distance > params_.max_distance) return -1.0;
  double size = 0.0;
  for (int i = 0; i < 3; ++i) {
    const double larger =
        std::max({track.dimensions[i], observation.dimensions[i], 1e-3});
    size = std::max(
        size,
        std::abs(track.dimensions[i] - observation.dimensions[i]) / larger);
  }
  if (size > params_.max_size_change) return -1.0;
  double shape = 0.0;
  if (!track.shape.empty() && track.shape.size() == observation.shape.size()) {
    shape = ShapeDistance(track.shape, observation.shape);
    if (shape > params_.max_shape_distance) return -1.0;
  }
  return distance / params_.max_distance + params_.size_weight * size +
         params_.shape_weight * shape;
}

StatusOr<TrackerUpdate> SceneTracker::Update(
    const std::vector<TrackObservation>& observations) {
  for (size_t i = 0; i < observations.size(); ++i) {
    if (!Finite(observations[i].center) ||
        !Finite(observations[i].dimensions)) {
      return InvalidArgumentError("/objects/" + std::to_string(i) +
                                  ": centre and dimensions must be finite");
    }
  }
  // Every admissible pair, cheapest first; ties by track then observation
  // so that the result is deterministic.
  std::vector<std::tuple<double, size_t, size_t>> pairs;
  for (size_t t = 0; t < tracks_.size(); ++t) {
    for (size_t o = 0; o < observations.size(); ++o) {
      const double c = Cost(tracks_[t], observations[o]);
      if (c >= 0) pairs.emplace_back(c, t, o);
    }
  }
  std::sort(pairs.begin(), pairs.end());
  std::vector<int> track_of(observations.size(), -1);
  std::vector<bool> track_used(tracks_.size(), false);
  for (const auto& [cost, t, o] : pairs) {
    if (track_used[t] || track_of[o] >= 0) continue;
    track_used[t] = true;
    track_of[o] = static_cast<int>(t);
  }

  ++frame_;
  TrackerUpdate update;
  update.frame = frame_;
  update.track_ids.resize(observations.size(), 0);
  for (size_t o = 0; o < observations.size(); ++o) {
    const TrackObservation& obs = observations[o];
    if (track_of[o] < 0) continue;
    Track& track = tracks_[static_cast<size_t>(track_of[o])];
    const double steps = static_cast<double>(frame_ - track.last_frame);
    const Eigen::Vector3d predicted = track.center + steps * track.velocity;
    const Eigen::Vector3d residual = obs.center - predicted;
    track.center = predicted + params_.alpha * residual;
    track.velocity += (params_.beta / steps) * residual;
    track.dimensions = obs.dimensions;
    if (!obs.shape.empty()) track.shape = obs.shape;
    track.last_frame = frame_;
    track.missed = 0;
    ++track.hits;
    update.track_ids[o] = track.id;
  }
  std::vector<Track> kept;
  kept.reserve(tracks_.size() + observations.size());
  for (size_t t = 0; t < tracks_.size(); ++t) {
    Track& track = tracks_[t];
    if (!track_used[t]) {
      ++track.missed;
      if (track.missed > params_.max_missed) {
        update.ended.push_back(track.id);
        continue;
      }
    }
    kept.push_back(std::move(track));
  }
  for (size_t o = 0; o < observations.size(); ++o) {
    if (track_of[o] >= 0) continue;
    Track track;
    track.id = next_id_++;
    track.center = observations[o].center;
    track.dimensions = observations[o].dimensions;
    track.shape = observations[o].shape;
    track.first_frame = frame_;
    track.last_frame = frame_;
    track.hits = 1;
    update.track_ids[o] = track.id;
    update.created.push_back(track.id);
    kept.push_back(std::move(track));
  }
  tracks_ = std::move(kept);
  return update;
}

}  // namespace engram::perception
