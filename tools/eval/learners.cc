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
                                     models::RecognizerParams params,
                                     const FeatureStore* colour)
    : features_(features), colour_(colour), model_(params) {}

models::ViewFeatures NaiveBayesLearner::FeaturesOf(ViewId view) const {
  models::ViewFeatures f;
  f.shape = features_[view].values;
  f.points_used = features_[view].points_used;
  if (colour_ != nullptr && view < colour_->size() &&
      (*colour_)[view].status.ok()) {
    f.colour = (*colour_)[view].values;
  }
  return f;
}

Status NaiveBayesLearner::Teach(ViewId view, const std::string& category) {
  RETURN_IF_ERROR(CheckView(features_, view));
  calibrated_ = false;
  return model_.Teach(category, FeaturesOf(view));
}

StatusOr<models::CategoryAnswer> NaiveBayesLearner::Answer(ViewId view) {
  RETURN_IF_ERROR(CheckView(features_, view));
  // The closed-set protocol needs no statistics; they are refreshed once
  // per batch of teaches, before the next question.
  if (!calibrated_ && model_.params().rule != models::CategoryRule::kNone) {
    model_.UpdateCalibration();
  }
  calibrated_ = true;
  return model_.Classify(FeaturesOf(view));
}

StatusOr<std::string> NaiveBayesLearner::Ask(ViewId view) {
  ASSIGN_OR_RETURN(models::CategoryAnswer a, Answer(view));
  return a.category;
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
  std::string base = text;
  if (const size_t plus = text.find("+colour:"); plus != std::string::npos) {
    const std::string mass = text.substr(plus + 8);
    char* end = nullptr;
    const double m = std::strtod(mass.c_str(), &end);
    if (mass.empty() || *end != '\0' || !(m > 0) || !std::isfinite(m) ||
        text.rfind("nb", 0) != 0) {
      return InvalidArgumentError(
          "learner '" + text +
          "': +colour:MASS takes a positive number, after an nb learner");
    }
    ASSIGN_OR_RETURN(spec, ParseLearnerSpec(text.substr(0, plus)));
    spec.colour_mass = m;
    spec.name += "+colour:" + mass;
    return spec;
  }
  if (base.rfind("nb-", 0) == 0) {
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
                                     const FeatureStore& features,
                                     const FeatureStore* colour) {
  if (spec.nearest_neighbour) {
    return std::make_unique<NearestNeighbourLearner>(features);
  }
  models::RecognizerParams params;
  params.shape = spec.params;
  params.colour_mass = spec.colour_mass;
  params.rule = spec.rule;
  params.unknown_threshold = spec.threshold;
  params.decide_by_confidence = spec.decide_by_confidence;
  return std::make_unique<NaiveBayesLearner>(features, params, colour);
}

}  // namespace engram::eval
