#include "server/wire_knowledge.h"

#include <utility>

#include "api/base64.h"
#include "api/float_cloud_codec.h"

namespace engram::server::wire {
namespace {

using api::Json;

Json Vec(const Eigen::Vector3d& v) {
  return Json::array({v.x(), v.y(), v.z()});
}

// A cloud's points as {"frame", "encoding": "xyz32", "count", "data"}.
Json Xyz32(const perception::PointCloud& cloud, const std::string& frame) {
  std::string bytes;
  bytes.reserve(cloud.size() * 12);
  for (const Eigen::Vector3d& p : cloud.points) {
    api::AppendFloatPoint(bytes, api::FloatCloudLayout::kXyz,
                          {static_cast<float>(p.x()), static_cast<float>(p.y()),
                           static_cast<float>(p.z())});
  }
  return {{"frame", frame},
          {"encoding", "xyz32"},
          {"count", cloud.size()},
          {"data", api::Base64Encode(bytes)}};
}

}  // namespace

api::Vec3 ToVec3(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

api::WirePose ToWire(const perception::Pose& X_WG) {
  api::WirePose w;
  w.position = ToVec3(X_WG.position);
  w.orientation = perception::QuaternionXyzw(X_WG.orientation);
  return w;
}

api::GraspCandidateWire ToWire(const models::GraspCandidate& c) {
  api::GraspCandidateWire w;
  w.pose = ToWire(c.X_WG);
  w.key_point = ToVec3(c.key_point_W);
  w.template_id = c.template_id;
  w.score = c.score;
  return w;
}

api::AffordanceWire ToWire(const AffordanceResult& a) {
  api::AffordanceWire w;
  w.name = a.name;
  w.known = a.known;
  w.distance = a.distance;
  w.nearest_instance = a.nearest_instance;
  return w;
}

std::vector<api::ScoreWire> ToWire(
    const std::vector<models::CategoryScore>& scores) {
  std::vector<api::ScoreWire> out;
  out.reserve(scores.size());
  for (const models::CategoryScore& s : scores) {
    out.push_back({s.category, s.posterior, s.log_likelihood});
  }
  return out;
}

api::RecognizeResponse ToWire(const Recognition& r) {
  api::RecognizeResponse w;
  w.category = r.category;
  w.reason = r.reason;
  w.known = r.known;
  w.nearest = r.nearest;
  w.confidence = r.confidence;
  w.novelty = r.novelty;
  w.scores = ToWire(r.scores);
  w.affordance = ToWire(r.affordance);
  w.object.box_center = ToVec3(r.box_center);
  w.object.box_dimensions = ToVec3(r.box_dimensions);
  w.object.points = r.points;
  w.frame = r.frame;
  return w;
}

api::TeachViewResponse ToWire(const TeachViewResult& r) {
  api::TeachViewResponse w;
  w.view_id = r.view_id;
  w.category = r.category;
  w.correction = r.correction;
  w.created_category = r.created_category;
  w.category_views = r.category_views;
  return w;
}

api::TeachAffordanceResponse ToWire(const AffordanceTeachResult& r) {
  return {r.instance_id, r.affordance, r.affordance_instances};
}

api::TeachGraspResponse ToWire(const GraspTeachResult& r) {
  return {r.template_id, r.affordance, ToVec3(r.key_point_W), r.radius};
}

api::PlanGraspResponse ToWire(const GraspPlanResult& r) {
  api::PlanGraspResponse w;
  w.found = r.found;
  w.reason = r.reason;
  w.affordance = ToWire(r.affordance);
  if (r.grasp) w.grasp = ToWire(*r.grasp);
  for (const models::GraspCandidate& c : r.alternatives) {
    w.alternatives.push_back(ToWire(c));
  }
  w.frame = r.frame;
  return w;
}

api::CategoryList ToWire(const CategoryCounts& r) {
  api::CategoryList w;
  for (const CategoryCount& c : r.categories) {
    w.categories.push_back({c.name, c.views, c.corrections});
  }
  w.total_views = r.total_views;
  return w;
}

Json ToJson(const CategoryDetail& r) {
  Json list = Json::array();
  for (const storage::ViewRecord& v : r.views) {
    list.push_back({{"id", v.id},
                    {"points", v.point_count},
                    {"points_used", v.points_used},
                    {"frame", v.frame},
                    {"correction", v.correction},
                    {"taught_by", v.provenance.taught_by},
                    {"taught_at", v.provenance.taught_at}});
  }
  return Json{{"name", r.name},
              {"views", r.views.size()},
              {"corrections", r.corrections},
              {"view_list", std::move(list)}};
}

Json ToJson(const ViewPage& r) {
  Json list = Json::array();
  for (const storage::ViewRecord& v : r.newest) {
    list.push_back({{"id", v.id},
                    {"points", v.point_count},
                    {"frame", v.frame},
                    {"correction", v.correction},
                    {"taught_by", v.provenance.taught_by},
                    {"taught_at", v.provenance.taught_at},
                    {"cloud", Xyz32(v.cloud, v.frame)}});
  }
  return Json{
      {"name", r.name}, {"views", r.views}, {"view_list", std::move(list)}};
}

Json DeletedCategoryJson(const std::string& name, size_t views_removed) {
  return {{"deleted", name}, {"views_removed", views_removed}};
}

Json ToJson(const AuditPage& r) {
  Json list = Json::array();
  for (const storage::AuditEntry& e : r.entries) {
    Json detail = Json::parse(e.detail, nullptr, /*allow_exceptions=*/false);
    if (detail.is_discarded()) detail = e.detail;
    list.push_back({{"id", e.id},
                    {"at", e.at},
                    {"actor", e.actor},
                    {"action", e.action},
                    {"subject", e.subject},
                    {"detail", std::move(detail)}});
  }
  return Json{
      {"entries", std::move(list)},
      {"next_before", r.next_before ? Json(*r.next_before) : Json(nullptr)}};
}

Json ToJson(const AffordanceCounts& r) {
  Json list = Json::array();
  for (const AffordanceCount& a : r.affordances) {
    list.push_back({{"name", a.name},
                    {"instances", a.instances},
                    {"grasp_templates", a.grasp_templates}});
  }
  return Json{{"affordances", std::move(list)},
              {"instances", r.instances},
              {"unknown_rule", models::UnknownRuleName(r.unknown_rule)},
              {"unknown_threshold", r.unknown_threshold}};
}

Json GraspListJson(const std::vector<storage::GraspRecord>& grasps) {
  Json list = Json::array();
  for (const storage::GraspRecord& g : grasps) {
    perception::Pose X_WG;
    X_WG.position = g.p_WG;
    X_WG.orientation = g.R_WG;
    list.push_back({{"id", g.id},
                    {"affordance", g.affordance},
                    {"points", g.point_count},
                    {"frame", g.frame},
                    {"pose", api::ToJson(ToWire(X_WG))},
                    {"table_normal", Vec(g.table_normal)},
                    {"taught_by", g.provenance.taught_by},
                    {"taught_at", g.provenance.taught_at}});
  }
  return Json{{"grasps", std::move(list)}};
}

Json ToJson(const ImportCounts& r) {
  return Json{{"views", r.views},
              {"new_categories", r.new_categories},
              {"affordance_instances", r.affordance_instances},
              {"grasp_templates", r.grasp_templates}};
}

Json ParametersJson(const ServiceOptions& options) {
  const models::GraspParams& g = options.grasp;
  return Json{
      {"good",
       {{"bins", options.good.bins},
        {"sign_rule", perception::SignRuleName(options.good.sign_rule)},
        {"length", 3 * options.good.bins * options.good.bins}}},
      {"category_model",
       {{"count_mode", models::CountModeName(options.category.count_mode)},
        {"scaled_mass", options.category.scaled_mass}}},
      {"affordance",
       {{"unknown_rule",
         models::UnknownRuleName(options.affordance.unknown_rule)},
        {"unknown_threshold", options.affordance.unknown_threshold},
        {"relative_threshold", options.affordance.relative_threshold}}},
      {"grasp",
       {{"spin_image_width", g.spin_image.image_width},
        {"support_length", g.spin_image.support_length},
        {"normal_radius", g.normal_radius},
        {"selection", models::GraspSelectionName(g.selection)},
        {"max_alternatives", g.max_alternatives}}},
      {"limits",
       {{"max_points", options.limits.max_points},
        {"min_points", options.limits.min_points}}}};
}

}  // namespace engram::server::wire
