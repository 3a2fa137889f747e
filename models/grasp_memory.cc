#include "models/grasp_memory.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <sstream>

#include "models/affordance_memory.h"
#include "models/grasp_checks.h"
#include "models/grasp_key_points.h"
#include "models/grasp_scoring.h"
#include "models/grasp_selection.h"
#include "models/grasp_transfer.h"
#include "perception/normals.h"

namespace engram::models {
namespace {

using perception::PointCloud;
using perception::Pose;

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

// Whether a grasp already picked has its key point within `separation` of
// p_W (alternatives must be distinct grasps).
bool NearPicked(const std::vector<GraspCandidate>& picked,
                const Eigen::Vector3d& p_W, double separation) {
  for (const GraspCandidate& c : picked) {
    if ((c.key_point_W - p_W).norm() < separation) return true;
  }
  return false;
}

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
  ASSIGN_OR_RETURN(ObjectTableFrame frame,
                   ComputeObjectTableFrame(cloud, table_normal, params.good));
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
  const perception::NormalParams normal_params = GraspNormalParams(params);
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
    const std::vector<double> f = KeyPointFeatures(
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

  // Which templates. The most similar view needs the target's descriptor;
  // the other selections answer before the target's table frame is computed.
  TemplateSelection chosen;
  switch (params.selection) {
    case GraspSelection::kByAffordance:
      chosen = SelectByAffordance(templates_, affordance, params.spin_image);
      break;
    case GraspSelection::kAllTemplates:
      chosen = SelectAllTemplates(templates_, params.spin_image);
      break;
    case GraspSelection::kMostSimilarView:
      break;
  }
  const bool needs_view = params.selection == GraspSelection::kMostSimilarView;
  if (!needs_view && chosen.templates.empty()) {
    plan.affordance = chosen.affordance;
    plan.reason = chosen.reason;
    return plan;
  }
  const PointCloud cloud = perception::DropNonFinite(object);
  ASSIGN_OR_RETURN(ObjectTableFrame frame,
                   ComputeObjectTableFrame(cloud, table_normal, params.good));
  if (needs_view) {
    chosen = SelectMostSimilarView(templates_, frame.good.histogram,
                                   params.spin_image);
  }
  plan.affordance = chosen.affordance;
  if (chosen.templates.empty()) {
    plan.reason = chosen.reason;
    return plan;
  }
  plan.templates_used = chosen.templates.size();

  // Scoring: a coarse pass over the whole view, then a refinement near the
  // best coarse matches.
  KeyPointScorer scorer(cloud, frame.X_TW, frame.good.box_center,
                        chosen.templates, params);
  std::vector<int> all(cloud.size());
  std::iota(all.begin(), all.end(), 0);
  RETURN_IF_ERROR(
      scorer.Score(CoarseKeyPoints(cloud, all, params.candidate_spacing)));
  if (scorer.matches().empty()) {
    plan.candidates_scored = scorer.candidates_scored();
    plan.reason =
        "no point of the object has the surface orientation of the "
        "templates' key points (side versus top)";
    return plan;
  }
  scorer.SortMatches();
  const std::vector<int> refine =
      RefinementKeyPoints(cloud, scorer.matches(), scorer.tried(),
                          params.refine_count, params.refine_radius);
  if (!refine.empty()) {
    RETURN_IF_ERROR(scorer.Score(refine));
    scorer.SortMatches();
  }
  plan.candidates_scored = scorer.candidates_scored();

  // Transfer and checks, best match first, until enough distinct grasps
  // pass.
  const TablePlane table = TablePlaneUnder(cloud, table_normal);
  std::vector<GraspCandidate> picked;
  const size_t wanted = 1 + static_cast<size_t>(params.max_alternatives);
  for (const KeyPointMatch& m : scorer.matches()) {
    if (picked.size() >= wanted) break;
    const size_t i = static_cast<size_t>(m.point);
    const Eigen::Vector3d& p_WK = cloud.points[i];
    if (NearPicked(picked, p_WK, params.alternative_separation)) continue;
    const Pose X_WG =
        TransferGrasp(templates_.at(m.template_id), frame, p_WK,
                      scorer.normals()[i], params.align_about_table_normal);
    const CheckedGrasp checked = CheckGrasp(X_WG, table, workspace, params);
    if (checked.backed_off) ++plan.backed_off;
    if (checked.verdict == GraspVerdict::kBelowTable) {
      ++plan.below_table;
      continue;
    }
    if (checked.verdict == GraspVerdict::kOutsideWorkspace) {
      ++plan.unreachable;
      continue;
    }
    GraspCandidate candidate;
    candidate.X_WG = checked.X_WG;
    candidate.key_point_W = p_WK;
    candidate.template_id = m.template_id;
    candidate.score = m.score;
    picked.push_back(candidate);
  }
  if (picked.empty()) {
    plan.reason =
        "none of the " + std::to_string(scorer.matches().size()) +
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
