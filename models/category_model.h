// CategoryModel: open-ended object category learning by naive Bayes
// (Kasaei et al. ICRA 2019; docs/design.md section 4, docs/models.md).
//
// Each category k keeps N_k (views taught) and a_k (per-bin accumulators:
// the sum of its views' bin masses). P(C_k) = N_k / N and
// P(x_i | C_k) = (a_ki + 1) / sum_j (a_kj + 1) (Laplace). Classification is
// argmax_k log P(C_k) + sum_i x_i log P(x_i | C_k), in log space, with the
// normalised posterior of every category. Categories are open-ended: a new
// one is added, a view taught or corrected, at cost O(descriptor length),
// independent of how many categories or views exist; nothing is retrained.
// The per-category log-likelihood rows are cached, so classifying is one
// matrix-vector product over all categories.
//
// Thread-compatible: const methods may run concurrently; anything that
// mutates needs exclusive access.
#ifndef ENGRAM_MODELS_CATEGORY_MODEL_H_
#define ENGRAM_MODELS_CATEGORY_MODEL_H_

#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "common/status.h"

namespace engram::models {

/// What a view contributes to the accumulators, bin by bin (a question the
/// paper leaves open; docs/evaluation.md compares the three).
enum class CountMode {
  /// (a) Raw point counts: x'_i = round(h_i * points_used), the number of
  /// points that fell into bin i of its projection (each GOOD projection
  /// sums to 1 over the points used). The paper's reading.
  kPointCounts,
  /// (b) Normalised histogram scaled to a fixed mass per projection:
  /// x'_i = h_i * scaled_mass. Equals (a) without rounding for a view of
  /// scaled_mass points, but gives every view the same weight.
  kScaledMass,
  /// (c) The normalised histogram as it is: x'_i = h_i (mass 3 per view).
  kNormalized,
};

/// "point_counts", "scaled_mass", "normalized".
std::string_view CountModeName(CountMode mode);
/// Parses CountModeName's names; InvalidArgument otherwise.
StatusOr<CountMode> ParseCountMode(std::string_view name);

/// The defaults are chosen by measurement (docs/evaluation.md, "Which count
/// mode"): scaled mass 3,000 beats point counts by +0.014 GCA (standard
/// error 0.003) with the simulated teacher on three generated datasets.
struct CategoryModelParams {
  CountMode count_mode = CountMode::kScaledMass;
  /// Mass per projection in kScaledMass mode (a little under the mean view
  /// size of the generated datasets; results plateau from 1,000 up).
  double scaled_mass = 3000.0;
};

/// OK, or InvalidArgument naming the field (scaled_mass must be positive and
/// finite).
Status ValidateParams(const CategoryModelParams& params);

struct CategoryScore {
  std::string category;
  /// Normalised posterior P(C_k | x); the scores of a Classification sum
  /// to 1.
  double posterior = 0.0;
  /// log P(C_k) + sum_i x'_i log P(x_i | C_k): the unnormalised log
  /// posterior that is maximised.
  double log_likelihood = 0.0;
};

struct Classification {
  /// The argmax (ties go to the name that sorts first).
  std::string category;
  /// Every category, posterior descending (ties by name); sums to 1.
  std::vector<CategoryScore> scores;
};

class CategoryModel {
 public:
  explicit CategoryModel(CategoryModelParams params = {});

  /// Adds one view to `category`, creating it if new (teach and correct are
  /// the same update). `descriptor` = GoodDescriptor::histogram,
  /// `points_used` = GoodDescriptor::points_used. Cost O(descriptor length).
  /// InvalidArgument (the model is unchanged) for an empty name, an empty
  /// descriptor, a length other than descriptor_length() once one is known,
  /// a negative or non-finite value, or points_used == 0 in kPointCounts
  /// mode.
  Status Teach(const std::string& category,
               const std::vector<float>& descriptor, size_t points_used);

  /// Scores `descriptor` against every category. FailedPrecondition when no
  /// category is known; InvalidArgument as Teach for a bad descriptor.
  StatusOr<Classification> Classify(const std::vector<float>& descriptor,
                                    size_t points_used) const;

  /// What a view contributes to the accumulators (x'), per the count mode:
  /// the vector Teach adds. InvalidArgument as Teach.
  StatusOr<std::vector<double>> Contribution(
      const std::vector<float>& descriptor, size_t points_used) const;

  /// sum_i x_i log P(x_i | C_k) (no prior) under the row of `category` as it
  /// would be without the contribution `removed` of one of its views (the
  /// leave-one-out likelihood of the open-set rule): P = (a_ki - r_i + 1) /
  /// sum_j (a_kj - r_j + 1). With `removed` all zeros it is the row's own
  /// data likelihood. O(length) logarithms. @pre the category is known and
  /// both vectors have descriptor_length() values.
  double LeaveOutLogLikelihood(std::string_view category,
                               const std::vector<double>& x,
                               const std::vector<double>& removed) const;

  /// Removes the category and its views. NotFound if unknown.
  Status Forget(const std::string& category);

  /// Known categories, sorted.
  std::vector<std::string> Categories() const;
  /// N_k; 0 if unknown.
  size_t ViewCount(const std::string& category) const;
  /// N.
  size_t TotalViews() const;
  /// The length every descriptor must have; 0 while the model is empty.
  size_t descriptor_length() const { return length_; }
  const CategoryModelParams& params() const { return params_; }

  /// Exact persistence: per category N_k and a_k as plain data.
  struct CategoryState {
    std::string name;
    uint64_t views = 0;
    std::vector<double> accumulators;
  };
  /// The state, sorted by name. FromState(params(), ExportState()) answers
  /// every Classify bit-identically.
  std::vector<CategoryState> ExportState() const;
  /// Rebuilds a model. InvalidArgument (naming the category) for invalid
  /// params, an empty or duplicate name, views == 0, accumulators of
  /// differing or zero length, or negative / non-finite accumulators.
  static StatusOr<CategoryModel> FromState(
      CategoryModelParams params, const std::vector<CategoryState>& state);

 private:
  // What a view contributes (x'), per count mode.
  Status ContributionInto(const std::vector<float>& descriptor,
                          size_t points_used, std::vector<double>& out) const;
  // Recomputes row `row` of the cached log-likelihoods from accumulators.
  void RefreshRow(size_t row);

  CategoryModelParams params_;
  size_t length_ = 0;
  uint64_t total_views_ = 0;
  // Row per category, in insertion order (swap-removed on Forget).
  std::vector<std::string> names_;
  std::vector<uint64_t> views_;
  std::map<std::string, size_t, std::less<>> row_of_;
  // Row-major, rows() == names_.size(), each of length_ values; capacity
  // grows geometrically so adding a category costs O(length) amortised.
  std::vector<double> accumulators_;
  std::vector<double> log_likelihood_;
};

}  // namespace engram::models

#endif  // ENGRAM_MODELS_CATEGORY_MODEL_H_
