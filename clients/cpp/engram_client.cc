#include "clients/cpp/engram_client.h"

#include <algorithm>
#include <cstdlib>

#include "api/errors.h"
#include "api/routes.h"
#include "common/check.h"

// cpp-httplib last: its macros clash with Eigen.
#include <httplib.h>

namespace engram::client {

using api::Json;

class Client::Impl {
 public:
  explicit Impl(const ClientOptions& o) : http(o.host, o.port) {
    http.set_keep_alive(true);
    http.set_tcp_nodelay(true);
    const time_t sec = o.timeout_ms / 1000;
    const time_t usec = (o.timeout_ms % 1000) * 1000;
    http.set_connection_timeout(sec, usec);
    http.set_read_timeout(sec, usec);
    http.set_write_timeout(sec, usec);
  }
  httplib::Client http;
};

std::string EncodePathSegment(const std::string& segment) {
  return api::EncodePathSegment(segment);
}

namespace {

using api::RouteId;

// The path of a row of the route table (api/routes.h) with `params`, which
// every caller here gives in full: a missing one is a bug of this file.
std::string PathOf(RouteId id,
                   const std::map<std::string, std::string>& params = {}) {
  StatusOr<std::string> path = api::RoutePath(id, params);
  KS_CHECK(path.ok()) << path.status().ToString();
  return *std::move(path);
}

std::string MethodOf(RouteId id) {
  return std::string(api::RouteFor(id).method);
}

// A route on one tracked object; InvalidArgument for a negative TrackID,
// which no route admits (nothing is sent).
StatusOr<std::string> TrackPath(RouteId id, const std::string& robot,
                                int64_t track_id) {
  if (track_id < 0) {
    return InvalidArgumentError("track_id: must be >= 0, got " +
                                std::to_string(track_id));
  }
  return PathOf(id, {{"robot", robot}, {"track_id", std::to_string(track_id)}});
}

// A by-TrackID body with the epoch the caller sends back, if any.
Json WithEpoch(Json body, const std::optional<std::string>& epoch) {
  if (epoch) body["epoch"] = *epoch;
  return body;
}

Json WorkspaceJson(const api::WireWorkspace& w) {
  Json ws = Json::object();
  if (w.base) {
    ws["base"] = {(*w.base)[0], (*w.base)[1], (*w.base)[2]};
    ws["max_reach"] = w.max_reach;
  }
  if (w.box_min && w.box_max) {
    ws["box"] = {{"min", {(*w.box_min)[0], (*w.box_min)[1], (*w.box_min)[2]}},
                 {"max", {(*w.box_max)[0], (*w.box_max)[1], (*w.box_max)[2]}}};
  }
  return ws;
}

}  // namespace

Client::Client(ClientOptions options)
    : options_(std::move(options)), impl_(std::make_unique<Impl>(options_)) {}

Client::~Client() = default;

Status Client::Issue(const std::string& method, const std::string& path,
                     const std::string& body, const std::string& content_type,
                     const std::optional<std::string>& token) {
  last_.method = method;
  last_.path = path;
  last_.response = RawResponse();
  if (method != "GET" && method != "POST" && method != "DELETE" &&
      method != "PUT") {
    return InvalidArgumentError("unsupported method " + method);
  }
  httplib::Headers headers;
  const std::string& bearer = token ? *token : options_.token;
  if (!bearer.empty()) headers.emplace("Authorization", "Bearer " + bearer);
  const int64_t after =
      std::max(read_after_, options_.read_your_writes ? last_change_ : 0);
  if (after > 0) {
    headers.emplace("X-Engram-After-Change", std::to_string(after));
  }
  auto issue = [&]() -> httplib::Result {
    if (method == "GET") return impl_->http.Get(path.c_str(), headers);
    if (method == "DELETE") return impl_->http.Delete(path.c_str(), headers);
    if (method == "PUT") {
      return impl_->http.Put(path.c_str(), headers, body, content_type.c_str());
    }
    return impl_->http.Post(path.c_str(), headers, body, content_type.c_str());
  };
  httplib::Result res = issue();
  if (!res) {
    return UnavailableError("engramd at " + options_.host + ":" +
                            std::to_string(options_.port) + " did not answer " +
                            method + " " + path + ": " +
                            httplib::to_string(res.error()));
  }
  last_.response.status = res->status;
  last_.response.body = std::move(res->body);
  last_.response.content_type = res->get_header_value("Content-Type");
  const std::string change = res->get_header_value("X-Engram-Change");
  if (!change.empty()) {
    last_change_ = std::max<int64_t>(last_change_,
                                     std::strtoll(change.c_str(), nullptr, 10));
  }
  return OkStatus();
}

StatusOr<RawResponse> Client::Send(const std::string& method,
                                   const std::string& path,
                                   const std::string& body,
                                   const std::string& content_type,
                                   const std::optional<std::string>& token) {
  RETURN_IF_ERROR(Issue(method, path, body, content_type, token));
  return last_.response;
}

StatusOr<Json> Client::Call(const std::string& method, const std::string& path,
                            const Json* body) {
  const std::string text =
      body == nullptr
          ? std::string()
          : body->dump(-1, ' ', false, Json::error_handler_t::replace);
  RETURN_IF_ERROR(Issue(method, path, text, "application/json", std::nullopt));
  const RawResponse& res = last_.response;
  if (res.status < 200 || res.status >= 300) {
    return api::StatusFromErrorBody(res.status, res.body);
  }
  StatusOr<Json> parsed = api::ParseJson(res.body);
  if (!parsed.ok()) {
    return DataLossError("the answer to " + method + " " + path +
                         " is not JSON: " + parsed.status().message());
  }
  return parsed;
}

api::CloudEncoding Client::EncodingFor(const api::WireCloud& cloud) const {
  if (options_.send_colors && options_.encoding == api::CloudEncoding::kXyz32 &&
      !cloud.colors.empty()) {
    return api::CloudEncoding::kXyzRgb32;
  }
  return options_.encoding;
}

StatusOr<Json> Client::Route(RouteId id,
                             const std::map<std::string, std::string>& params,
                             const Json* body) {
  return Call(MethodOf(id), PathOf(id, params), body);
}

StatusOr<Json> Client::Health() { return Route(RouteId::kHealth, {}, nullptr); }
StatusOr<Json> Client::Info() { return Route(RouteId::kInfo, {}, nullptr); }

StatusOr<std::string> Client::Metrics() {
  ASSIGN_OR_RETURN(RawResponse res, Send(MethodOf(RouteId::kMetrics),
                                         PathOf(RouteId::kMetrics)));
  if (res.status != 200) return api::StatusFromErrorBody(res.status, res.body);
  return res.body;
}

StatusOr<api::RecognizeResponse> Client::Recognize(
    const api::RecognizeRequest& r) {
  const Json body = api::ToJson(r, EncodingFor(r.cloud));
  ASSIGN_OR_RETURN(Json out, Route(RouteId::kRecognize, {}, &body));
  return api::ParseRecognizeResponse(out);
}

StatusOr<api::TeachViewResponse> Client::TeachView(
    const std::string& category, const api::TeachViewRequest& r) {
  const Json body = api::ToJson(r, EncodingFor(r.cloud));
  ASSIGN_OR_RETURN(Json out,
                   Route(RouteId::kTeachView, {{"name", category}}, &body));
  return api::ParseTeachViewResponse(out);
}

StatusOr<api::CategoryList> Client::ListCategories() {
  ASSIGN_OR_RETURN(Json out, Route(RouteId::kListCategories, {}, nullptr));
  return api::ParseCategoryList(out);
}

StatusOr<Json> Client::GetCategory(const std::string& name) {
  return Route(RouteId::kGetCategory, {{"name", name}}, nullptr);
}

StatusOr<Json> Client::DeleteCategory(const std::string& name) {
  return Route(RouteId::kDeleteCategory, {{"name", name}}, nullptr);
}

StatusOr<api::TeachAffordanceResponse> Client::TeachAffordance(
    const std::string& affordance, const api::TeachAffordanceRequest& r) {
  const Json body = api::ToJson(r, EncodingFor(r.cloud));
  ASSIGN_OR_RETURN(Json out, Route(RouteId::kTeachAffordance,
                                   {{"name", affordance}}, &body));
  return api::ParseTeachAffordanceResponse(out);
}

StatusOr<Json> Client::ListAffordances() {
  return Route(RouteId::kListAffordances, {}, nullptr);
}

StatusOr<api::TeachGraspResponse> Client::TeachGrasp(
    const api::TeachGraspRequest& r) {
  const Json body = api::ToJson(r, EncodingFor(r.cloud));
  ASSIGN_OR_RETURN(Json out, Route(RouteId::kTeachGrasp, {}, &body));
  return api::ParseTeachGraspResponse(out);
}

StatusOr<Json> Client::ListGrasps() {
  return Route(RouteId::kListGrasps, {}, nullptr);
}

StatusOr<api::PlanGraspResponse> Client::PlanGrasp(
    const api::PlanGraspRequest& r) {
  const Json body = api::ToJson(r, EncodingFor(r.cloud));
  ASSIGN_OR_RETURN(Json out, Route(RouteId::kPlanGrasp, {}, &body));
  return api::ParsePlanGraspResponse(out);
}

StatusOr<Json> Client::Export() { return Route(RouteId::kExport, {}, nullptr); }

StatusOr<Json> Client::Import(const Json& bundle) {
  return Route(RouteId::kImport, {}, &bundle);
}

StatusOr<api::SceneResponse> Client::PostScene(const std::string& robot,
                                               const api::SceneRequest& r) {
  api::CloudEncoding encoding = EncodingFor(r.cloud.cloud);
  if (r.cloud.cloud.encoding == api::CloudEncoding::kPcd) {
    encoding = api::CloudEncoding::kPcd;
  } else if (encoding == api::CloudEncoding::kPcd ||
             (r.cloud.height > 1 && encoding == api::CloudEncoding::kPoints)) {
    encoding = api::CloudEncoding::kXyz32;  // points to send; JSON has no NaN
  }
  const Json body = api::ToJson(r, encoding);
  ASSIGN_OR_RETURN(Json out,
                   Route(RouteId::kPostScene, {{"robot", robot}}, &body));
  return api::ParseSceneResponse(out);
}

StatusOr<Json> Client::ListRobots() {
  return Route(RouteId::kListRobots, {}, nullptr);
}

StatusOr<api::RobotSummaryWire> Client::GetRobot(const std::string& robot) {
  ASSIGN_OR_RETURN(Json out,
                   Route(RouteId::kGetRobot, {{"robot", robot}}, nullptr));
  return api::ParseRobotSummary(out);
}

StatusOr<api::ObjectListResponse> Client::ListObjects(
    const std::string& robot) {
  ASSIGN_OR_RETURN(Json out,
                   Route(RouteId::kListObjects, {{"robot", robot}}, nullptr));
  return api::ParseObjectListResponse(out);
}

StatusOr<api::SceneObjectWire> Client::GetObject(
    const std::string& robot, int64_t track_id,
    const std::optional<std::string>& epoch) {
  last_ = Exchange();  // a refused TrackID sends nothing
  ASSIGN_OR_RETURN(std::string path,
                   TrackPath(RouteId::kGetObject, robot, track_id));
  if (epoch) path += "?epoch=" + EncodePathSegment(*epoch);
  ASSIGN_OR_RETURN(Json out,
                   Call(MethodOf(RouteId::kGetObject), path, nullptr));
  return api::ParseSceneObject(out, "");
}

StatusOr<std::optional<Json>> Client::LatestScene(
    const std::string& robot, std::optional<int64_t> after) {
  last_ = Exchange();  // a refused `after` sends nothing
  std::string path = PathOf(RouteId::kLatestScene, {{"robot", robot}});
  if (after) {
    if (*after < 0) return InvalidArgumentError("after: must be >= 0");
    path += "?after=" + std::to_string(*after);
  }
  ASSIGN_OR_RETURN(RawResponse res, Send("GET", path));
  if (res.status == 204) return std::optional<Json>();
  if (res.status < 200 || res.status >= 300) {
    return api::StatusFromErrorBody(res.status, res.body);
  }
  StatusOr<Json> parsed = api::ParseJson(res.body);
  if (!parsed.ok()) {
    return DataLossError("the answer to GET " + path +
                         " is not JSON: " + parsed.status().message());
  }
  return std::optional<Json>(*std::move(parsed));
}

StatusOr<api::TeachViewResponse> Client::TeachTrack(
    const std::string& robot, int64_t track_id, const std::string& category,
    bool correction, const std::optional<std::string>& epoch) {
  last_ = Exchange();  // a refused TrackID sends nothing
  ASSIGN_OR_RETURN(const std::string path,
                   TrackPath(RouteId::kTrackCategory, robot, track_id));
  const Json body =
      WithEpoch({{"category", category}, {"correction", correction}}, epoch);
  ASSIGN_OR_RETURN(Json out,
                   Call(MethodOf(RouteId::kTrackCategory), path, &body));
  return api::ParseTeachViewResponse(out);
}

StatusOr<api::RecognizeResponse> Client::RecognizeTrack(
    const std::string& robot, int64_t track_id,
    const std::optional<std::string>& epoch) {
  last_ = Exchange();  // a refused TrackID sends nothing
  ASSIGN_OR_RETURN(const std::string path,
                   TrackPath(RouteId::kTrackRecognize, robot, track_id));
  const Json body = WithEpoch(Json::object(), epoch);
  ASSIGN_OR_RETURN(Json out,
                   Call(MethodOf(RouteId::kTrackRecognize), path, &body));
  return api::ParseRecognizeResponse(out);
}

StatusOr<api::TeachAffordanceResponse> Client::TeachTrackAffordance(
    const std::string& robot, int64_t track_id, const std::string& affordance,
    const std::optional<std::string>& epoch) {
  last_ = Exchange();  // a refused TrackID sends nothing
  ASSIGN_OR_RETURN(const std::string path,
                   TrackPath(RouteId::kTrackAffordance, robot, track_id));
  const Json body = WithEpoch({{"affordance", affordance}}, epoch);
  ASSIGN_OR_RETURN(Json out,
                   Call(MethodOf(RouteId::kTrackAffordance), path, &body));
  return api::ParseTeachAffordanceResponse(out);
}

StatusOr<api::TeachGraspResponse> Client::TeachTrackGrasp(
    const std::string& robot, int64_t track_id, const api::WirePose& X_WG,
    const std::string& affordance, const std::optional<std::string>& epoch) {
  last_ = Exchange();  // a refused TrackID sends nothing
  ASSIGN_OR_RETURN(const std::string path,
                   TrackPath(RouteId::kTrackGrasp, robot, track_id));
  const Json body = WithEpoch(
      {{"pose", api::ToJson(X_WG)}, {"affordance", affordance}}, epoch);
  ASSIGN_OR_RETURN(Json out, Call(MethodOf(RouteId::kTrackGrasp), path, &body));
  return api::ParseTeachGraspResponse(out);
}

StatusOr<api::PlanGraspResponse> Client::PlanTrackGrasp(
    const std::string& robot, int64_t track_id,
    const std::optional<std::string>& affordance,
    const std::optional<api::WireWorkspace>& workspace,
    const std::optional<std::string>& epoch) {
  last_ = Exchange();  // a refused TrackID sends nothing
  ASSIGN_OR_RETURN(const std::string path,
                   TrackPath(RouteId::kTrackPlanGrasp, robot, track_id));
  Json body = WithEpoch(Json::object(), epoch);
  if (affordance) body["affordance"] = *affordance;
  if (workspace) body["workspace"] = WorkspaceJson(*workspace);
  ASSIGN_OR_RETURN(Json out,
                   Call(MethodOf(RouteId::kTrackPlanGrasp), path, &body));
  return api::ParsePlanGraspResponse(out);
}

StatusOr<Json> Client::CreateToken(const std::string& name,
                                   const std::string& role) {
  const Json body = {{"name", name}, {"role", role}};
  return Route(RouteId::kCreateToken, {}, &body);
}

}  // namespace engram::client
