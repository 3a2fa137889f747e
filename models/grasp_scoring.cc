#include "models/grasp_scoring.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <tuple>

#include "perception/spin_image.h"

namespace engram::models {

std::vector<double> KeyPointFeatures(const std::vector<float>& spin_image,
                                     double radius) {
  std::vector<double> f(spin_image.begin(), spin_image.end());
  f.push_back(radius);
  return f;
}

double Elevation(const Eigen::Vector3d& n_T) {
  return std::acos(std::clamp(n_T.z(), -1.0, 1.0));
}

perception::NormalParams GraspNormalParams(const GraspParams& params) {
  perception::NormalParams normal_params;
  normal_params.radius = params.normal_radius;
  normal_params.viewpoint = params.viewpoint;
  return normal_params;
}

FeatureMetric::FeatureMetric(
    const std::vector<std::pair<int64_t, const GraspTemplate*>>& templates,
    double shrinkage, double floor) {
  const size_t dims = templates.front().second->feature_variance.size();
  std::vector<double> variance(dims, 0.0);
  for (const auto& [id, t] : templates) {
    for (size_t j = 0; j < dims; ++j) variance[j] += t->feature_variance[j];
  }
  double mean_variance = 0.0;
  for (double& v : variance) {
    v /= static_cast<double>(templates.size());
    mean_variance += v;
  }
  mean_variance /= static_cast<double>(dims);
  inverse_variance_.resize(dims);
  for (size_t j = 0; j < dims; ++j) {
    inverse_variance_[j] = 1.0 / ((1.0 - shrinkage) * variance[j] +
                                  shrinkage * mean_variance + floor);
  }
}

double FeatureMetric::Distance(const std::vector<double>& candidate,
                               const std::vector<double>& templ) const {
  double d2 = 0.0;
  for (size_t j = 0; j < inverse_variance_.size(); ++j) {
    const double diff = candidate[j] - templ[j];
    d2 += diff * diff * inverse_variance_[j];
  }
  return std::sqrt(d2);
}

bool MatchBefore(const KeyPointMatch& a, const KeyPointMatch& b) {
  return std::tie(a.score, a.template_id, a.point) <
         std::tie(b.score, b.template_id, b.point);
}

KeyPointScorer::KeyPointScorer(
    const perception::PointCloud& cloud, const Eigen::Isometry3d& X_TW,
    const Eigen::Vector3d& box_center_W,
    const std::vector<std::pair<int64_t, const GraspTemplate*>>& templates,
    const GraspParams& params)
    : cloud_(cloud),
      R_TW_(X_TW.linear()),
      box_center_W_(box_center_W),
      normal_params_(GraspNormalParams(params)),
      spin_image_(params.spin_image),
      max_elevation_difference_(params.max_elevation_difference),
      metric_(templates, params.covariance_shrinkage, params.covariance_floor),
      normals_(cloud.size(), Eigen::Vector3d::Constant(
                                 std::numeric_limits<double>::quiet_NaN())),
      tried_(cloud.size(), false) {
  for (const auto& [id, t] : templates) {
    template_ids_.push_back(id);
    template_features_.push_back(KeyPointFeatures(t->spin_image, t->radius));
    template_elevation_.push_back(Elevation(t->key_normal_T));
  }
}

Status KeyPointScorer::Score(const std::vector<int>& points) {
  // Normals first (cheap), spin images only for the points that pass the
  // orientation gate.
  ASSIGN_OR_RETURN(
      std::vector<Eigen::Vector3d> fresh,
      perception::EstimateNormalsAt(cloud_, points, normal_params_));
  std::vector<int> gated;
  std::vector<std::vector<size_t>> gated_templates;
  for (int p : points) {
    const size_t i = static_cast<size_t>(p);
    tried_[i] = true;
    if (!fresh[i].allFinite()) continue;
    normals_[i] = fresh[i];
    const double elevation = Elevation(R_TW_ * normals_[i]);
    std::vector<size_t> fits;
    for (size_t k = 0; k < template_ids_.size(); ++k) {
      if (std::abs(elevation - template_elevation_[k]) <=
          max_elevation_difference_) {
        fits.push_back(k);
      }
    }
    if (fits.empty()) continue;
    gated.push_back(p);
    gated_templates.push_back(std::move(fits));
  }
  ASSIGN_OR_RETURN(
      std::vector<std::vector<float>> images,
      perception::ComputeSpinImages(cloud_, normals_, gated, spin_image_));
  for (size_t c = 0; c < gated.size(); ++c) {
    const size_t i = static_cast<size_t>(gated[c]);
    ++candidates_scored_;
    const std::vector<double> f =
        KeyPointFeatures(images[c], (cloud_.points[i] - box_center_W_).norm());
    for (size_t k : gated_templates[c]) {
      matches_.push_back({metric_.Distance(f, template_features_[k]),
                          template_ids_[k], gated[c]});
    }
  }
  return OkStatus();
}

void KeyPointScorer::SortMatches() {
  std::sort(matches_.begin(), matches_.end(), MatchBefore);
}

}  // namespace engram::models
