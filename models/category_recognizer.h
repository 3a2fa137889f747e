// CategoryRecognizer: the category answer a robot can act on. Naive Bayes
// over GOOD (CategoryModel), optionally joined by a colour histogram, with
// an open-set decision ("this is none of the taught categories") and a
// confidence that is the measured probability that the answer is right
// (docs/models.md, "Unknown and confidence").
//
// The open-set rule. For a query x and a category k, let s_k(x) be the data
// log-likelihood of x under k (no prior) per unit of mass: the mean log
// probability of x's bins. Each category keeps the leave-one-out s of (a
// sample of) its own taught views: their mean m_k and spread sd_k, shrunk
// towards the spread pooled over all categories when k has few views. The
// novelty of x is z = (s_w(x) - m_w) / sd_w for the winning category w:
// how far below w's own views x lies, in w's own units, so that the rule
// holds whether a category is tight or broad and however many categories
// there are. Unknown when z < -unknown_threshold. A second rule, the L1
// distance to the nearest taught view of w relative to the leave-one-out
// nearest-view distances of w's views, is kept for comparison
// (CategoryRule::kNearestView).
//
// The confidence. UpdateCalibration replays the stored views: each sampled
// view is asked once with itself left out (a taught object: right when
// known and of its category) and once with its whole category left out (an
// untaught object: right when Unknown). Two logistic curves are fitted on
// those answers, one for known answers (on z and the margin between the
// best two categories) and one for Unknown answers (on z); the confidence
// of an answer is its curve's value. It needs no data beyond what was
// taught, and it means the probability of being right for a robot that
// meets taught and untaught objects equally often.
//
// Deterministic: the same teaches in the same order give bit-identical
// answers. Thread-compatible: const methods may run concurrently (the first
// Classify after a change refits the statistics under an internal lock, so
// a bulk of teaches pays for one refit); Teach and Forget need exclusive
// access.
#ifndef ENGRAM_MODELS_CATEGORY_RECOGNIZER_H_
#define ENGRAM_MODELS_CATEGORY_RECOGNIZER_H_

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <vector>

#include "common/status.h"
#include "models/category_model.h"

namespace engram::models {

/// The category answer for an object that is none of the taught ones.
inline constexpr const char* kUnknownCategory = "Unknown";

enum class CategoryRule {
  /// z of the winning category's leave-one-out likelihoods.
  kRelativeLikelihood,
  /// Nearest taught view of the winner, relative to its views' own (the
  /// default).
  kNearestView,
  /// Closed set: always a taught category.
  kNone,
};

/// "relative_likelihood", "nearest_view", "none".
std::string_view CategoryRuleName(CategoryRule rule);
/// Parses CategoryRuleName's names; InvalidArgument otherwise.
StatusOr<CategoryRule> ParseCategoryRule(std::string_view name);

struct RecognizerParams {
  /// Naive Bayes over the shape descriptor.
  CategoryModelParams shape;
  /// Mass of the colour histogram in the joint likelihood, beside the
  /// shape's 3 x scaled_mass (0: colour is not used even when given).
  double colour_mass = 0.0;
  /// The open-set rule and its threshold, chosen by the open-set study
  /// (docs/evaluation.md, "Open set").
  CategoryRule rule = CategoryRule::kNearestView;
  /// kRelativeLikelihood: Unknown when z < -threshold; kNearestView:
  /// Unknown when the distance ratio > threshold.
  double unknown_threshold = 2.25;
  /// true: answer Unknown when that answer is more probably right than the
  /// nearest category, by the confidence curves (the threshold is then
  /// unused); false (the default, by the open-set study): by the threshold.
  bool decide_by_confidence = false;
  /// The pooled spread counts as this many views of a category's own.
  double shrinkage_views = 4.0;
  /// Own views sampled per category for its leave-one-out statistics.
  size_t own_view_sample = 48;
  /// Views replayed by UpdateCalibration (evenly spaced over all views).
  size_t calibration_sample = 600;
};

/// OK, or InvalidArgument naming the field.
Status ValidateParams(const RecognizerParams& params);

/// One view as the recognizer sees it.
struct ViewFeatures {
  /// GOOD's histogram and points used (CategoryModel::Teach's arguments).
  std::vector<float> shape;
  size_t points_used = 0;
  /// The colour histogram (sums to 1), or empty for a cloud without colour.
  std::vector<float> colour;
};

struct CategoryAnswer {
  /// False: the object is none of the taught categories.
  bool known = false;
  /// The nearest category when known, else kUnknownCategory.
  std::string category;
  /// The best category even when Unknown.
  std::string nearest;
  /// The probability that this answer is right, in [0, 1].
  double confidence = 0.0;
  /// The rule's score, growing with novelty: -likelihood_z, or
  /// nearest_view_ratio.
  double novelty = 0.0;
  /// The open-set rule's statistics for `nearest`: z of the likelihood
  /// rule, the nearest-view distance ratio, and the margin (per unit mass)
  /// between the best two categories (0 with one category).
  double likelihood_z = 0.0;
  double nearest_view_ratio = 0.0;
  double margin = 0.0;
  /// s_w(x), and the L1 distance to w's nearest taught view (computed under
  /// kNearestView only).
  double likelihood = 0.0;
  double nearest_view_distance = 0.0;
  /// The naive Bayes scores of every category (shape and colour joined),
  /// posterior descending: the raw posterior and log-likelihoods.
  std::vector<CategoryScore> scores;
};

/// Terms of the confidence curves: 1, CategoryAnswer's novelty and margin
/// (each clipped).
inline constexpr size_t kCurveTerms = 3;

/// The fitted confidence curves and what they were fitted on.
struct Calibration {
  /// P(right | known answer) = sigmoid(w . terms).
  std::array<double, kCurveTerms> known{};
  /// P(right | Unknown answer) = sigmoid(w . terms).
  std::array<double, kCurveTerms> unknown{};
  /// Replayed answers behind each curve (0: the default curve is in use).
  size_t known_examples = 0;
  size_t unknown_examples = 0;
  /// Views in the model at the last fit.
  size_t fitted_views = 0;
  size_t fitted_categories = 0;
};

class CategoryRecognizer {
 public:
  explicit CategoryRecognizer(RecognizerParams params = {});

