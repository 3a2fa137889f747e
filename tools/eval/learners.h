// The in-process agents the simulated teacher can evaluate, over cached
// descriptors: engram's open-ended naive Bayes category model (in each of
// its count modes) and a nearest-neighbour baseline.
//
// Both keep only a reference to the FeatureStore, which must outlive them.
// Thread-compatible: one experiment drives one learner.
#ifndef ENGRAM_TOOLS_EVAL_LEARNERS_H_
#define ENGRAM_TOOLS_EVAL_LEARNERS_H_

#include <memory>
#include <string>
#include <vector>

#include "common/status.h"
#include "models/category_model.h"
#include "tools/eval/features.h"
#include "tools/eval/simulated_teacher.h"

namespace engram::eval {

/// models::CategoryModel behind the Learner interface.
class NaiveBayesLearner : public Learner {
 public:
  NaiveBayesLearner(const FeatureStore& features,
                    models::CategoryModelParams params);
  Status Teach(ViewId view, const std::string& category) override;
  StatusOr<std::string> Ask(ViewId view) override;

 private:
  const FeatureStore& features_;
  models::CategoryModel model_;
};

/// Instance-based baseline: every taught view is stored; the answer is the
/// category of the nearest stored view (Euclidean; ties go to the view
/// stored first). Memory and time grow with the views stored.
class NearestNeighbourLearner : public Learner {
 public:
  explicit NearestNeighbourLearner(const FeatureStore& features);
  Status Teach(ViewId view, const std::string& category) override;
  StatusOr<std::string> Ask(ViewId view) override;

 private:
  const FeatureStore& features_;
  std::vector<ViewId> stored_;
  std::vector<size_t> stored_category_;
  std::vector<std::string> category_names_;
};

/// A learner configuration by name: "nb" (the model's default count mode),
/// "nb-point_counts", "nb-scaled_mass" (the model's default mass) or
/// "nb-scaled_mass:MASS", "nb-normalized", or "nn".
struct LearnerSpec {
  std::string name;
  bool nearest_neighbour = false;
  models::CategoryModelParams params;
};

/// InvalidArgument for an unknown name.
StatusOr<LearnerSpec> ParseLearnerSpec(const std::string& text);

/// A fresh, empty learner of `spec` over `features`.
std::unique_ptr<Learner> MakeLearner(const LearnerSpec& spec,
                                     const FeatureStore& features);

}  // namespace engram::eval

#endif  // ENGRAM_TOOLS_EVAL_LEARNERS_H_
