#include "perception/segmentation_metrics.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <tuple>

namespace engram::perception {

void SegmentationScore::Add(const SegmentationScore& other) {
  objects += other.objects;
  segments += other.segments;
  matched += other.matched;
  over_segmented += other.over_segmented;
  under_segmented += other.under_segmented;
  matched_iou_sum += other.matched_iou_sum;
}

StatusOr<SegmentationScore> ScoreSegmentation(
    const std::vector<uint32_t>& labels,
    const std::vector<std::vector<int>>& segments,
    const ScoringParams& params) {
  if (!(params.iou_threshold > 0.0 && params.iou_threshold <= 1.0)) {
    return InvalidArgumentError("iou_threshold: must be in (0, 1]");
  }
  auto object_of = [&](uint32_t label) -> int64_t {
    if (label < 10) return -1;
    return params.unit == GroundTruthUnit::kObject ? label / 10 : label;
  };
  std::map<int64_t, size_t> object_size;
  for (uint32_t l : labels) {
    const int64_t o = object_of(l);
    if (o >= 0) ++object_size[o];
  }
  std::vector<char> taken(labels.size(), 0);
  // overlap[(segment, object)] = shared points.
  std::map<std::pair<size_t, int64_t>, size_t> overlap;
  for (size_t s = 0; s < segments.size(); ++s) {
    for (int i : segments[s]) {
      if (i < 0 || static_cast<size_t>(i) >= labels.size()) {
        return InvalidArgumentError("segments[" + std::to_string(s) +
                                    "]: index " + std::to_string(i) +
                                    " out of range");
      }
      const size_t k = static_cast<size_t>(i);
      if (taken[k]) {
        return InvalidArgumentError("segments[" + std::to_string(s) +
                                    "]: point " + std::to_string(i) +
                                    " is in two segments");
      }
      taken[k] = 1;
      const int64_t o = object_of(labels[k]);
      if (o >= 0) ++overlap[{s, o}];
    }
  }
  SegmentationScore score;
  score.objects = static_cast<int>(object_size.size());
  score.segments = static_cast<int>(segments.size());
  // Candidate pairs by IoU, best first; one-to-one.
  std::vector<std::tuple<double, size_t, int64_t>> pairs;
  std::map<int64_t, int> inside_object;  // segments mostly inside an object
  std::vector<int> objects_held(segments.size(), 0);
  for (const auto& [key, shared] : overlap) {
    const auto [s, o] = key;
    const double seg = static_cast<double>(segments[s].size());
    const double obj = static_cast<double>(object_size[o]);
    const double inter = static_cast<double>(shared);
    const double iou = inter / (seg + obj - inter);
    if (iou >= params.iou_threshold) pairs.emplace_back(iou, s, o);
    if (2.0 * inter > seg) ++inside_object[o];
    if (2.0 * inter > obj) ++objects_held[s];
  }
  std::sort(pairs.begin(), pairs.end(), [](const auto& a, const auto& b) {
    if (std::get<0>(a) != std::get<0>(b))
      return std::get<0>(a) > std::get<0>(b);
    return std::make_pair(std::get<1>(a), std::get<2>(a)) <
           std::make_pair(std::get<1>(b), std::get<2>(b));
  });
  std::vector<char> segment_used(segments.size(), 0);
  std::map<int64_t, char> object_used;
  for (const auto& [iou, s, o] : pairs) {
    if (segment_used[s] || object_used[o]) continue;
    segment_used[s] = 1;
    object_used[o] = 1;
    ++score.matched;
    score.matched_iou_sum += iou;
  }
  for (const auto& [o, n] : inside_object) {
    if (n >= 2) ++score.over_segmented;
  }
  for (int n : objects_held) {
    if (n >= 2) ++score.under_segmented;
  }
  return score;
}

}  // namespace engram::perception
