#include "models/grasp_memory.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numeric>
#include <set>
#include <sstream>
#include <tuple>

#include "models/affordance_memory.h"
#include "perception/normals.h"

namespace engram::models {
namespace {

using perception::PointCloud;
using perception::Pose;

// Normals closer than this to vertical have no usable azimuth.
const double kMinHorizontal = std::sin(20.0 * M_PI / 180.0);

std::string FormatDouble(double v) {
  std::ostringstream out;
  out << v;
  return out.str();
}

Status CheckNormal(const Eigen::Vector3d& table_normal) {
  if (!table_normal.allFinite() || table_normal.norm() < 1e-9) {
    return InvalidArgumentError("table_normal must be finite and non-zero");
  }
  return OkStatus();
}

// The table frame of `cloud`: X_WT (T in the cloud's frame W) and the
// table-frame GOOD it came from.
struct TableFrame {
  perception::GoodDescriptor good;
  Eigen::Isometry3d X_WT = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d X_TW = Eigen::Isometry3d::Identity();
};

StatusOr<TableFrame> ComputeTableFrame(const PointCloud& cloud,
                                       const Eigen::Vector3d& table_normal,
                                       const perception::GoodParams& params) {
  TableFrame frame;
  ASSIGN_OR_RETURN(frame.good,
                   perception::ComputeTableGood(cloud, table_normal, params));
  frame.X_TW.matrix() = frame.good.transform;
  frame.X_WT = frame.X_TW.inverse(Eigen::Isometry);
  return frame;
}

// Features of a key point: its spin image then its radius.
std::vector<double> Features(const std::vector<float>& spin_image,
                             double radius) {
  std::vector<double> f(spin_image.begin(), spin_image.end());
  f.push_back(radius);
  return f;
}

// Elevation of a unit normal: the angle it makes with the table's up axis.
double Elevation(const Eigen::Vector3d& n_T) {
  return std::acos(std::clamp(n_T.z(), -1.0, 1.0));
}

// One point per occupied voxel of side `spacing` (the point nearest the
// voxel's centroid), in voxel order: the coarse candidate key points.
std::vector<int> CoarseCandidates(const PointCloud& cloud,
                                  const std::vector<int>& usable,
                                  double spacing) {
  using Key = std::tuple<int64_t, int64_t, int64_t>;
  struct Cell {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    std::vector<int> members;
  };
  std::map<Key, Cell> cells;
  for (int i : usable) {
    const Eigen::Vector3d& p = cloud.points[static_cast<size_t>(i)];
    const Key key{static_cast<int64_t>(std::floor(p.x() / spacing)),
                  static_cast<int64_t>(std::floor(p.y() / spacing)),
                  static_cast<int64_t>(std::floor(p.z() / spacing))};
    Cell& cell = cells[key];
    cell.sum += p;
    cell.members.push_back(i);
  }
  std::vector<int> out;
  out.reserve(cells.size());
  for (const auto& [key, cell] : cells) {
    const Eigen::Vector3d centre =
        cell.sum / static_cast<double>(cell.members.size());
    int best = cell.members.front();
    double best_d = std::numeric_limits<double>::infinity();
    for (int i : cell.members) {
      const double d = (cloud.points[static_cast<size_t>(i)] - centre).norm();
      if (d < best_d) {
        best_d = d;
        best = i;
      }
    }
    out.push_back(best);
  }
  return out;
}

perception::NormalParams NormalParamsOf(const GraspParams& params) {
  perception::NormalParams normal_params;
  normal_params.radius = params.normal_radius;
  normal_params.viewpoint = params.viewpoint;
  return normal_params;
}

// Height above the table plane (along the unit normal `up`, relative to
// `table_height`) of the lowest point of the open fingers of X_WG.
double LowestFingerHeight(const Pose& X_WG, const Eigen::Vector3d& up,
                          double table_height, const FingerGeometry& f) {
  const Eigen::Matrix3d R = X_WG.orientation.normalized().toRotationMatrix();
  const double x = std::abs(R.col(0).dot(up)) * f.half_width;
  const double y = std::abs(R.col(1).dot(up)) * f.half_span;
  const double along = R.col(2).dot(up);
  // The fingers span depths [tip - length, tip] along z_G.
  const double z = std::min(along * f.fingertip_depth,
                            along * (f.fingertip_depth - f.finger_length));
  return X_WG.position.dot(up) - table_height + z - x - y;
}

struct Match {
  double score;
  int64_t template_id;
  int point;
};

}  // namespace

std::string_view GraspSelectionName(GraspSelection selection) {
  switch (selection) {
    case GraspSelection::kByAffordance:
      return "by_affordance";
    case GraspSelection::kAllTemplates:
      return "all_templates";
    case GraspSelection::kMostSimilarView:
      return "most_similar_view";
  }
  return "unknown";
}

StatusOr<GraspSelection> ParseGraspSelection(std::string_view name) {
  for (GraspSelection s :
       {GraspSelection::kByAffordance, GraspSelection::kAllTemplates,
        GraspSelection::kMostSimilarView}) {
    if (name == GraspSelectionName(s)) return s;
  }
  return InvalidArgumentError(
      "grasp selection must be by_affordance, all_templates or "
      "most_similar_view, not '" +
      std::string(name) + "'");
}

Status ValidateParams(const GraspParams& p) {
  auto positive = [](double v) { return v > 0.0 && std::isfinite(v); };
  if (p.spin_image.image_width != 8) {
    return InvalidArgumentError("spin_image.image_width must be 8");
  }
  if (!positive(p.spin_image.support_length)) {
    return InvalidArgumentError(
        "spin_image.support_length must be positive and finite");
  }
  if (!positive(p.normal_radius)) {
    return InvalidArgumentError("normal_radius must be positive and finite");
  }
  if (!p.approach_axis_G.allFinite() ||
      std::abs(p.approach_axis_G.norm() - 1.0) > 1e-6) {
    return InvalidArgumentError("approach_axis_G must be a unit vector");
  }
  if (!positive(p.max_line_distance)) {
    return InvalidArgumentError(
        "max_line_distance must be positive and finite");
  }
  if (p.variance_samples < 2) {
    return InvalidArgumentError("variance_samples must be at least 2");
  }
  if (!positive(p.candidate_spacing)) {
    return InvalidArgumentError(
        "candidate_spacing must be positive and finite");
  }
  if (!(p.refine_radius >= 0.0) || !std::isfinite(p.refine_radius)) {
    return InvalidArgumentError(
        "refine_radius must be non-negative and finite");
  }
  if (p.refine_count < 0) {
    return InvalidArgumentError("refine_count must be non-negative");
  }
  if (!(p.covariance_shrinkage >= 0.0 && p.covariance_shrinkage <= 1.0)) {
    return InvalidArgumentError("covariance_shrinkage must be in [0, 1]");
  }
  if (!positive(p.covariance_floor)) {
    return InvalidArgumentError("covariance_floor must be positive and finite");
  }
  if (!(p.max_elevation_difference >= 0.0) ||
      !std::isfinite(p.max_elevation_difference)) {
    return InvalidArgumentError(
        "max_elevation_difference must be non-negative and finite");
  }
  if (p.max_alternatives < 0) {
    return InvalidArgumentError("max_alternatives must be non-negative");
  }
  if (!(p.alternative_separation >= 0.0) ||
      !std::isfinite(p.alternative_separation)) {
    return InvalidArgumentError(
        "alternative_separation must be non-negative and finite");
  }
  if (p.viewpoint && !p.viewpoint->allFinite()) {
    return InvalidArgumentError("viewpoint must be finite");
  }
  const FingerGeometry& f = p.fingers;
  for (const auto& [name, v] :
       {std::pair<const char*, double>{"fingers.fingertip_depth",
                                       f.fingertip_depth},
        {"fingers.finger_length", f.finger_length},
        {"fingers.half_width", f.half_width},
        {"fingers.half_span", f.half_span},
        {"table_clearance", p.table_clearance},
        {"max_table_backoff", p.max_table_backoff}}) {
    if (!(v >= 0.0) || !std::isfinite(v)) {
      return InvalidArgumentError(std::string(name) +
                                  " must be non-negative and finite");
    }
  }
  return OkStatus();
}

Status ValidateTemplate(const GraspTemplate& t) {
  if (t.affordance.empty()) {
    return InvalidArgumentError("template affordance is empty");
  }
  if (t.spin_image_width != 8) {
    return InvalidArgumentError("template spin_image_width must be 8");
  }
  if (!(t.support_length > 0.0) || !std::isfinite(t.support_length)) {
    return InvalidArgumentError(
        "template support_length must be positive and finite");
  }
  const size_t size = static_cast<size_t>(
      perception::SpinImageSize({t.spin_image_width, t.support_length}));
  if (t.spin_image.size() != size) {
    return InvalidArgumentError("template spin_image has " +
                                std::to_string(t.spin_image.size()) +
                                " values, expected " + std::to_string(size));
  }
  for (float v : t.spin_image) {
    if (!std::isfinite(v) || v < 0.0f) {
      return InvalidArgumentError(
          "template spin_image has a negative or non-finite value");
    }
  }
  if (!std::isfinite(t.radius) || t.radius < 0.0) {
    return InvalidArgumentError(
        "template radius must be non-negative and finite");
  }
  if (!t.key_point_T.allFinite()) {
    return InvalidArgumentError("template key_point_T is not finite");
  }
  if (!t.key_normal_T.allFinite() ||
      std::abs(t.key_normal_T.norm() - 1.0) > 1e-3) {
    return InvalidArgumentError("template key_normal_T is not a unit vector");
  }
  RETURN_IF_ERROR(perception::ValidatePose(t.X_TG, "template X_TG"));
  if (t.feature_variance.size() != size + 1) {
    return InvalidArgumentError("template feature_variance has " +
                                std::to_string(t.feature_variance.size()) +
                                " values, expected " +
                                std::to_string(size + 1));
  }
  for (double v : t.feature_variance) {
    if (!std::isfinite(v) || v < 0.0) {
      return InvalidArgumentError(
          "template feature_variance has a negative or non-finite value");
    }
  }
  for (float v : t.view_descriptor) {
    if (!std::isfinite(v)) {
      return InvalidArgumentError(
          "template view_descriptor has a non-finite value");
    }
  }
  return OkStatus();
}

StatusOr<GraspTemplate> MakeGraspTemplate(const PointCloud& object,
                                          const Eigen::Vector3d& table_normal,
                                          const Pose& X_WG,
                                          const std::string& affordance,
                                          const GraspParams& params) {
  RETURN_IF_ERROR(ValidateParams(params));
  if (affordance.empty()) {
    return InvalidArgumentError("affordance is empty");
  }
  if (affordance == kUnknownAffordance) {
    return InvalidArgumentError(
        "affordance 'Unknown' is reserved for unrecognised views");
  }
  RETURN_IF_ERROR(perception::ValidatePose(X_WG, "X_WG"));
  RETURN_IF_ERROR(CheckNormal(table_normal));
  const PointCloud cloud = perception::DropNonFinite(object);
  ASSIGN_OR_RETURN(TableFrame frame,
                   ComputeTableFrame(cloud, table_normal, params.good));
  // The grasp line: through the end-effector centre along its approach.
  const Eigen::Vector3d p_WG = X_WG.position;
  const Eigen::Vector3d a_W =
      (X_WG.orientation.normalized() * params.approach_axis_G).normalized();
  std::vector<double> line_distance(cloud.size());
  std::vector<int> near;
  double nearest_any = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3d v = cloud.points[i] - p_WG;
    line_distance[i] = (v - v.dot(a_W) * a_W).norm();
    nearest_any = std::min(nearest_any, line_distance[i]);
    if (line_distance[i] <= params.max_line_distance) {
      near.push_back(static_cast<int>(i));
    }
  }
  if (near.empty()) {
    return FailedPreconditionError(
        "the grasp line misses the object: its nearest point is " +
        FormatDouble(nearest_any) + " m from the line (max_line_distance " +
        FormatDouble(params.max_line_distance) + " m)");
  }
  // Normals only where they are needed: near the line, and at evenly spread
  // sample points whose spin images estimate the per-feature variance.
  std::vector<int> samples;
  const size_t sample_count =
      std::min(cloud.size(), static_cast<size_t>(params.variance_samples));
  for (size_t s = 0; s < sample_count; ++s) {
    samples.push_back(static_cast<int>(s * cloud.size() / sample_count));
  }
  std::vector<int> wanted = near;
  wanted.insert(wanted.end(), samples.begin(), samples.end());
  std::sort(wanted.begin(), wanted.end());
  wanted.erase(std::unique(wanted.begin(), wanted.end()), wanted.end());
  const perception::NormalParams normal_params = NormalParamsOf(params);
  ASSIGN_OR_RETURN(std::vector<Eigen::Vector3d> normals,
                   perception::EstimateNormalsAt(cloud, wanted, normal_params));