  /// Adds one view to `category` (teach and correct are the same update).
  /// InvalidArgument (nothing changes) as CategoryModel::Teach, or for a
  /// colour histogram whose length differs from the first one taught.
  Status Teach(const std::string& category, const ViewFeatures& view);
  /// Removes the category and its views. NotFound if unknown.
  Status Forget(const std::string& category);
  /// Refreshes the leave-one-out statistics of the categories that changed
  /// and refits the confidence curves, if anything changed since the last
  /// refit, so that both depend on what is taught now only (not on when
  /// earlier refits ran). Classify does it when needed; calling it after a
  /// change moves the cost there. O(changed categories x 48 x 256 x length)
  /// plus O(calibration_sample x (categories + 256) x length).
  void UpdateCalibration() const;

  /// The answer for `view`. FailedPrecondition when nothing is taught;
  /// InvalidArgument for a bad descriptor.
  StatusOr<CategoryAnswer> Classify(const ViewFeatures& view) const;

  const CategoryModel& shape_model() const { return shape_; }
  const RecognizerParams& params() const { return params_; }
  const Calibration& calibration() const {
    UpdateCalibration();
    return calibration_;
  }
  std::vector<std::string> Categories() const { return shape_.Categories(); }
  size_t ViewCount(const std::string& category) const {
    return shape_.ViewCount(category);
  }
  size_t TotalViews() const { return shape_.TotalViews(); }
  /// The colour histogram length in use (0 before a coloured view).
  size_t colour_length() const { return colour_length_; }

 private:
  struct OwnStats {
    // Leave-one-out per-mass likelihood of the sampled own views.
    double mean = 0.0, variance = 0.0;
    // Mean in-sample likelihood of the same views less `mean`: how much a
    // view's own presence flatters it.
    double in_sample_gap = 0.0;
    // Median leave-one-out nearest-view L1 distance.
    double nearest_median = 0.0;
    size_t samples = 0;
    bool fresh = false;
  };
  struct Scored {
    // Per category (shape model's category order): data log-likelihood
    // (no prior) and its mass.
    std::vector<std::string> names;
    std::vector<double> data_ll;
    double mass = 0.0;
    // The shape model's own answer, and whether colour joined it.
    Classification shape;
    bool colour_used = false;
  };

  // Data log-likelihoods of `v` under every category, shape and colour.
  StatusOr<Scored> Score(const ViewFeatures& v) const;
  // The contribution vectors of stored view `i`.
  void Contributions(size_t i, std::vector<double>& shape,
                     std::vector<double>& colour) const;
  // Leave-one-out data log-likelihood of stored view `i` under its own
  // category, and the mass it was computed over.
  double LeaveOneOut(size_t i, double& mass) const;
  // L1 distance between a query and stored view `i` (shape, and colour
  // weighted by its mass share when both have it).
  double Distance(const ViewFeatures& q, size_t i) const;
  void RefreshOwnStats(const std::string& category) const;
  void FitCalibration() const;
  // Up to kNearestSample of the category's views, evenly spaced: the views
  // the nearest-view distance is taken over, so that its cost is bounded.
  std::vector<size_t> NearestSet(const std::string& category) const;
  // z, the nearest-view ratio and the decision for category `w`.
  void Judge(const ViewFeatures& v, const std::string& w, double s,
             size_t exclude_view, CategoryAnswer& a) const;
  double PooledSpread() const;
  double Confidence(bool known, const CategoryAnswer& a) const;

  RecognizerParams params_;
  CategoryModel shape_;
  CategoryModel colour_;
  size_t colour_length_ = 0;
  // Every taught view, in teach order; view_category_ indexes names.
  std::vector<ViewFeatures> views_;
  std::vector<std::string> view_category_;
  std::map<std::string, std::vector<size_t>, std::less<>> views_of_;
  // Refitted lazily (UpdateCalibration) under lazy_->mu.
  mutable std::map<std::string, OwnStats, std::less<>> stats_;
  mutable Calibration calibration_;
  struct Lazy {
    std::mutex mu;
    // Something changed since the last refit.
    std::atomic<bool> stale{false};
  };
  std::unique_ptr<Lazy> lazy_ = std::make_unique<Lazy>();
};

}  // namespace engram::models

#endif  // ENGRAM_MODELS_CATEGORY_RECOGNIZER_H_
