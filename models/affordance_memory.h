// AffordanceMemory: instance-based grasp-affordance recognition
// (docs/design.md section 5, docs/models.md).
//
// Every taught view is kept with its table-frame GOOD (which carries the
// object's pose on the table: an upright and a toppled bottle differ) and
// its affordance label. Recognition is the exact Euclidean nearest neighbour
// over all stored instances; when even the nearest is farther than
// `unknown_threshold` the answer is "Unknown", a normal answer telling the
// robot to ask for teaching. The search is a brute-force scan written as
// dense arithmetic: every stored row is scored against the query from a
// half-precision copy (half the memory traffic of float; on CPUs with AVX2,
// FMA and F16C, otherwise a float matrix-vector product), with a rigorous
// bound on that approximation's error, and every row the bound cannot rule
// out is re-scored exactly in double. docs/models.md and docs/performance.md
// give the figures.
//
// Thread-compatible: const methods may run concurrently; anything that
// mutates needs exclusive access.
#ifndef ENGRAM_MODELS_AFFORDANCE_MEMORY_H_
#define ENGRAM_MODELS_AFFORDANCE_MEMORY_H_

#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "common/status.h"

namespace engram::models {

/// The label of a view that is too far from every stored instance.
inline constexpr const char* kUnknownAffordance = "Unknown";

/// How the distance above which a view is Unknown is set.
enum class UnknownRule {
  /// A fixed distance, `unknown_threshold`.
  kAbsolute,
  /// `relative_threshold` times the spread of the memory: the median, over
  /// the stored instances, of the distance from each to the nearest stored
  /// instance of another affordance. It scales with how far apart what has
  /// been taught lies, so it holds with one view per object as with
  /// thousands (docs/models.md). With fewer than two affordances stored
  /// there is no spread, and `unknown_threshold` is used.
  kRelativeToSpread,
};

/// "absolute", "relative_to_spread".
std::string_view UnknownRuleName(UnknownRule rule);
StatusOr<UnknownRule> ParseUnknownRule(std::string_view name);

struct AffordanceParams {
  /// Euclidean distance (on table-frame GOOD, 675 bins summing to 3) above
  /// which the nearest instance does not count, for kAbsolute (and for
  /// kRelativeToSpread while fewer than two affordances are stored). 0.20
  /// was the best fixed value with ~1,100 stored views (docs/models.md).
  double unknown_threshold = 0.2;
  /// Chosen by measurement on generated views with many and with few taught
  /// views (`engram eval --task affordance`, docs/evaluation.md).
  UnknownRule unknown_rule = UnknownRule::kRelativeToSpread;
  /// The factor of kRelativeToSpread: 1, a view is Unknown when it is
  /// farther from every stored view than stored views typically are from
  /// the nearest view of another affordance. Within 0.003 of the best
  /// decision accuracy with every view and with one view per (object, pose)
  /// stored, on two generated datasets (docs/evaluation.md, "The affordance
  /// Unknown threshold").
  double relative_threshold = 1.0;
  /// kRelativeToSpread: the spread is the median over the first
  /// `spread_sample` stored instances (in storage order; exact while the
  /// memory is no larger), each with its nearest instance of another
  /// affordance among all of them, so that a teach costs O(spread_sample x
  /// descriptor length) however large the memory grows.
  int spread_sample = 256;
  /// Score rows from the half-precision copy when the CPU has AVX2, FMA and
  /// F16C (the answer is exact either way; this only changes the speed).
  /// False forces the float matrix-vector product.
  bool half_precision_scan = true;
};

/// OK, or InvalidArgument naming the field (unknown_threshold and
/// relative_threshold must be positive and finite).
Status ValidateParams(const AffordanceParams& params);

struct AffordanceAnswer {
  /// The nearest instance's affordance, or kUnknownAffordance.
  std::string affordance;
  /// False when the answer is kUnknownAffordance.
  bool known = false;
  /// Euclidean distance to the nearest instance.
  double distance = 0.0;
  /// The threshold the distance was compared with (see UnknownRule).
  double threshold = 0.0;
  /// The nearest instance (reported even when the answer is Unknown).
  int64_t nearest_instance = -1;
  /// Its affordance (also when the answer is Unknown).
  std::string nearest_affordance;
  /// Rows re-scored exactly because the approximate scan could not rule
  /// them out (a diagnostic of the search's cost).
  size_t exact_checks = 0;
};

class AffordanceMemory {
 public:
  explicit AffordanceMemory(AffordanceParams params = {});