  int key = -1;
  for (int i : near) {
    const Eigen::Vector3d& n = normals[static_cast<size_t>(i)];
    // Faces the arm: the outward normal points back against the approach.
    if (!n.allFinite() || n.dot(a_W) >= 0.0) continue;
    if (key < 0 || line_distance[static_cast<size_t>(i)] <
                       line_distance[static_cast<size_t>(key)]) {
      key = i;
    }
  }
  if (key < 0) {
    return FailedPreconditionError(
        "no point within max_line_distance (" +
        FormatDouble(params.max_line_distance) +
        " m) of the grasp line faces the end effector: the approach axis "
        "points along or away from the surface there");
  }
  std::vector<int> indices{key};
  for (int i : samples) {
    if (normals[static_cast<size_t>(i)].allFinite()) indices.push_back(i);
  }
  const size_t samples_used = indices.size() - 1;
  ASSIGN_OR_RETURN(std::vector<std::vector<float>> images,
                   perception::ComputeSpinImages(cloud, normals, indices,
                                                 params.spin_image));

  GraspTemplate t;
  t.affordance = affordance;
  t.spin_image = images[0];
  const Eigen::Vector3d& p_WK = cloud.points[static_cast<size_t>(key)];
  t.radius = (p_WK - frame.good.box_center).norm();
  t.key_point_T = frame.X_TW * p_WK;
  t.key_normal_T =
      (frame.X_TW.linear() * normals[static_cast<size_t>(key)]).normalized();
  t.X_TG = Pose::FromIsometry(frame.X_TW * X_WG.ToIsometry());
  t.spin_image_width = params.spin_image.image_width;
  t.support_length = params.spin_image.support_length;
  t.view_descriptor = frame.good.histogram;

