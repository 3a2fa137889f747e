#include "server/knowledge_bundle.h"

#include <utility>

#include "api/messages.h"
#include "server/cloud_decode.h"
#include "server/wire.h"
#include "server/wire_knowledge.h"

namespace engram::server::wire {
namespace {

using api::Json;

constexpr size_t kMaxProvenanceBytes = 256;

Json Vec(const Eigen::Vector3d& v) { return Json(ToVec3(v)); }

Status CheckProvenance(const Json& v, const std::string& pointer,
                       storage::Provenance& out) {
  ASSIGN_OR_RETURN(std::optional<std::string> by,
                   api::GetOptionalString(v, "taught_by", pointer));
  ASSIGN_OR_RETURN(std::optional<std::string> at,
                   api::GetOptionalString(v, "taught_at", pointer));
  if (by && by->size() > kMaxProvenanceBytes) {
    return api::FieldError(api::Child(pointer, "taught_by"), "too long");
  }
  if (at && at->size() > kMaxProvenanceBytes) {
    return api::FieldError(api::Child(pointer, "taught_at"), "too long");
  }
  out.taught_by = by.value_or("");
  out.taught_at = at.value_or("");
  return OkStatus();
}

StatusOr<const Json*> RequireArray(const Json& v, std::string_view key) {
  const Json* a = api::Find(v, key);
  if (a == nullptr) return static_cast<const Json*>(nullptr);
  if (!a->is_array()) {
    return api::FieldError(api::Child("", key), "expected an array");
  }
  return a;
}

}  // namespace

Json EncodeBundle(const KnowledgeExport& knowledge) {
  auto encode = [](const perception::PointCloud& cloud,
                   const std::string& frame) {
    return api::EncodeCloud(ToWireCloud(cloud, frame),
                            cloud.has_colors() ? api::CloudEncoding::kXyzRgb32
                                               : api::CloudEncoding::kXyz32);
  };
  Json jviews = Json::array();
  for (const storage::ViewRecord& v : knowledge.views) {
    jviews.push_back({{"category", v.category},
                      {"correction", v.correction},
                      {"taught_by", v.provenance.taught_by},
                      {"taught_at", v.provenance.taught_at},
                      {"cloud", encode(v.cloud, v.frame)}});
  }
  Json jinstances = Json::array();
  for (const storage::AffordanceRecord& a : knowledge.instances) {
    jinstances.push_back({{"affordance", a.affordance},
                          {"table_normal", Vec(a.table_normal)},
                          {"taught_by", a.provenance.taught_by},
                          {"taught_at", a.provenance.taught_at},
                          {"cloud", encode(a.cloud, a.frame)}});
  }
  Json jgrasps = Json::array();
  for (const storage::GraspRecord& g : knowledge.grasps) {
    perception::Pose X_WG;
    X_WG.position = g.p_WG;
    X_WG.orientation = g.R_WG;
    jgrasps.push_back({{"affordance", g.affordance},
                       {"table_normal", Vec(g.table_normal)},
                       {"pose", api::ToJson(ToWire(X_WG))},
                       {"taught_by", g.provenance.taught_by},
                       {"taught_at", g.provenance.taught_at},
                       {"cloud", encode(g.cloud, g.frame)}});
  }
  return Json{
      {"format", kBundleFormat},
      {"version", kBundleVersion},
      {"exported_at", knowledge.exported_at},
      {"good",
       {{"bins", knowledge.good.bins},
        {"sign_rule", perception::SignRuleName(knowledge.good.sign_rule)}}},
      {"views", std::move(jviews)},
      {"affordance_instances", std::move(jinstances)},
      {"grasp_templates", std::move(jgrasps)}};
}

StatusOr<PendingImport> DecodeBundle(const Json& bundle,
                                     const api::CloudLimits& limits,
                                     const KnowledgeService& knowledge) {
  RETURN_IF_ERROR(
      api::ExpectObject(bundle, "",
                        {"format", "version", "exported_at", "good", "views",
                         "affordance_instances", "grasp_templates"}));
  ASSIGN_OR_RETURN(const std::string format,
                   api::GetString(bundle, "format", ""));
  if (format != kBundleFormat) {
    return api::FieldError("/format", "expected \"engram-knowledge\"");
  }
  ASSIGN_OR_RETURN(const int64_t version,
                   api::GetInt(bundle, "version", "", 1, 1000000));
  if (version != kBundleVersion) {
    return api::FieldError("/version", "this server reads version 1 bundles");
  }
  // The bundle's own GOOD parameters are informative only: descriptors are
  // recomputed from the raw views with the importer's.
  PendingImport import;

  ASSIGN_OR_RETURN(const Json* views, RequireArray(bundle, "views"));
  for (size_t i = 0; views != nullptr && i < views->size(); ++i) {
    const Json& v = (*views)[i];
    const std::string p = api::Child("/views", i);
    RETURN_IF_ERROR(api::ExpectObject(
        v, p, {"category", "correction", "taught_by", "taught_at", "cloud"}));
    storage::NewView nv;
    ASSIGN_OR_RETURN(nv.category, api::GetString(v, "category", p));
    RETURN_IF_ERROR(api::ValidateName(nv.category, api::Child(p, "category")));
    ASSIGN_OR_RETURN(std::optional<bool> corr,
                     api::GetOptionalBool(v, "correction", p));
    nv.correction = corr.value_or(false);
    RETURN_IF_ERROR(CheckProvenance(v, p, nv.provenance));
    const Json* cloud = api::Find(v, "cloud");
    if (cloud == nullptr)
      return api::FieldError(api::Child(p, "cloud"), "required");
    ASSIGN_OR_RETURN(api::WireCloud wire,
                     api::DecodeCloud(*cloud, api::Child(p, "cloud"), limits));
    ASSIGN_OR_RETURN(nv.cloud,
                     ToPointCloud(wire, api::Child(p, "cloud"), limits));
    nv.frame = wire.frame;
    RETURN_IF_ERROR(knowledge.PrepareImport(std::move(nv), &import)
                        .WithContext(api::Child(p, "cloud")));
  }
  ASSIGN_OR_RETURN(const Json* instances,
                   RequireArray(bundle, "affordance_instances"));
  for (size_t i = 0; instances != nullptr && i < instances->size(); ++i) {
    const Json& v = (*instances)[i];
    const std::string p = api::Child("/affordance_instances", i);
    RETURN_IF_ERROR(api::ExpectObject(
        v, p,
        {"affordance", "table_normal", "taught_by", "taught_at", "cloud"}));
    storage::NewAffordanceInstance a;
    ASSIGN_OR_RETURN(a.affordance, api::GetString(v, "affordance", p));
    RETURN_IF_ERROR(
        api::ValidateName(a.affordance, api::Child(p, "affordance")));
    if (a.affordance == api::kUnknown) {
      return api::FieldError(api::Child(p, "affordance"),
                             "\"Unknown\" is not an affordance");
    }
    ASSIGN_OR_RETURN(std::optional<api::Vec3> n,
                     api::ParseOptionalNormal(v, "table_normal", p));
    a.table_normal = TableNormal(n);
    RETURN_IF_ERROR(CheckProvenance(v, p, a.provenance));
    const Json* cloud = api::Find(v, "cloud");
    if (cloud == nullptr)
      return api::FieldError(api::Child(p, "cloud"), "required");
    ASSIGN_OR_RETURN(api::WireCloud wire,
                     api::DecodeCloud(*cloud, api::Child(p, "cloud"), limits));
    ASSIGN_OR_RETURN(a.cloud,
                     ToPointCloud(wire, api::Child(p, "cloud"), limits));
    a.frame = wire.frame;
    RETURN_IF_ERROR(knowledge.PrepareImport(std::move(a), &import)
                        .WithContext(api::Child(p, "cloud")));
  }
  ASSIGN_OR_RETURN(const Json* grasps, RequireArray(bundle, "grasp_templates"));
  for (size_t i = 0; grasps != nullptr && i < grasps->size(); ++i) {
    const Json& v = (*grasps)[i];
    const std::string p = api::Child("/grasp_templates", i);
    RETURN_IF_ERROR(api::ExpectObject(v, p,
                                      {"affordance", "table_normal", "pose",
                                       "taught_by", "taught_at", "cloud"}));
    storage::NewGraspTemplate g;
    ASSIGN_OR_RETURN(g.affordance, api::GetString(v, "affordance", p));
    RETURN_IF_ERROR(
        api::ValidateName(g.affordance, api::Child(p, "affordance")));
    ASSIGN_OR_RETURN(std::optional<api::Vec3> n,
                     api::ParseOptionalNormal(v, "table_normal", p));
    g.table_normal = TableNormal(n);
    const Json* pose = api::Find(v, "pose");
    if (pose == nullptr)
      return api::FieldError(api::Child(p, "pose"), "required");
    ASSIGN_OR_RETURN(api::WirePose wp,
                     api::ParsePose(*pose, api::Child(p, "pose")));
    ASSIGN_OR_RETURN(Eigen::Quaterniond q,
                     perception::QuaternionFromXyzw(wp.orientation));
    g.p_WG = ToVector(wp.position);
    g.R_WG = q;
    RETURN_IF_ERROR(CheckProvenance(v, p, g.provenance));
    const Json* cloud = api::Find(v, "cloud");
    if (cloud == nullptr)
      return api::FieldError(api::Child(p, "cloud"), "required");
    ASSIGN_OR_RETURN(api::WireCloud wire,
                     api::DecodeCloud(*cloud, api::Child(p, "cloud"), limits));
    ASSIGN_OR_RETURN(g.cloud,
                     ToPointCloud(wire, api::Child(p, "cloud"), limits));
    g.frame = wire.frame;
    RETURN_IF_ERROR(
        knowledge.PrepareImport(std::move(g), &import).WithContext(p));
  }
  return import;
}

}  // namespace engram::server::wire
