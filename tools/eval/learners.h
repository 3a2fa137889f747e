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
#include "models/category_recognizer.h"
#include "tools/eval/features.h"
#include "tools/eval/simulated_teacher.h"

namespace engram::eval {

/// models::CategoryRecognizer (naive Bayes over the shape descriptor, with
/// colour when `colour` is given and the params weigh it) behind the
/// Learner interface. Ask answers models::kUnknownCategory when the
/// params' Unknown rule says so.
class NaiveBayesLearner : public Learner {
 public:
  NaiveBayesLearner(const FeatureStore& features,
                    models::RecognizerParams params,
                    const FeatureStore* colour = nullptr);
  /// Shape alone, closed set: the paper's learner.
  NaiveBayesLearner(const FeatureStore& features,
                    models::CategoryModelParams params)
      : NaiveBayesLearner(features, Closed(params)) {}
  Status Teach(ViewId view, const std::string& category) override;
  StatusOr<std::string> Ask(ViewId view) override;
  /// The full answer for `view`.
  StatusOr<models::CategoryAnswer> Answer(ViewId view);
  const models::CategoryRecognizer& recognizer() const { return model_; }

 private:
  static models::RecognizerParams Closed(models::CategoryModelParams shape) {
    models::RecognizerParams p;
    p.shape = shape;
    p.rule = models::CategoryRule::kNone;
    return p;
  }
  models::ViewFeatures FeaturesOf(ViewId view) const;

  const FeatureStore& features_;
  const FeatureStore* colour_;
  models::CategoryRecognizer model_;
  bool calibrated_ = false;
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
/// "nb-scaled_mass:MASS", "nb-normalized", or "nn"; a naive Bayes name may
/// end in "+colour:MASS" (the colour histogram joins with that mass).
struct LearnerSpec {
  std::string name;
  bool nearest_neighbour = false;
  models::CategoryModelParams params;
  double colour_mass = 0.0;
  /// The open-set decision: kNone (closed set, the paper's protocol) unless
  /// set; engramd's learner has its own (models::RecognizerParams).
  models::CategoryRule rule = models::CategoryRule::kNone;
  double threshold = models::RecognizerParams{}.unknown_threshold;
  bool decide_by_confidence = models::RecognizerParams{}.decide_by_confidence;
};

/// InvalidArgument for an unknown name.
StatusOr<LearnerSpec> ParseLearnerSpec(const std::string& text);

/// A fresh, empty learner of `spec` over `features` (and `colour` for a
/// learner with a colour mass).
std::unique_ptr<Learner> MakeLearner(const LearnerSpec& spec,
                                     const FeatureStore& features,
                                     const FeatureStore* colour = nullptr);

}  // namespace engram::eval

#endif  // ENGRAM_TOOLS_EVAL_LEARNERS_H_
