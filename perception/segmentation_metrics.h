// Scoring a scene segmentation against per-point ground truth.
//
// The figures of docs/evaluation.md, "Scene segmentation": each ground-truth
// object is matched to at most one predicted segment whose intersection over
// union (on point sets, the segment's table points counting against it) reaches
// a threshold (0.5); precision = matches / segments, recall = matches /
// objects, F1 their harmonic mean. Over-segmentation counts the objects that
// two or more segments lie mostly inside; under-segmentation the segments
// that hold most of two or more objects. Labels follow mOSD (see
// ../shared/data/README.md): 0 invalid, 1-9 table, 10 k + j part j of
// object k. Pure functions; thread-safe.
#ifndef ENGRAM_PERCEPTION_SEGMENTATION_METRICS_H_
#define ENGRAM_PERCEPTION_SEGMENTATION_METRICS_H_

#include <cstdint>
#include <vector>

#include "common/status.h"

namespace engram::perception {

/// What one ground-truth object is.
enum class GroundTruthUnit {
  /// All parts of object k (labels 10 k .. 10 k + 9) together.
  kObject,
  /// Each label on its own (mOSD gives disjoint parts of one occluded object
  /// different labels, for model-free methods).
  kPart,
};

struct ScoringParams {
  double iou_threshold = 0.5;
  GroundTruthUnit unit = GroundTruthUnit::kObject;
};

struct SegmentationScore {
  int objects = 0;   // ground-truth objects
  int segments = 0;  // predicted segments
  int matched = 0;   // pairs at IoU >= threshold
  int over_segmented = 0;
  int under_segmented = 0;
  /// Sum of the matched pairs' IoU (mean = sum / matched).
  double matched_iou_sum = 0.0;

  double precision() const {
    return segments == 0 ? 0.0 : static_cast<double>(matched) / segments;
  }
  double recall() const {
    return objects == 0 ? 0.0 : static_cast<double>(matched) / objects;
  }
  double f1() const {
    const double p = precision(), r = recall();
    return p + r == 0.0 ? 0.0 : 2.0 * p * r / (p + r);
  }
  /// Adds the counts of `other` (scores over several scenes pool counts).
  void Add(const SegmentationScore& other);
};

/// Scores `segments` (each a list of indices into the labelled cloud)
/// against `labels`. InvalidArgument when an index is out of range or a
/// point lies in two segments, or the threshold is not in (0, 1].
StatusOr<SegmentationScore> ScoreSegmentation(
    const std::vector<uint32_t>& labels,
    const std::vector<std::vector<int>>& segments,
    const ScoringParams& params = {});

}  // namespace engram::perception

#endif  // ENGRAM_PERCEPTION_SEGMENTATION_METRICS_H_
