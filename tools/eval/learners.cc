#include "tools/eval/learners.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>

namespace engram::eval {
namespace {

Status CheckView(const FeatureStore& features, ViewId view) {
  if (view >= features.size()) {
    return InvalidArgumentError("view " + std::to_string(view) +
                                " is not in the feature store");
  }
  if (!features[view].status.ok()) {
    return FailedPreconditionError(
        "view " + std::to_string(view) +
        " has no descriptor: " + features[view].status.ToString());
  }
  return OkStatus();
}

}  // namespace

NaiveBayesLearner::NaiveBayesLearner(const FeatureStore& features,
                                     models::CategoryModelParams params)
    : features_(features), model_(params) {}

Status NaiveBayesLearner::Teach(ViewId view, const std::string& category) {
  RETURN_IF_ERROR(CheckView(features_, view));
  return model_.Teach(category, features_[view].values,
                      features_[view].points_used);
}

StatusOr<std::string> NaiveBayesLearner::Ask(ViewId view) {
  RETURN_IF_ERROR(CheckView(features_, view));
  ASSIGN_OR_RETURN(
      models::Classification c,
      model_.Classify(features_[view].values, features_[view].points_used));
  return c.category;
}

NearestNeighbourLearner::NearestNeighbourLearner(const FeatureStore& features)
    : features_(features) {}

Status NearestNeighbourLearner::Teach(ViewId view,
                                      const std::string& category) {
  RETURN_IF_ERROR(CheckView(features_, view));
  if (category.empty()) return InvalidArgumentError("category: empty name");
  if (!stored_.empty() &&
      features_[view].values.size() != features_[stored_[0]].values.size()) {
    return InvalidArgumentError("descriptor length differs from the stored");
  }
  auto it = std::find(category_names_.begin(), category_names_.end(), category);
  if (it == category_names_.end()) {
    category_names_.push_back(category);
    it = category_names_.end() - 1;
  }
  stored_.push_back(view);
  stored_category_.push_back(static_cast<size_t>(it - category_names_.begin()));
  return OkStatus();
}

StatusOr<std::string> NearestNeighbourLearner::Ask(ViewId view) {
  RETURN_IF_ERROR(CheckView(features_, view));
  if (stored_.empty()) {
    return FailedPreconditionError("nearest neighbour: nothing taught yet");
  }
  const std::vector<float>& q = features_[view].values;
  double best = std::numeric_limits<double>::infinity();
  size_t best_i = 0;
  for (size_t i = 0; i < stored_.size(); ++i) {
    const std::vector<float>& s = features_[stored_[i]].values;
    if (s.size() != q.size()) {
      return InvalidArgumentError("descriptor length differs from the stored");
    }
    double d = 0;
    for (size_t j = 0; j < q.size(); ++j) {
      const double e = static_cast<double>(q[j]) - static_cast<double>(s[j]);
      d += e * e;
      if (d >= best) break;
    }
    if (d < best) {
      best = d;
      best_i = i;
    }
  }
  return category_names_[stored_category_[best_i]];
}

StatusOr<LearnerSpec> ParseLearnerSpec(const std::string& text) {
  LearnerSpec spec;
  spec.name = text;
  if (text == "nn") {
    spec.nearest_neighbour = true;
    return spec;
  }
  if (text == "nb") {
    spec.name =
        "nb-" + std::string(models::CountModeName(spec.params.count_mode));
    return spec;
  }
  if (text.rfind("nb-", 0) == 0) {
    std::string mode_name = text.substr(3);
    const size_t colon = mode_name.find(':');
    std::string mass;
    if (colon != std::string::npos) {
      mass = mode_name.substr(colon + 1);
      mode_name = mode_name.substr(0, colon);
    }
    auto mode = models::ParseCountMode(mode_name);
    if (!mode.ok()) {
      return InvalidArgumentError("learner '" + text +
                                  "': " + mode.status().message());
    }
    spec.params.count_mode = *mode;
    if (!mass.empty()) {
      char* end = nullptr;
      const double m = std::strtod(mass.c_str(), &end);
      if (*mode != models::CountMode::kScaledMass || *end != '\0' || !(m > 0) ||
          !std::isfinite(m)) {
        return InvalidArgumentError(
            "learner '" + text +
            "': only nb-scaled_mass takes :MASS, a positive number");
      }
      spec.params.scaled_mass = m;
    }
    return spec;
  }
  return InvalidArgumentError(
      "learner '" + text +
      "': expected nb, nb-point_counts, nb-scaled_mass[:MASS], nb-normalized "
      "or nn");
}

std::unique_ptr<Learner> MakeLearner(const LearnerSpec& spec,
                                     const FeatureStore& features) {
  if (spec.nearest_neighbour) {
    return std::make_unique<NearestNeighbourLearner>(features);
  }
  return std::make_unique<NaiveBayesLearner>(features, spec.params);
}

}  // namespace engram::eval