  const size_t dims = t.spin_image.size() + 1;
  std::vector<double> mean(dims, 0.0), m2(dims, 0.0);
  for (size_t s = 1; s < indices.size(); ++s) {
    const std::vector<double> f = Features(
        images[s],
        (cloud.points[static_cast<size_t>(indices[s])] - frame.good.box_center)
            .norm());
    // Welford's update, stable for small variances.
    const double count = static_cast<double>(s);
    for (size_t j = 0; j < dims; ++j) {
      const double delta = f[j] - mean[j];
      mean[j] += delta / count;
      m2[j] += delta * (f[j] - mean[j]);
    }
  }
  t.feature_variance.assign(dims, 0.0);
  if (samples_used >= 2) {
    for (size_t j = 0; j < dims; ++j) {
      t.feature_variance[j] = m2[j] / static_cast<double>(samples_used - 1);
    }
  }
  return t;
}

StatusOr<GraspTemplate> MakeGraspTemplate(const GraspTeachRequest& request,
                                          const GraspParams& params) {
  return MakeGraspTemplate(request.object, request.table_normal, request.X_WG,
                           request.affordance, params);
}

bool Workspace::Contains(const Eigen::Vector3d& p_W) const {
  if (base_position && (p_W - *base_position).norm() > max_reach) return false;
  if (box_min && box_max) {
    if ((p_W.array() < box_min->array()).any() ||
        (p_W.array() > box_max->array()).any()) {
      return false;
    }
  }
  return true;
}

