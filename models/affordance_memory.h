// AffordanceMemory: instance-based grasp-affordance recognition
// (../shared/SPEC.md section 5).
//
// Every taught view is kept with its table-frame GOOD (which carries the
// object's pose on the table: an upright and a toppled bottle differ) and
// its affordance label. Recognition is the exact Euclidean nearest neighbour
// over all stored instances; when even the nearest is farther than
// `unknown_threshold` the answer is "Unknown", a normal answer telling the
// robot to ask for teaching. Instances live in one dense float matrix (a row
// each), so a query is a few matrix-vector products; docs/models.md and
// docs/performance.md give the figures.
//
// Thread-compatible: const methods may run concurrently; anything that
// mutates needs exclusive access.
#ifndef ENGRAM_MODELS_AFFORDANCE_MEMORY_H_
#define ENGRAM_MODELS_AFFORDANCE_MEMORY_H_

#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "common/status.h"

namespace engram::models {

/// The label of a view that is too far from every stored instance.
inline constexpr const char* kUnknownAffordance = "Unknown";

struct AffordanceParams {
  /// Euclidean distance (on table-frame GOOD, 675 bins summing to 3) above
  /// which the nearest instance does not count. Chosen by measurement on
  /// generated views; docs/models.md gives the figures.
  double unknown_threshold = 0.5;
};

/// OK, or InvalidArgument naming the field (unknown_threshold must be
/// positive and finite).
Status ValidateParams(const AffordanceParams& params);

struct AffordanceAnswer {
  /// The nearest instance's affordance, or kUnknownAffordance.
  std::string affordance;
  /// False when the answer is kUnknownAffordance.
  bool known = false;
  /// Euclidean distance to the nearest instance.
  double distance = 0.0;
  /// The nearest instance (reported even when the answer is Unknown).
  int64_t nearest_instance = -1;
  /// Its affordance (also when the answer is Unknown).
  std::string nearest_affordance;
};

class AffordanceMemory {
 public:
  explicit AffordanceMemory(AffordanceParams params = {});

  /// Stores one view. `descriptor` = table-frame GOOD histogram;
  /// `instance_id` is chosen by the caller (the server uses its database row
  /// id). InvalidArgument for an empty affordance, the reserved name
  /// "Unknown", an empty descriptor, a length other than
  /// descriptor_length() once one is known, or a non-finite value;
  /// AlreadyExists if the id is in use. O(descriptor length) amortised.
  Status Teach(int64_t instance_id, const std::string& affordance,
               const std::vector<float>& descriptor);

  /// The nearest stored instance (ties: the smallest instance id).
  /// FailedPrecondition when empty; InvalidArgument for a descriptor of the
  /// wrong length or with non-finite values.
  StatusOr<AffordanceAnswer> Recognize(
      const std::vector<float>& descriptor) const;

  /// NotFound if the id is unknown. O(descriptor length).
  Status ForgetInstance(int64_t instance_id);
  /// Removes every instance of `affordance`; returns how many went.
  size_t ForgetAffordance(const std::string& affordance);

  /// Affordance names with their instance counts, sorted by name.
  std::vector<std::pair<std::string, size_t>> Affordances() const;
  /// Instance ids with their affordance, sorted by id.
  std::vector<std::pair<int64_t, std::string>> Instances() const;
  size_t size() const { return ids_.size(); }
  /// The length every descriptor must have; 0 while empty.
  size_t descriptor_length() const { return length_; }
  const AffordanceParams& params() const { return params_; }

 private:
  void RemoveRow(size_t row);

  AffordanceParams params_;
  size_t length_ = 0;
  std::vector<int64_t> ids_;          // per row
  std::vector<std::string> labels_;   // per row
  std::vector<float> squared_norms_;  // per row
  std::map<int64_t, size_t> row_of_;
  // Row-major instances x length_, capacity grown geometrically.
  std::vector<float> rows_;
};

}  // namespace engram::models

#endif  // ENGRAM_MODELS_AFFORDANCE_MEMORY_H_
