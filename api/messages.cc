#include "api/messages.h"

#include <cmath>

#include "common/names.h"

namespace engram::api {
namespace {

Json Vec(const Vec3& v) { return Json::array({v[0], v[1], v[2]}); }

StatusOr<WireCloud> RequireCloud(const Json& body, const CloudLimits& limits) {
  const Json* cloud = Find(body, "cloud");
  if (cloud == nullptr) return FieldError("/cloud", "required");
  return DecodeCloud(*cloud, "/cloud", limits);
}

void PutNormal(Json& out, const std::optional<Vec3>& n) {
  if (n) out["table_normal"] = Vec(*n);
}

StatusOr<std::optional<Vec3>> OptionalVec(const Json& obj, std::string_view key,
                                          const std::string& pointer) {
  return GetOptionalVector<3>(obj, key, pointer);
}

Json ToJson(const AffordanceWire& a) {
  Json out = {{"name", a.name}, {"known", a.known}};
  if (a.distance) out["distance"] = *a.distance;
  if (a.nearest_instance) out["nearest_instance"] = *a.nearest_instance;
  return out;
}

StatusOr<AffordanceWire> ParseAffordanceWire(const Json& v,
                                             const std::string& pointer) {
  if (!v.is_object()) return FieldError(pointer, "expected an object");
  AffordanceWire a;
  ASSIGN_OR_RETURN(a.name, GetString(v, "name", pointer));
  ASSIGN_OR_RETURN(std::optional<bool> known,
                   GetOptionalBool(v, "known", pointer));
  a.known = known.value_or(false);
  ASSIGN_OR_RETURN(a.distance, GetOptionalNumber(v, "distance", pointer));
  ASSIGN_OR_RETURN(
      a.nearest_instance,
      GetOptionalInt(v, "nearest_instance", pointer, INT64_MIN, INT64_MAX));
  return a;
}

Json ToJson(const GraspCandidateWire& g) {
  return {{"pose", ToJson(g.pose)},
          {"key_point", Vec(g.key_point)},
          {"template_id", g.template_id},
          {"score", g.score}};
}

StatusOr<GraspCandidateWire> ParseCandidate(const Json& v,
                                            const std::string& pointer) {
  if (!v.is_object()) return FieldError(pointer, "expected an object");
  GraspCandidateWire g;
  const Json* pose = Find(v, "pose");
  if (pose == nullptr) return FieldError(Child(pointer, "pose"), "required");
  ASSIGN_OR_RETURN(g.pose, ParsePose(*pose, Child(pointer, "pose")));
  ASSIGN_OR_RETURN(g.key_point, GetVector<3>(v, "key_point", pointer));
  ASSIGN_OR_RETURN(g.template_id,
                   GetInt(v, "template_id", pointer, INT64_MIN, INT64_MAX));
  ASSIGN_OR_RETURN(g.score, GetNumber(v, "score", pointer));
  return g;
}

}  // namespace

Status ValidateName(std::string_view name, const std::string& pointer) {
  if (name.empty()) return FieldError(pointer, "a name must not be empty");
  if (name.size() > kMaxNameLength) {
    return FieldError(pointer, "a name has at most 64 characters, got " +
                                   std::to_string(name.size()));
  }
  for (size_t i = 0; i < name.size(); ++i) {
    if (IsNameCharacter(name[i], i)) continue;
    const unsigned char c = static_cast<unsigned char>(name[i]);
    std::string what;
    if (c >= 0x80) {
      what = "a non-ASCII byte";
    } else if (c < 0x20 || c == 0x7f) {
      what = "a control character";
    } else {
      what = std::string("'") + static_cast<char>(c) + "'";
    }
    return FieldError(pointer, "character " + std::to_string(i) + " is " +
                                   what +
                                   "; names use letters, digits, '_', '-' "
                                   "and '.', starting with a letter or digit");
  }
  return OkStatus();
}

StatusOr<WirePose> ParsePose(const Json& v, const std::string& pointer) {
  RETURN_IF_ERROR(ExpectObject(v, pointer, {"position", "orientation"}));
  WirePose pose;
  ASSIGN_OR_RETURN(pose.position, GetVector<3>(v, "position", pointer));
  ASSIGN_OR_RETURN(pose.orientation, GetVector<4>(v, "orientation", pointer));
  double norm = 0;
  for (double q : pose.orientation) norm += q * q;
  norm = std::sqrt(norm);
  if (std::fabs(norm - 1.0) > 1e-3) {
    return FieldError(Child(pointer, "orientation"),
                      "not a unit quaternion [qx, qy, qz, qw] (norm " +
                          std::to_string(norm) + ")");
  }
  for (double& q : pose.orientation) q /= norm;
  return pose;
}

Json ToJson(const WirePose& pose) {
  return {
      {"position", Vec(pose.position)},
      {"orientation", Json::array({pose.orientation[0], pose.orientation[1],
                                   pose.orientation[2], pose.orientation[3]})}};
}

StatusOr<std::optional<Vec3>> ParseOptionalNormal(const Json& obj,
                                                  std::string_view key,
                                                  const std::string& pointer) {
  ASSIGN_OR_RETURN(std::optional<Vec3> n, OptionalVec(obj, key, pointer));
  if (!n) return n;
  const double norm =
      std::sqrt((*n)[0] * (*n)[0] + (*n)[1] * (*n)[1] + (*n)[2] * (*n)[2]);
  if (!(norm > 1e-9)) {
    return FieldError(Child(pointer, key), "the normal must not be zero");
  }
  for (double& x : *n) x /= norm;
  return n;
}

StatusOr<TeachViewRequest> ParseTeachViewRequest(const Json& body,
                                                 const CloudLimits& limits) {
  RETURN_IF_ERROR(ExpectObject(body, "", {"cloud", "correction"}));
  TeachViewRequest r;
  ASSIGN_OR_RETURN(std::optional<bool> correction,
                   GetOptionalBool(body, "correction", ""));
  r.correction = correction.value_or(false);
  ASSIGN_OR_RETURN(r.cloud, RequireCloud(body, limits));
  return r;
}

Json ToJson(const TeachViewRequest& r, CloudEncoding encoding) {
  return {{"cloud", EncodeCloud(r.cloud, encoding)},
          {"correction", r.correction}};
}

StatusOr<RecognizeRequest> ParseRecognizeRequest(const Json& body,
                                                 const CloudLimits& limits) {
  RETURN_IF_ERROR(ExpectObject(body, "", {"cloud", "table_normal", "top"}));
  RecognizeRequest r;
  ASSIGN_OR_RETURN(r.table_normal,
                   ParseOptionalNormal(body, "table_normal", ""));
  ASSIGN_OR_RETURN(std::optional<int64_t> top,
                   GetOptionalInt(body, "top", "", 1, 100));
  r.top = static_cast<int>(top.value_or(5));
  ASSIGN_OR_RETURN(r.cloud, RequireCloud(body, limits));
  return r;
}

Json ToJson(const RecognizeRequest& r, CloudEncoding encoding) {
  Json out = {{"cloud", EncodeCloud(r.cloud, encoding)}, {"top", r.top}};
  PutNormal(out, r.table_normal);
  return out;
}

StatusOr<TeachAffordanceRequest> ParseTeachAffordanceRequest(
    const Json& body, const CloudLimits& limits) {
  RETURN_IF_ERROR(ExpectObject(body, "", {"cloud", "table_normal"}));
  TeachAffordanceRequest r;
  ASSIGN_OR_RETURN(r.table_normal,
                   ParseOptionalNormal(body, "table_normal", ""));
  ASSIGN_OR_RETURN(r.cloud, RequireCloud(body, limits));
  return r;
}

Json ToJson(const TeachAffordanceRequest& r, CloudEncoding encoding) {
  Json out = {{"cloud", EncodeCloud(r.cloud, encoding)}};
  PutNormal(out, r.table_normal);
  return out;
}

StatusOr<TeachGraspRequest> ParseTeachGraspRequest(const Json& body,
                                                   const CloudLimits& limits) {
  RETURN_IF_ERROR(
      ExpectObject(body, "", {"cloud", "affordance", "pose", "table_normal"}));
  TeachGraspRequest r;
  ASSIGN_OR_RETURN(r.affordance, GetString(body, "affordance", ""));
  RETURN_IF_ERROR(ValidateName(r.affordance, "/affordance"));
  if (r.affordance == kUnknown) {
    return FieldError("/affordance", "\"Unknown\" is not an affordance");
  }
  const Json* pose = Find(body, "pose");
  if (pose == nullptr) return FieldError("/pose", "required");
  ASSIGN_OR_RETURN(r.pose, ParsePose(*pose, "/pose"));
  ASSIGN_OR_RETURN(r.table_normal,
                   ParseOptionalNormal(body, "table_normal", ""));
  ASSIGN_OR_RETURN(r.cloud, RequireCloud(body, limits));
  return r;
}

Json ToJson(const TeachGraspRequest& r, CloudEncoding encoding) {
  Json out = {{"cloud", EncodeCloud(r.cloud, encoding)},
              {"affordance", r.affordance},
              {"pose", ToJson(r.pose)}};
  PutNormal(out, r.table_normal);
  return out;
}

StatusOr<PlanGraspRequest> ParsePlanGraspRequest(const Json& body,
                                                 const CloudLimits& limits) {
  RETURN_IF_ERROR(ExpectObject(
      body, "", {"cloud", "table_normal", "affordance", "workspace"}));
  PlanGraspRequest r;
  ASSIGN_OR_RETURN(r.table_normal,
                   ParseOptionalNormal(body, "table_normal", ""));
  ASSIGN_OR_RETURN(r.affordance, GetOptionalString(body, "affordance", ""));
  if (r.affordance) RETURN_IF_ERROR(ValidateName(*r.affordance, "/affordance"));
  if (const Json* ws = Find(body, "workspace")) {
    RETURN_IF_ERROR(
        ExpectObject(*ws, "/workspace", {"base", "max_reach", "box"}));
    WireWorkspace w;
    ASSIGN_OR_RETURN(w.base, OptionalVec(*ws, "base", "/workspace"));
    ASSIGN_OR_RETURN(std::optional<double> reach,
                     GetOptionalNumber(*ws, "max_reach", "/workspace"));
    if (w.base.has_value() != reach.has_value()) {
      return FieldError(w.base ? "/workspace/max_reach" : "/workspace/base",
                        "base and max_reach go together");
    }
    if (reach && *reach <= 0) {
      return FieldError("/workspace/max_reach", "must be positive");
    }
    w.max_reach = reach.value_or(0.0);
    if (const Json* box = Find(*ws, "box")) {
      RETURN_IF_ERROR(ExpectObject(*box, "/workspace/box", {"min", "max"}));
      ASSIGN_OR_RETURN(Vec3 lo, GetVector<3>(*box, "min", "/workspace/box"));
      ASSIGN_OR_RETURN(Vec3 hi, GetVector<3>(*box, "max", "/workspace/box"));
      for (size_t i = 0; i < 3; ++i) {
        if (lo[i] > hi[i]) {
          return FieldError("/workspace/box/min",
                            "min must not exceed max on any axis");
        }
      }
      w.box_min = lo;
      w.box_max = hi;
    }
    r.workspace = w;
  }
  ASSIGN_OR_RETURN(r.cloud, RequireCloud(body, limits));
  return r;
}

Json ToJson(const PlanGraspRequest& r, CloudEncoding encoding) {
  Json out = {{"cloud", EncodeCloud(r.cloud, encoding)}};
  PutNormal(out, r.table_normal);
  if (r.affordance) out["affordance"] = *r.affordance;
  if (r.workspace) {
    Json ws = Json::object();
    if (r.workspace->base) {
      ws["base"] = Vec(*r.workspace->base);
      ws["max_reach"] = r.workspace->max_reach;
    }
    if (r.workspace->box_min && r.workspace->box_max) {
      ws["box"] = {{"min", Vec(*r.workspace->box_min)},
                   {"max", Vec(*r.workspace->box_max)}};
    }
    out["workspace"] = std::move(ws);
  }
  return out;
}

StatusOr<CreateTokenRequest> ParseCreateTokenRequest(const Json& body) {
  RETURN_IF_ERROR(ExpectObject(body, "", {"name", "role", "robots"}));
  CreateTokenRequest r;
  ASSIGN_OR_RETURN(r.name, GetString(body, "name", ""));
  RETURN_IF_ERROR(ValidateName(r.name, "/name"));
  ASSIGN_OR_RETURN(r.role, GetString(body, "role", ""));
  if (r.role != "admin" && r.role != "teacher" && r.role != "robot" &&
      r.role != "reader") {
    return FieldError("/role", "'" + r.role +
                                   "' is not one of admin, teacher, robot, "
                                   "reader");
  }
  if (body.contains("robots")) {
    const Json& robots = body["robots"];
    if (!robots.is_array() || robots.size() > 1000) {
      return FieldError("/robots", "expected an array of at most 1000 names");
    }
    for (size_t i = 0; i < robots.size(); ++i) {
      const std::string at = "/robots/" + std::to_string(i);
      if (!robots[i].is_string()) return FieldError(at, "expected a name");
      RETURN_IF_ERROR(ValidateName(robots[i].get<std::string>(), at));
      r.robots.push_back(robots[i].get<std::string>());
    }
  }
  return r;
}

Json ToJson(const TeachViewResponse& r) {
  return {{"view_id", r.view_id},
          {"category", r.category},
          {"correction", r.correction},
          {"created_category", r.created_category},
          {"category_views", r.category_views}};
}

StatusOr<TeachViewResponse> ParseTeachViewResponse(const Json& v) {
  TeachViewResponse r;
  ASSIGN_OR_RETURN(r.view_id, GetInt(v, "view_id", "", 0, INT64_MAX));
  ASSIGN_OR_RETURN(r.category, GetString(v, "category", ""));
  ASSIGN_OR_RETURN(std::optional<bool> c, GetOptionalBool(v, "correction", ""));
  r.correction = c.value_or(false);
  ASSIGN_OR_RETURN(std::optional<bool> created,
                   GetOptionalBool(v, "created_category", ""));
  r.created_category = created.value_or(false);
  ASSIGN_OR_RETURN(const int64_t views,
                   GetInt(v, "category_views", "", 0, INT64_MAX));
  r.category_views = static_cast<uint64_t>(views);
  return r;
}

Json ToJson(const RecognizeResponse& r) {
  Json scores = Json::array();
  for (const ScoreWire& s : r.scores) {
    scores.push_back({{"category", s.category},
                      {"posterior", s.posterior},
                      {"log_likelihood", s.log_likelihood}});
  }
  Json out = {
      {"category", r.category ? Json(*r.category) : Json(nullptr)},
      {"known", r.known},
      {"nearest", r.nearest ? Json(*r.nearest) : Json(nullptr)},
      {"confidence", r.confidence ? Json(*r.confidence) : Json(nullptr)},
      {"novelty", r.novelty ? Json(*r.novelty) : Json(nullptr)},
      {"scores", std::move(scores)},
      {"affordance", ToJson(r.affordance)},
      {"object",
       {{"box_center", Vec(r.object.box_center)},
        {"box_dimensions", Vec(r.object.box_dimensions)},
        {"points", r.object.points}}},
      {"frame", r.frame}};
  if (!r.reason.empty()) out["reason"] = r.reason;
  return out;
}

StatusOr<RecognizeResponse> ParseRecognizeResponse(const Json& v) {
  RecognizeResponse r;
  ASSIGN_OR_RETURN(r.category, GetOptionalString(v, "category", ""));
  ASSIGN_OR_RETURN(std::optional<std::string> reason,
                   GetOptionalString(v, "reason", ""));
  r.reason = reason.value_or("");
  // Absent from servers without the open-set answer.
  ASSIGN_OR_RETURN(std::optional<bool> known, GetOptionalBool(v, "known", ""));
  r.known = known.value_or(r.category.has_value());
  ASSIGN_OR_RETURN(r.nearest, GetOptionalString(v, "nearest", ""));
  ASSIGN_OR_RETURN(r.confidence, GetOptionalNumber(v, "confidence", ""));
  ASSIGN_OR_RETURN(r.novelty, GetOptionalNumber(v, "novelty", ""));
  const Json* scores = Find(v, "scores");
  if (scores == nullptr || !scores->is_array()) {
    return FieldError("/scores", "expected an array");
  }
  for (size_t i = 0; i < scores->size(); ++i) {
    const std::string p = Child("/scores", i);
    ScoreWire s;
    ASSIGN_OR_RETURN(s.category, GetString((*scores)[i], "category", p));
    ASSIGN_OR_RETURN(s.posterior, GetNumber((*scores)[i], "posterior", p));
    ASSIGN_OR_RETURN(s.log_likelihood,
                     GetNumber((*scores)[i], "log_likelihood", p));
    r.scores.push_back(std::move(s));
  }
  const Json* aff = Find(v, "affordance");
  if (aff == nullptr) return FieldError("/affordance", "required");
  ASSIGN_OR_RETURN(r.affordance, ParseAffordanceWire(*aff, "/affordance"));
  if (const Json* obj = Find(v, "object")) {
    ASSIGN_OR_RETURN(r.object.box_center,
                     GetVector<3>(*obj, "box_center", "/object"));
    ASSIGN_OR_RETURN(r.object.box_dimensions,
                     GetVector<3>(*obj, "box_dimensions", "/object"));
    ASSIGN_OR_RETURN(const int64_t n,
                     GetInt(*obj, "points", "/object", 0, INT64_MAX));
    r.object.points = static_cast<uint64_t>(n);
  }
  ASSIGN_OR_RETURN(std::optional<std::string> frame,
                   GetOptionalString(v, "frame", ""));
  r.frame = frame.value_or("");
  return r;
}

Json ToJson(const TeachAffordanceResponse& r) {
  return {{"instance_id", r.instance_id},
          {"affordance", r.affordance},
          {"affordance_instances", r.affordance_instances}};
}

StatusOr<TeachAffordanceResponse> ParseTeachAffordanceResponse(const Json& v) {
  TeachAffordanceResponse r;
  ASSIGN_OR_RETURN(r.instance_id, GetInt(v, "instance_id", "", 0, INT64_MAX));
  ASSIGN_OR_RETURN(r.affordance, GetString(v, "affordance", ""));
  ASSIGN_OR_RETURN(const int64_t n,
                   GetInt(v, "affordance_instances", "", 0, INT64_MAX));
  r.affordance_instances = static_cast<uint64_t>(n);
  return r;
}

Json ToJson(const TeachGraspResponse& r) {
  return {{"template_id", r.template_id},
          {"affordance", r.affordance},
          {"key_point", Vec(r.key_point)},
          {"radius", r.radius}};
}

StatusOr<TeachGraspResponse> ParseTeachGraspResponse(const Json& v) {
  TeachGraspResponse r;
  ASSIGN_OR_RETURN(r.template_id, GetInt(v, "template_id", "", 0, INT64_MAX));
  ASSIGN_OR_RETURN(r.affordance, GetString(v, "affordance", ""));
  ASSIGN_OR_RETURN(r.key_point, GetVector<3>(v, "key_point", ""));
  ASSIGN_OR_RETURN(r.radius, GetNumber(v, "radius", ""));
  return r;
}

Json ToJson(const PlanGraspResponse& r) {
  Json alts = Json::array();
  for (const GraspCandidateWire& g : r.alternatives) alts.push_back(ToJson(g));
  Json out = {{"found", r.found},
              {"affordance", ToJson(r.affordance)},
              {"alternatives", std::move(alts)},
              {"frame", r.frame}};
  out["grasp"] = r.grasp ? ToJson(*r.grasp) : Json(nullptr);
  if (!r.reason.empty()) out["reason"] = r.reason;
  return out;
}

StatusOr<PlanGraspResponse> ParsePlanGraspResponse(const Json& v) {
  PlanGraspResponse r;
  ASSIGN_OR_RETURN(std::optional<bool> found, GetOptionalBool(v, "found", ""));
  if (!found) return FieldError("/found", "required");
  r.found = *found;
  ASSIGN_OR_RETURN(std::optional<std::string> reason,
                   GetOptionalString(v, "reason", ""));
  r.reason = reason.value_or("");
  if (const Json* aff = Find(v, "affordance")) {
    ASSIGN_OR_RETURN(r.affordance, ParseAffordanceWire(*aff, "/affordance"));
  }
  if (const Json* g = Find(v, "grasp")) {
    ASSIGN_OR_RETURN(GraspCandidateWire c, ParseCandidate(*g, "/grasp"));
    r.grasp = c;
  }
  if (const Json* alts = Find(v, "alternatives")) {
    if (!alts->is_array()) return FieldError("/alternatives", "not an array");
    for (size_t i = 0; i < alts->size(); ++i) {
      ASSIGN_OR_RETURN(GraspCandidateWire c,
                       ParseCandidate((*alts)[i], Child("/alternatives", i)));
      r.alternatives.push_back(c);
    }
  }
  ASSIGN_OR_RETURN(std::optional<std::string> frame,
                   GetOptionalString(v, "frame", ""));
  r.frame = frame.value_or("");
  return r;
}

Json ToJson(const CategoryList& r) {
  Json cats = Json::array();
  for (const CategorySummary& c : r.categories) {
    cats.push_back(
        {{"name", c.name}, {"views", c.views}, {"corrections", c.corrections}});
  }
  return {{"categories", std::move(cats)}, {"total_views", r.total_views}};
}

StatusOr<CategoryList> ParseCategoryList(const Json& v) {
  CategoryList r;
  const Json* cats = Find(v, "categories");
  if (cats == nullptr || !cats->is_array()) {
    return FieldError("/categories", "expected an array");
  }
  for (size_t i = 0; i < cats->size(); ++i) {
    const std::string p = Child("/categories", i);
    CategorySummary c;
    ASSIGN_OR_RETURN(c.name, GetString((*cats)[i], "name", p));
    ASSIGN_OR_RETURN(const int64_t views,
                     GetInt((*cats)[i], "views", p, 0, INT64_MAX));
    ASSIGN_OR_RETURN(const int64_t corr,
                     GetInt((*cats)[i], "corrections", p, 0, INT64_MAX));
    c.views = static_cast<uint64_t>(views);
    c.corrections = static_cast<uint64_t>(corr);
    r.categories.push_back(std::move(c));
  }
  ASSIGN_OR_RETURN(const int64_t total,
                   GetInt(v, "total_views", "", 0, INT64_MAX));
  r.total_views = static_cast<uint64_t>(total);
  return r;
}

}  // namespace engram::api