Status ValidateWorkspace(const Workspace& w) {
  if (w.base_position) {
    if (!w.base_position->allFinite()) {
      return InvalidArgumentError("workspace base_position is not finite");
    }
    if (!(w.max_reach >= 0.0) || !std::isfinite(w.max_reach)) {
      return InvalidArgumentError(
          "workspace max_reach must be non-negative and finite");
    }
  }
  if (w.box_min.has_value() != w.box_max.has_value()) {
    return InvalidArgumentError("workspace box needs both box_min and box_max");
  }
  if (w.box_min) {
    if (!w.box_min->allFinite() || !w.box_max->allFinite()) {
      return InvalidArgumentError("workspace box is not finite");
    }
    if ((w.box_min->array() > w.box_max->array()).any()) {
      return InvalidArgumentError("workspace box_min exceeds box_max");
    }
  }
  return OkStatus();
}

Status GraspMemory::Add(int64_t template_id, GraspTemplate t) {
  RETURN_IF_ERROR(ValidateTemplate(t));
  if (templates_.count(template_id) > 0) {
    return AlreadyExistsError("grasp template " + std::to_string(template_id) +
                              " already exists");
  }
  templates_.emplace(template_id, std::move(t));
  return OkStatus();
}

Status GraspMemory::Remove(int64_t template_id) {
  if (templates_.erase(template_id) == 0) {
    return NotFoundError("grasp template " + std::to_string(template_id) +
                         " is not known");
  }
  return OkStatus();
}