  /// Stores one view. `descriptor` = table-frame GOOD histogram;
  /// `instance_id` is chosen by the caller (the server uses its database row
  /// id). InvalidArgument for an empty affordance, the reserved name
  /// "Unknown", an empty descriptor, a length other than
  /// descriptor_length() once one is known, or a non-finite value;
  /// AlreadyExists if the id is in use. O(descriptor length) amortised;
  /// kRelativeToSpread adds O(spread_sample x descriptor length) to keep
  /// the sample's nearest instances of another affordance.
  Status Teach(int64_t instance_id, const std::string& affordance,
               const std::vector<float>& descriptor);

  /// The nearest stored instance (ties: the smallest instance id).
  /// FailedPrecondition when empty; InvalidArgument for a descriptor of the
  /// wrong length or with non-finite values.
  StatusOr<AffordanceAnswer> Recognize(
      const std::vector<float>& descriptor) const;

  /// NotFound if the id is unknown. O(descriptor length), plus with
  /// kRelativeToSpread an O(size() x descriptor length) rescan for each
  /// sample instance whose nearest instance of another affordance it was.
  Status ForgetInstance(int64_t instance_id);
  /// Removes every instance of `affordance`; returns how many went (costs
  /// as ForgetInstance, per instance).
  size_t ForgetAffordance(const std::string& affordance);

  /// Affordance names with their instance counts, sorted by name.
  std::vector<std::pair<std::string, size_t>> Affordances() const;
  /// Instance ids with their affordance, sorted by id.
  std::vector<std::pair<int64_t, std::string>> Instances() const;
  size_t size() const { return ids_.size(); }
  /// The length every descriptor must have; 0 while empty.
  size_t descriptor_length() const { return length_; }
  const AffordanceParams& params() const { return params_; }
  /// The distance above which Recognize answers Unknown now (see
  /// UnknownRule); unknown_threshold while empty.
  double current_threshold() const { return threshold_; }
  /// The spread of kRelativeToSpread (0 when it is undefined: fewer than
  /// two affordances, or kAbsolute).
  double spread() const { return spread_; }

 private:
  void RemoveRow(size_t row);
  // kRelativeToSpread: the nearest instance of another affordance of `row`,
  // from scratch; and the spread and threshold from those.
  void RescanNearestOther(size_t row);
  void UpdateThreshold();
  // After removing the instances `gone`: rescans the rows whose nearest of
  // another affordance was one of them, then UpdateThreshold.
  void RepairNearestOther(const std::vector<int64_t>& gone);
  double ExactSquaredDistance(size_t row,
                              const std::vector<float>& descriptor) const;

  AffordanceParams params_;
  size_t length_ = 0;
  // Row stride of half_rows_: length_ rounded up to 16, zero padded.
  size_t half_stride_ = 0;
  std::vector<int64_t> ids_;         // per row
  std::vector<std::string> labels_;  // per row
  // Per row: ||b||^2 of the exact values, ||b~|| of the half-precision copy
  // and ||b - b~|| (infinite when a value does not fit a half).
  std::vector<double> squared_norms_;
  std::vector<double> half_norms_;
  std::vector<double> half_errors_;
  std::map<int64_t, size_t> row_of_;
  // Per row (kRelativeToSpread only): squared distance to, and id of, the
  // nearest instance of another affordance (inf and -1 when none).
  std::vector<double> nearest_other_sq_;
  std::vector<int64_t> nearest_other_id_;
  double spread_ = 0.0;
  double threshold_ = 0.0;
  // Row-major exact values (the answer, and the fallback scan).
  std::vector<float> rows_;
  // Row-major IEEE half-precision copy: half the bytes to stream per query.
  std::vector<uint16_t> half_rows_;
};

}  // namespace engram::models

#endif  // ENGRAM_MODELS_AFFORDANCE_MEMORY_H_
