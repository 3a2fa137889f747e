// The measurement behind the affordance memory's Unknown threshold
// (docs/design.md section 5): how far, in table-frame GOOD, a view is from the
// nearest stored view of its own affordance and of another one, and which
// threshold best separates "answer" from "say Unknown".
//
// Each split (seeded) takes half the categories of an `engram datagen`
// dataset as familiar and stores half of their instances (every view, every
// pose) in memory; the queries are the other instances of the familiar
// categories (novel objects of known kinds, which should be answered) and
// every view of the other categories (novel kinds, for which a wrong
// affordance is the error Unknown exists to prevent). A decision is right
// when the answer is the true affordance, or when it is Unknown and the
// nearest neighbour's affordance would have been wrong. The recommended
// threshold maximises the mean of the two query sets' decision accuracy,
// averaged over the splits. The study is run twice per split: with every
// view of the stored instances in memory, and with one view per stored
// (instance, pose), as the paper's teacher gives; in both it sweeps a fixed
// threshold and the relative rule (a factor times the memory's spread, the
// median distance from a stored view to the nearest stored view of another
// affordance), so that a rule holding in both regimes can be chosen.
// Thread-compatible.
#ifndef ENGRAM_TOOLS_EVAL_AFFORDANCE_THRESHOLD_H_
#define ENGRAM_TOOLS_EVAL_AFFORDANCE_THRESHOLD_H_

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "common/status.h"
#include "perception/good.h"

namespace engram::eval {

struct AffordanceStudyParams {
  uint64_t seed = 1;
  int splits = 10;
  int threads = 1;
  perception::GoodParams good;
  /// Candidate thresholds (Euclidean distance); empty = 0.02 to 1.50 in
  /// steps of 0.02.
  std::vector<double> thresholds;
  /// Candidate factors of the relative rule (models::UnknownRule::
  /// kRelativeToSpread); empty = 0.05 to 4.00 in steps of 0.05.
  std::vector<double> relative_factors;
  std::function<void(size_t, size_t)> progress;
};

struct AffordanceStudy {
  double recommended_threshold = 0;
  /// Human-readable tables, and the same figures as JSON.
  std::string markdown;
  std::string json;
};

/// Runs the study on `root` (an `engram datagen` view dataset: each .pcd
/// has a .json beside it with "affordance", "instance" and "table_normal").
/// InvalidArgument for bad params, a view without usable ground truth (the
/// message names the file), or fewer than 4 categories.
StatusOr<AffordanceStudy> RunAffordanceStudy(
    const std::string& root, const AffordanceStudyParams& params);

}  // namespace engram::eval

#endif  // ENGRAM_TOOLS_EVAL_AFFORDANCE_THRESHOLD_H_
