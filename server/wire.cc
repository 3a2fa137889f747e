#include "server/wire.h"

#include <cctype>

#include "server/cloud_decode.h"
#include "server/knowledge_results.h"

namespace engram::server::wire {
namespace {

StatusOr<ObjectView> View(const api::WireCloud& wire,
                          const std::optional<api::Vec3>& table_normal,
                          const api::CloudLimits& limits) {
  ObjectView view;
  ASSIGN_OR_RETURN(view.cloud, ToPointCloud(wire, "/cloud", limits));
  view.frame = wire.frame;
  view.table_normal = TableNormal(table_normal);
  return view;
}

template <typename Request>
using Parser = StatusOr<Request> (*)(const api::Json&, const api::CloudLimits&);

// The request body as `parse` decodes it, after the content type.
template <typename Request>
StatusOr<Request> Body(const HttpRequest& request, Parser<Request> parse,
                       const api::CloudLimits& limits) {
  ASSIGN_OR_RETURN(api::Json body,
                   JsonBody(request, api::JsonValueBudget(limits)));
  return parse(body, limits);
}

// The same for a route that names what it teaches ({name}): the name is
// checked first.
template <typename Request>
StatusOr<Request> NamedBody(const HttpRequest& request, Parser<Request> parse,
                            const api::CloudLimits& limits) {
  RETURN_IF_ERROR(NameParam(request).status());
  return Body(request, parse, limits);
}

}  // namespace

bool HasJsonContentType(std::string_view content_type) {
  std::string type(content_type);
  for (char& c : type)
    c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  const std::string want = kJsonContentType;
  if (type.compare(0, want.size(), want) != 0) return false;
  return type.size() == want.size() || type[want.size()] == ';' ||
         type[want.size()] == ' ';
}

StatusOr<api::Json> JsonBody(const HttpRequest& request, size_t max_values) {
  if (!HasJsonContentType(request.content_type)) {
    const std::string type(request.content_type);
    return InvalidArgumentError("Content-Type must be application/json, got '" +
                                (type.empty() ? std::string("(none)") : type) +
                                "'");
  }
  return api::ParseJson(request.body, max_values);
}

StatusOr<api::Json> BundleBody(const HttpRequest& request,
                               const api::CloudLimits& limits) {
  constexpr size_t kBodyBytesAValue = 8;
  return JsonBody(request, api::JsonValueBudget(limits) +
                               request.body.size() / kBodyBytesAValue);
}

Status NameInput(const Status& status) {
  for (std::string_view input : {kCloudInput, kPoseInput}) {
    const std::string_view message = status.message();
    if (message.size() > input.size() + 1 &&
        message.compare(0, input.size(), input) == 0 &&
        message.compare(input.size(), 2, ": ") == 0) {
      return Status(status.code(), "/" + std::string(message));
    }
  }
  return status;
}

StatusOr<std::string> NameParam(const HttpRequest& request) {
  RETURN_IF_ERROR(api::ValidateName(request.param(0), "/name"));
  return request.param(0);
}

StatusOr<size_t> CountParam(const HttpRequest& request, const char* name,
                            size_t fallback, size_t max) {
  const std::optional<std::string> value = request.query_value(name);
  if (!value) return fallback;
  const std::string& a = *value;
  if (a.empty() || a.size() > 9 ||
      a.find_first_not_of("0123456789") != std::string::npos ||
      std::stoul(a) < 1 || std::stoul(a) > max) {
    return InvalidArgumentError("/" + std::string(name) +
                                ": expected a number in 1.." +
                                std::to_string(max) + ", got '" + a + "'");
  }
  return static_cast<size_t>(std::stoul(a));
}

Eigen::Vector3d ToVector(const api::Vec3& v) {
  return Eigen::Vector3d(v[0], v[1], v[2]);
}

Eigen::Vector3d TableNormal(const std::optional<api::Vec3>& normal) {
  return normal ? ToVector(*normal) : Eigen::Vector3d::UnitZ();
}

StatusOr<perception::Pose> ToPose(const api::WirePose& pose) {
  StatusOr<Eigen::Quaterniond> q =
      perception::QuaternionFromXyzw(pose.orientation);
  if (!q.ok()) return q.status().WithContext("/pose/orientation");
  perception::Pose X_WG;
  X_WG.position = ToVector(pose.position);
  X_WG.orientation = *q;
  return X_WG;
}

StatusOr<models::Workspace> ToWorkspace(const api::WireWorkspace& ws) {
  models::Workspace w;
  if (ws.base) {
    w.base_position = ToVector(*ws.base);
    w.max_reach = ws.max_reach;
  }
  if (ws.box_min && ws.box_max) {
    w.box_min = ToVector(*ws.box_min);
    w.box_max = ToVector(*ws.box_max);
  }
  RETURN_IF_ERROR(models::ValidateWorkspace(w).WithContext("/workspace"));
  return w;
}

StatusOr<RecognizeInput> DecodeRecognize(const HttpRequest& request,
                                         const api::CloudLimits& limits) {
  ASSIGN_OR_RETURN(api::RecognizeRequest r,
                   Body(request, api::ParseRecognizeRequest, limits));
  RecognizeInput in;
  ASSIGN_OR_RETURN(in.view, View(r.cloud, r.table_normal, limits));
  in.top = r.top;
  return in;
}

StatusOr<TeachViewInput> DecodeTeachView(const HttpRequest& request,
                                         const api::CloudLimits& limits) {
  ASSIGN_OR_RETURN(api::TeachViewRequest r,
                   NamedBody(request, api::ParseTeachViewRequest, limits));
  TeachViewInput in;
  in.category = request.param(0);
  ASSIGN_OR_RETURN(in.view, View(r.cloud, std::nullopt, limits));
  in.correction = r.correction;
  if (in.category == api::kUnknown) {
    return api::FieldError("/name",
                           "\"Unknown\" is the answer for an object of no "
                           "taught category, not a category");
  }
  return in;
}

StatusOr<TeachAffordanceInput> DecodeTeachAffordance(
    const HttpRequest& request, const api::CloudLimits& limits) {
  ASSIGN_OR_RETURN(
      api::TeachAffordanceRequest r,
      NamedBody(request, api::ParseTeachAffordanceRequest, limits));
  TeachAffordanceInput in;
  in.affordance = request.param(0);
  ASSIGN_OR_RETURN(in.view, View(r.cloud, r.table_normal, limits));
  if (in.affordance == api::kUnknown) {
    return api::FieldError("/name", "\"Unknown\" is not an affordance");
  }
  return in;
}

StatusOr<TeachGraspInput> DecodeTeachGrasp(const HttpRequest& request,
                                           const api::CloudLimits& limits) {
  ASSIGN_OR_RETURN(api::TeachGraspRequest r,
                   Body(request, api::ParseTeachGraspRequest, limits));
  TeachGraspInput in;
  ASSIGN_OR_RETURN(in.view, View(r.cloud, r.table_normal, limits));
  ASSIGN_OR_RETURN(in.X_WG, ToPose(r.pose));
  in.affordance = r.affordance;
  return in;
}

StatusOr<PlanGraspInput> DecodePlanGrasp(const HttpRequest& request,
                                         const api::CloudLimits& limits) {
  ASSIGN_OR_RETURN(api::PlanGraspRequest r,
                   Body(request, api::ParsePlanGraspRequest, limits));
  PlanGraspInput in;
  ASSIGN_OR_RETURN(in.view, View(r.cloud, r.table_normal, limits));
  if (r.workspace) {
    ASSIGN_OR_RETURN(in.workspace, ToWorkspace(*r.workspace));
  }
  in.affordance = r.affordance;
  return in;
}

}  // namespace engram::server::wire
