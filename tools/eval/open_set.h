// The open-set study: how well the category model says "I don't know".
//
// Each split teaches a random part of the categories (`teach_views` views
// each, from a random part of their instances) and asks about views of
// the taught categories' other instances and of the untaught categories.
// Reported (docs/evaluation.md, "Open set"): the AUROC of the known/unknown
// decision's score, the rate of untaught objects answered Unknown and the
// accuracy on taught ones at the operating point, beside the closed-set
// accuracy (no Unknown answers), and the reliability of the confidence
// (expected calibration error, reliability plot, AUROC of the confidence
// for right answers). Deterministic for a seed. Thread-compatible.
#ifndef ENGRAM_TOOLS_EVAL_OPEN_SET_H_
#define ENGRAM_TOOLS_EVAL_OPEN_SET_H_

#include <cstdint>
#include <string>
#include <vector>

#include "common/status.h"
#include "models/category_recognizer.h"
#include "tools/eval/features.h"
#include "tools/eval/learners.h"
#include "tools/eval/simulated_teacher.h"

namespace engram::eval {

struct OpenSetParams {
  uint64_t seed = 1;
  int splits = 10;
  /// Share of the categories taught in each split.
  double taught_fraction = 0.5;
  /// Views taught per taught category (0: every view of its teaching
  /// instances).
  int teach_views = 6;
  /// Share of each taught category's instances kept for the questions.
  double test_instance_fraction = 0.3;
  /// Questions per category and split.
  int test_views = 10;
  models::CategoryRule rule = models::RecognizerParams{}.rule;
  double threshold = models::RecognizerParams{}.unknown_threshold;
  bool decide_by_confidence = models::RecognizerParams{}.decide_by_confidence;
};

struct OpenSetQuery {
  int split = 0;
  ViewId view = 0;
  std::string truth;
  bool taught = false;
  models::CategoryAnswer answer;
  /// The score that grows with novelty under the rule (-z, or the ratio).
  double novelty = 0.0;
  /// Known and correct for a taught category, Unknown for an untaught one.
  bool right = false;
};

struct OpenSetResult {
  std::string learner;
  OpenSetParams params;
  std::vector<OpenSetQuery> queries;
};

/// Runs the splits. `instance_of` names each view's instance (views of one
/// instance are never split between teaching and questions). Errors: a
/// learner spec that is not naive Bayes, fewer than 2 categories with
/// views, or a category with fewer than 2 instances when it must be both
/// taught and asked (InvalidArgument).
StatusOr<OpenSetResult> RunOpenSetStudy(
    const TeacherDataset& dataset, const std::vector<std::string>& instance_of,
    const LearnerSpec& learner, const FeatureStore& shape,
    const FeatureStore* colour, const OpenSetParams& params);

/// Area under the ROC curve of `score` separating positives (true) from
/// negatives, ties counted half; 0.5 when either class is empty.
double Auroc(const std::vector<double>& score,
             const std::vector<bool>& positive);

struct ReliabilityBin {
  double lower = 0, upper = 0;
  size_t count = 0;
  double mean_confidence = 0, accuracy = 0;
};
/// Ten equal-width bins of confidence and the expected calibration error
/// (the count-weighted mean |accuracy - confidence|).
std::vector<ReliabilityBin> Reliability(const std::vector<double>& confidence,
                                        const std::vector<bool>& right,
                                        double* ece);

/// The study as Markdown (with a threshold sweep), as JSON, the ROC plot and
/// the reliability plot (SVG).
std::string OpenSetMarkdown(const std::vector<OpenSetResult>& results);
std::string OpenSetJson(const std::vector<OpenSetResult>& results);
std::string OpenSetRocSvg(const std::vector<OpenSetResult>& results,
                          const std::string& title);
std::string OpenSetReliabilitySvg(const OpenSetResult& result,
                                  const std::string& title);

}  // namespace engram::eval

#endif  // ENGRAM_TOOLS_EVAL_OPEN_SET_H_