std::vector<std::pair<int64_t, GraspTemplate>> GraspMemory::List() const {
  return {templates_.begin(), templates_.end()};
}

StatusOr<GraspPlan> GraspMemory::Plan(const PointCloud& object,
                                      const Eigen::Vector3d& table_normal,
                                      const std::string& affordance,
                                      const std::optional<Workspace>& workspace,
                                      const GraspParams& params) const {
  RETURN_IF_ERROR(ValidateParams(params));
  RETURN_IF_ERROR(CheckNormal(table_normal));
  if (workspace) RETURN_IF_ERROR(ValidateWorkspace(*workspace));
  GraspPlan plan;

  // Which templates.
  std::vector<std::pair<int64_t, const GraspTemplate*>> chosen;
  auto usable_template = [&](const GraspTemplate& t) {
    return t.spin_image_width == params.spin_image.image_width &&
           t.support_length == params.spin_image.support_length;
  };
  switch (params.selection) {
    case GraspSelection::kByAffordance:
      plan.affordance = affordance;
      if (affordance == kUnknownAffordance) {
        plan.reason =
            "the object's affordance is Unknown: teach its affordance "
            "(teach-affordance) and a grasp (teach-grasp) first";
        return plan;
      }
      for (const auto& [id, t] : templates_) {
        if (t.affordance == affordance && usable_template(t)) {
          chosen.emplace_back(id, &t);
        }
      }
      if (chosen.empty()) {
        plan.reason = "no grasp template for affordance '" + affordance +
                      "': teach a grasp (teach-grasp) for it";
        return plan;
      }
      break;
    case GraspSelection::kAllTemplates:
      plan.affordance = "*";
      for (const auto& [id, t] : templates_) {
        if (usable_template(t)) chosen.emplace_back(id, &t);
      }
      if (chosen.empty()) {
        plan.reason = "no grasp template has been taught";
        return plan;
      }
      break;
    case GraspSelection::kMostSimilarView:
      break;  // needs the target's descriptor, below
  }

  const PointCloud cloud = perception::DropNonFinite(object);
  ASSIGN_OR_RETURN(TableFrame frame,
                   ComputeTableFrame(cloud, table_normal, params.good));

  if (params.selection == GraspSelection::kMostSimilarView) {
    double best = std::numeric_limits<double>::infinity();
    for (const auto& [id, t] : templates_) {
      if (!usable_template(t) ||
          t.view_descriptor.size() != frame.good.histogram.size()) {
        continue;
      }
      double d = 0.0;
      for (size_t i = 0; i < t.view_descriptor.size(); ++i) {
        const double diff = static_cast<double>(t.view_descriptor[i]) -
                            static_cast<double>(frame.good.histogram[i]);
        d += diff * diff;
      }
      if (d < best) {
        best = d;
        chosen.clear();
      }
      // Every template taught on that same view joins.
      if (d == best) chosen.emplace_back(id, &t);
    }
    if (chosen.empty()) {
      plan.reason = "no grasp template has been taught";
      return plan;
    }
    plan.affordance = chosen.front().second->affordance;
  }
  plan.templates_used = chosen.size();

  // The Mahalanobis metric: per-feature variances pooled over the chosen
  // templates, shrunk towards their mean (a scaled identity), plus a floor.
  const size_t dims = chosen.front().second->feature_variance.size();
  std::vector<double> variance(dims, 0.0);
  for (const auto& [id, t] : chosen) {
    for (size_t j = 0; j < dims; ++j) variance[j] += t->feature_variance[j];
  }
  double mean_variance = 0.0;
  for (double& v : variance) {
    v /= static_cast<double>(chosen.size());
    mean_variance += v;
  }
  mean_variance /= static_cast<double>(dims);
  std::vector<double> inverse_variance(dims);
  for (size_t j = 0; j < dims; ++j) {
    inverse_variance[j] =
        1.0 /
        ((1.0 - params.covariance_shrinkage) * variance[j] +
         params.covariance_shrinkage * mean_variance + params.covariance_floor);
  }
  std::vector<std::vector<double>> template_features;
  std::vector<double> template_elevation;
  for (const auto& [id, t] : chosen) {
    template_features.push_back(Features(t->spin_image, t->radius));
    template_elevation.push_back(Elevation(t->key_normal_T));
  }

  const Eigen::Matrix3d R_TW = frame.X_TW.linear();
  const perception::NormalParams normal_params = NormalParamsOf(params);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<Eigen::Vector3d> normals(cloud.size(),
                                       Eigen::Vector3d::Constant(nan));
  std::vector<Match> matches;
  std::vector<bool> tried(cloud.size(), false);
  // Scores `points` against every chosen template whose surface orientation
  // they share; normals first (cheap), spin images only for the points that
  // pass the orientation gate.
  auto score_points = [&](const std::vector<int>& points) -> Status {
    ASSIGN_OR_RETURN(
        std::vector<Eigen::Vector3d> fresh,
        perception::EstimateNormalsAt(cloud, points, normal_params));
    std::vector<int> gated;
    std::vector<std::vector<size_t>> gated_templates;
    for (int p : points) {
      const size_t i = static_cast<size_t>(p);
      tried[i] = true;
      if (!fresh[i].allFinite()) continue;
      normals[i] = fresh[i];
      const double elevation = Elevation(R_TW * normals[i]);
      std::vector<size_t> fits;
      for (size_t k = 0; k < chosen.size(); ++k) {
        if (std::abs(elevation - template_elevation[k]) <=
            params.max_elevation_difference) {
          fits.push_back(k);
        }
      }
      if (fits.empty()) continue;
      gated.push_back(p);
      gated_templates.push_back(std::move(fits));
    }
    ASSIGN_OR_RETURN(std::vector<std::vector<float>> images,
                     perception::ComputeSpinImages(cloud, normals, gated,
                                                   params.spin_image));
    for (size_t c = 0; c < gated.size(); ++c) {
      const size_t i = static_cast<size_t>(gated[c]);
      ++plan.candidates_scored;
      const std::vector<double> f =
          Features(images[c], (cloud.points[i] - frame.good.box_center).norm());
      for (size_t k : gated_templates[c]) {
        double d2 = 0.0;
        for (size_t j = 0; j < dims; ++j) {
          const double diff = f[j] - template_features[k][j];
          d2 += diff * diff * inverse_variance[j];
        }
        matches.push_back({std::sqrt(d2), chosen[k].first, gated[c]});
      }
    }
    return OkStatus();
  };
  auto by_score = [](const Match& a, const Match& b) {
    return std::tie(a.score, a.template_id, a.point) <
           std::tie(b.score, b.template_id, b.point);
  };

  std::vector<int> all(cloud.size());
  std::iota(all.begin(), all.end(), 0);
  RETURN_IF_ERROR(
      score_points(CoarseCandidates(cloud, all, params.candidate_spacing)));
  if (matches.empty()) {
    plan.reason =
        "no point of the object has the surface orientation of the "
        "templates' key points (side versus top)";
    return plan;
  }
  // Refinement: every point near the best coarse matches, so the key point
  // is not limited to the coarse spacing.
  // Seeds: the refine_count best matches overall, and the best of every
  // template (so that each template is refined where it fits best).
  std::sort(matches.begin(), matches.end(), by_score);
  std::vector<int> seeds;
  std::set<int64_t> seeded_templates;
  for (size_t m = 0; m < matches.size(); ++m) {
    const bool overall = m < static_cast<size_t>(params.refine_count);
    if (overall || seeded_templates.insert(matches[m].template_id).second) {
      seeded_templates.insert(matches[m].template_id);
      seeds.push_back(matches[m].point);
    }
  }
  std::sort(seeds.begin(), seeds.end());
  seeds.erase(std::unique(seeds.begin(), seeds.end()), seeds.end());
  std::vector<int> refine;
  for (size_t i = 0; i < cloud.size(); ++i) {
    if (tried[i]) continue;
    for (int seed : seeds) {
      if ((cloud.points[i] - cloud.points[static_cast<size_t>(seed)]).norm() <=
          params.refine_radius) {
        refine.push_back(static_cast<int>(i));
        break;
      }
    }
  }
  if (!refine.empty()) {
    RETURN_IF_ERROR(score_points(refine));
    std::sort(matches.begin(), matches.end(), by_score);
  }

  // Transfer: the template's pose relative to its key point, re-anchored at
  // the matched point in the target's table frame T', then into W.
  auto transfer = [&](const Match& m) {
    const GraspTemplate& t = templates_.at(m.template_id);
    const size_t i = static_cast<size_t>(m.point);
    const Eigen::Vector3d p_TK = frame.X_TW * cloud.points[i];
    const Eigen::Vector3d n_TK = R_TW * normals[i];
    Eigen::Matrix3d R_turn = Eigen::Matrix3d::Identity();
    const Eigen::Vector2d h_template = t.key_normal_T.head<2>();
    const Eigen::Vector2d h_target = n_TK.head<2>();
    if (params.align_about_table_normal &&
        h_template.norm() >= kMinHorizontal &&
        h_target.norm() >= kMinHorizontal) {
      const double angle = std::atan2(h_target.y(), h_target.x()) -
                           std::atan2(h_template.y(), h_template.x());
      R_turn =
          Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    }
    Eigen::Isometry3d X_TG = Eigen::Isometry3d::Identity();
    X_TG.linear() = R_turn * t.X_TG.orientation.toRotationMatrix();
    X_TG.translation() = p_TK + R_turn * (t.X_TG.position - t.key_point_T);
    GraspCandidate candidate;
    candidate.X_WG = Pose::FromIsometry(frame.X_WT * X_TG);
    candidate.key_point_W = cloud.points[i];
    candidate.template_id = m.template_id;
    candidate.score = m.score;
    return candidate;
  };

  // The table plane: through the object's lowest point along the normal.
  const Eigen::Vector3d up = table_normal.normalized();
  double table_height = std::numeric_limits<double>::infinity();
  for (const Eigen::Vector3d& p : cloud.points) {
    table_height = std::min(table_height, p.dot(up));
  }

  std::vector<GraspCandidate> picked;
  const size_t wanted = 1 + static_cast<size_t>(params.max_alternatives);
  for (const Match& m : matches) {
    if (picked.size() >= wanted) break;
    const Eigen::Vector3d& p = cloud.points[static_cast<size_t>(m.point)];
    bool near_picked = false;
    for (const GraspCandidate& c : picked) {
      if ((c.key_point_W - p).norm() < params.alternative_separation) {
        near_picked = true;
        break;
      }
    }
    if (near_picked) continue;
    GraspCandidate candidate = transfer(m);
    if (params.check_table) {
      const double clearance =
          LowestFingerHeight(candidate.X_WG, up, table_height, params.fingers) -
          params.table_clearance;
      if (clearance < 0.0) {
        // Back off along the approach when it points down enough for that
        // to lift the fingers.
        const Eigen::Vector3d a_W =
            candidate.X_WG.orientation.normalized() * params.approach_axis_G;
        const double down = -a_W.dot(up);
        const double backoff = down >= 0.5
                                   ? -clearance / down
                                   : std::numeric_limits<double>::infinity();
        if (backoff > params.max_table_backoff) {
          ++plan.below_table;
          continue;
        }
        candidate.X_WG.position -= backoff * a_W;
        ++plan.backed_off;
      }
    }
    if (workspace && !workspace->Contains(candidate.X_WG.position)) {
      ++plan.unreachable;
      continue;
    }
    picked.push_back(candidate);
  }
  if (picked.empty()) {
    plan.reason =
        "none of the " + std::to_string(matches.size()) +
        " matched grasps is reachable: " + std::to_string(plan.below_table) +
        " would put the fingers below the table plane, " +
        std::to_string(plan.unreachable) + " are outside the workspace";
    return plan;
  }
  plan.found = true;
  plan.best = picked.front();
  plan.alternatives.assign(picked.begin() + 1, picked.end());
  return plan;
}

}  // namespace engram::models
