// Grasp scoring: how well a point of the target matches a grasp template.
//
// A template's key point is described by its features: the spin image there
// and the radius (distance to the object's box centre). A candidate key
// point of the target is scored against a template by the Mahalanobis
// distance between their features, with a diagonal covariance pooled over
// the plan's templates and shrunk towards a scaled identity (docs/models.md;
// lower is better). Before any spin image is computed, a candidate must pass
// the orientation gate: its normal must make about the same angle with the
// table normal as the template's key-point normal (spin images cannot tell a
// side from a top).
//
// The free functions and FeatureMetric are pure and thread-safe.
// KeyPointScorer accumulates state: thread-compatible, one plan per scorer.
#ifndef ENGRAM_MODELS_GRASP_SCORING_H_
#define ENGRAM_MODELS_GRASP_SCORING_H_

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

#include "common/status.h"
#include "models/grasp_memory.h"
#include "perception/normals.h"
#include "perception/point_cloud.h"

namespace engram::models {

/// The features of a key point: its spin image, then its radius.
std::vector<double> KeyPointFeatures(const std::vector<float>& spin_image,
                                     double radius);

/// The angle a unit normal n_T makes with the table's up axis (T's z),
/// radians in [0, pi].
double Elevation(const Eigen::Vector3d& n_T);

/// The normal estimation of `params` (radius and viewpoint). Teach and plan
/// must share it: the spin images depend on the normals' signs.
perception::NormalParams GraspNormalParams(const GraspParams& params);

/// The Mahalanobis metric of a plan: per-feature variances averaged over the
/// templates, shrunk towards their mean by `shrinkage` (lambda in [0, 1]),
/// plus `floor`.
class FeatureMetric {
 public:
  /// @pre `templates` is non-empty and every template's feature_variance has
  /// the same size (ValidateTemplate and MadeWithSpinImage ensure it).
  FeatureMetric(
      const std::vector<std::pair<int64_t, const GraspTemplate*>>& templates,
      double shrinkage, double floor);

  /// The distance between a candidate's features and a template's.
  /// @pre both have dims() values.
  double Distance(const std::vector<double>& candidate,
                  const std::vector<double>& templ) const;

  size_t dims() const { return inverse_variance_.size(); }
  /// 1 / variance, per feature.
  const std::vector<double>& inverse_variance() const {
    return inverse_variance_;
  }

 private:
  std::vector<double> inverse_variance_;
};

/// A scored pairing of a target point with a template.
struct KeyPointMatch {
  /// FeatureMetric::Distance: lower is better.
  double score = 0.0;
  int64_t template_id = -1;
  /// Index of the point in the target cloud.
  int point = -1;
};

/// The plan's ranking: score ascending, then template id, then point.
bool MatchBefore(const KeyPointMatch& a, const KeyPointMatch& b);

/// Scores candidate key points of one target cloud against a plan's
/// templates, keeping every match, the normals it estimated and which points
/// it has tried. Borrows `cloud` and the templates: both must outlive it.
class KeyPointScorer {
 public:
  /// `X_TW` maps the cloud's frame W into the target's table frame T;
  /// `box_center_W` is the target's box centre in W (for the radius).
  /// @pre `templates` is non-empty and made with params.spin_image; the
  /// cloud's points are finite; params pass ValidateParams.
  KeyPointScorer(
      const perception::PointCloud& cloud, const Eigen::Isometry3d& X_TW,
      const Eigen::Vector3d& box_center_W,
      const std::vector<std::pair<int64_t, const GraspTemplate*>>& templates,
      const GraspParams& params);

  /// Estimates the normals at `points` (cloud indices), marks them tried,
  /// and scores each point against every template whose key-point elevation
  /// it shares within max_elevation_difference (spin images only for those).
  /// Matches are appended unsorted. Errors are the normal or spin-image
  /// estimation's (InvalidArgument).
  Status Score(const std::vector<int>& points);

  /// Sorts the matches by MatchBefore.
  void SortMatches();

  const std::vector<KeyPointMatch>& matches() const { return matches_; }
  /// Per cloud point: its unit normal where estimated, NaN elsewhere.
  const std::vector<Eigen::Vector3d>& normals() const { return normals_; }
  /// Per cloud point: whether Score has been given it.
  const std::vector<bool>& tried() const { return tried_; }
  /// Points that passed the orientation gate and were scored.
  size_t candidates_scored() const { return candidates_scored_; }

 private:
  const perception::PointCloud& cloud_;
  Eigen::Matrix3d R_TW_;
  Eigen::Vector3d box_center_W_;
  perception::NormalParams normal_params_;
  perception::SpinImageParams spin_image_;
  double max_elevation_difference_;
  FeatureMetric metric_;
  std::vector<int64_t> template_ids_;
  std::vector<std::vector<double>> template_features_;
  std::vector<double> template_elevation_;
  std::vector<Eigen::Vector3d> normals_;
  std::vector<bool> tried_;
  std::vector<KeyPointMatch> matches_;
  size_t candidates_scored_ = 0;
};

}  // namespace engram::models

#endif  // ENGRAM_MODELS_GRASP_SCORING_H_
