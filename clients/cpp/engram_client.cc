#include "clients/cpp/engram_client.h"

#include "api/errors.h"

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
  static const char kHex[] = "0123456789ABCDEF";
  std::string out;
  for (unsigned char c : segment) {
    const bool unreserved = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') ||
                            (c >= '0' && c <= '9') || c == '-' || c == '_' ||
                            c == '.' || c == '~';
    if (unreserved) {
      out.push_back(static_cast<char>(c));
    } else {
      out.push_back('%');
      out.push_back(kHex[c >> 4]);
      out.push_back(kHex[c & 15]);
    }
  }
  return out;
}

Client::Client(ClientOptions options)
    : options_(std::move(options)), impl_(std::make_unique<Impl>(options_)) {}

Client::~Client() = default;

StatusOr<RawResponse> Client::Send(const std::string& method,
                                   const std::string& path,
                                   const std::string& body,
                                   const std::string& content_type,
                                   const std::optional<std::string>& token) {
  httplib::Headers headers;
  const std::string& bearer = token ? *token : options_.token;
  if (!bearer.empty()) headers.emplace("Authorization", "Bearer " + bearer);
  auto issue = [&]() -> httplib::Result {
    if (method == "GET") return impl_->http.Get(path.c_str(), headers);
    if (method == "DELETE") return impl_->http.Delete(path.c_str(), headers);
    if (method == "PUT") {
      return impl_->http.Put(path.c_str(), headers, body, content_type.c_str());
    }
    return impl_->http.Post(path.c_str(), headers, body, content_type.c_str());
  };
  if (method != "GET" && method != "POST" && method != "DELETE" &&
      method != "PUT") {
    return InvalidArgumentError("unsupported method " + method);
  }
  httplib::Result res = issue();
  if (!res) {
    return UnavailableError("engramd at " + options_.host + ":" +
                            std::to_string(options_.port) + " did not answer " +
                            method + " " + path + ": " +
                            httplib::to_string(res.error()));
  }
  RawResponse out;
  out.status = res->status;
  out.body = res->body;
  out.content_type = res->get_header_value("Content-Type");
  return out;
}

StatusOr<Json> Client::Call(const std::string& method, const std::string& path,
                            const Json* body) {
  const std::string text =
      body == nullptr
          ? std::string()
          : body->dump(-1, ' ', false, Json::error_handler_t::replace);
  ASSIGN_OR_RETURN(RawResponse res, Send(method, path, text));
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

StatusOr<Json> Client::Health() { return Call("GET", "/healthz", nullptr); }
StatusOr<Json> Client::Info() { return Call("GET", "/v1/info", nullptr); }

StatusOr<std::string> Client::Metrics() {
  ASSIGN_OR_RETURN(RawResponse res, Send("GET", "/metrics"));
  if (res.status != 200) return api::StatusFromErrorBody(res.status, res.body);
  return res.body;
}

StatusOr<api::RecognizeResponse> Client::Recognize(
    const api::RecognizeRequest& r) {
  const Json body = api::ToJson(r, options_.encoding);
  ASSIGN_OR_RETURN(Json out, Call("POST", "/v1/recognize", &body));
  return api::ParseRecognizeResponse(out);
}

StatusOr<api::TeachViewResponse> Client::TeachView(
    const std::string& category, const api::TeachViewRequest& r) {
  const Json body = api::ToJson(r, options_.encoding);
  ASSIGN_OR_RETURN(
      Json out,
      Call("POST", "/v1/categories/" + EncodePathSegment(category) + "/views",
           &body));
  return api::ParseTeachViewResponse(out);
}

StatusOr<api::CategoryList> Client::ListCategories() {
  ASSIGN_OR_RETURN(Json out, Call("GET", "/v1/categories", nullptr));
  return api::ParseCategoryList(out);
}

StatusOr<Json> Client::GetCategory(const std::string& name) {
  return Call("GET", "/v1/categories/" + EncodePathSegment(name), nullptr);
}

StatusOr<Json> Client::DeleteCategory(const std::string& name) {
  return Call("DELETE", "/v1/categories/" + EncodePathSegment(name), nullptr);
}

StatusOr<api::TeachAffordanceResponse> Client::TeachAffordance(
    const std::string& affordance, const api::TeachAffordanceRequest& r) {
  const Json body = api::ToJson(r, options_.encoding);
  ASSIGN_OR_RETURN(Json out, Call("POST",
                                  "/v1/affordances/" +
                                      EncodePathSegment(affordance) + "/views",
                                  &body));
  return api::ParseTeachAffordanceResponse(out);
}

StatusOr<Json> Client::ListAffordances() {
  return Call("GET", "/v1/affordances", nullptr);
}

StatusOr<api::TeachGraspResponse> Client::TeachGrasp(
    const api::TeachGraspRequest& r) {
  const Json body = api::ToJson(r, options_.encoding);
  ASSIGN_OR_RETURN(Json out, Call("POST", "/v1/grasps", &body));
  return api::ParseTeachGraspResponse(out);
}

StatusOr<Json> Client::ListGrasps() {
  return Call("GET", "/v1/grasps", nullptr);
}

StatusOr<api::PlanGraspResponse> Client::PlanGrasp(
    const api::PlanGraspRequest& r) {
  const Json body = api::ToJson(r, options_.encoding);
  ASSIGN_OR_RETURN(Json out, Call("POST", "/v1/grasps/plan", &body));
  return api::ParsePlanGraspResponse(out);
}

StatusOr<Json> Client::Export() { return Call("GET", "/v1/export", nullptr); }

StatusOr<Json> Client::Import(const Json& bundle) {
  return Call("POST", "/v1/import", &bundle);
}

namespace {

std::string RobotPath(const std::string& robot) {
  return "/v1/robots/" + EncodePathSegment(robot);
}

StatusOr<std::string> TrackPath(const std::string& robot, int64_t track_id) {
  if (track_id < 0) {
    return InvalidArgumentError("track_id: must be >= 0, got " +
                                std::to_string(track_id));
  }
  return RobotPath(robot) + "/objects/" + std::to_string(track_id);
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

StatusOr<api::SceneResponse> Client::PostScene(const std::string& robot,
                                               const api::SceneRequest& r) {
  api::CloudEncoding encoding = options_.encoding;
  if (r.cloud.cloud.encoding == api::CloudEncoding::kPcd) {
    encoding = api::CloudEncoding::kPcd;
  } else if (encoding == api::CloudEncoding::kPcd ||
             (r.cloud.height > 1 && encoding == api::CloudEncoding::kPoints)) {
    encoding = api::CloudEncoding::kXyz32;  // points to send; JSON has no NaN
  }
  const Json body = api::ToJson(r, encoding);
  ASSIGN_OR_RETURN(Json out, Call("POST", RobotPath(robot) + "/scenes", &body));
  return api::ParseSceneResponse(out);
}

StatusOr<Json> Client::ListRobots() {
  return Call("GET", "/v1/robots", nullptr);
}

StatusOr<api::ObjectListResponse> Client::ListObjects(
    const std::string& robot) {
  ASSIGN_OR_RETURN(Json out,
                   Call("GET", RobotPath(robot) + "/objects", nullptr));
  return api::ParseObjectListResponse(out);
}

StatusOr<api::SceneObjectWire> Client::GetObject(const std::string& robot,
                                                 int64_t track_id) {
  ASSIGN_OR_RETURN(const std::string path, TrackPath(robot, track_id));
  ASSIGN_OR_RETURN(Json out, Call("GET", path, nullptr));
  return api::ParseSceneObject(out, "");
}

StatusOr<std::optional<Json>> Client::LatestScene(
    const std::string& robot, std::optional<int64_t> after) {
  std::string path = RobotPath(robot) + "/scene";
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

StatusOr<api::TeachViewResponse> Client::TeachTrack(const std::string& robot,
                                                    int64_t track_id,
                                                    const std::string& category,
                                                    bool correction) {
  ASSIGN_OR_RETURN(const std::string path, TrackPath(robot, track_id));
  const Json body = {{"category", category}, {"correction", correction}};
  ASSIGN_OR_RETURN(Json out, Call("POST", path + "/category", &body));
  return api::ParseTeachViewResponse(out);
}

StatusOr<api::RecognizeResponse> Client::RecognizeTrack(
    const std::string& robot, int64_t track_id) {
  ASSIGN_OR_RETURN(const std::string path, TrackPath(robot, track_id));
  const Json body = Json::object();
  ASSIGN_OR_RETURN(Json out, Call("POST", path + "/recognize", &body));
  return api::ParseRecognizeResponse(out);
}

StatusOr<api::TeachAffordanceResponse> Client::TeachTrackAffordance(
    const std::string& robot, int64_t track_id, const std::string& affordance) {
  ASSIGN_OR_RETURN(const std::string path, TrackPath(robot, track_id));
  const Json body = {{"affordance", affordance}};
  ASSIGN_OR_RETURN(Json out, Call("POST", path + "/affordance", &body));
  return api::ParseTeachAffordanceResponse(out);
}

StatusOr<api::TeachGraspResponse> Client::TeachTrackGrasp(
    const std::string& robot, int64_t track_id, const api::WirePose& X_WG,
    const std::string& affordance) {
  ASSIGN_OR_RETURN(const std::string path, TrackPath(robot, track_id));
  const Json body = {{"pose", api::ToJson(X_WG)}, {"affordance", affordance}};
  ASSIGN_OR_RETURN(Json out, Call("POST", path + "/grasps", &body));
  return api::ParseTeachGraspResponse(out);
}

StatusOr<api::PlanGraspResponse> Client::PlanTrackGrasp(
    const std::string& robot, int64_t track_id,
    const std::optional<std::string>& affordance,
    const std::optional<api::WireWorkspace>& workspace) {
  ASSIGN_OR_RETURN(const std::string path, TrackPath(robot, track_id));
  Json body = Json::object();
  if (affordance) body["affordance"] = *affordance;
  if (workspace) body["workspace"] = WorkspaceJson(*workspace);
  ASSIGN_OR_RETURN(Json out, Call("POST", path + "/grasps/plan", &body));
  return api::ParsePlanGraspResponse(out);
}

StatusOr<Json> Client::CreateToken(const std::string& name,
                                   const std::string& role) {
  const Json body = {{"name", name}, {"role", role}};
  return Call("POST", "/v1/tokens", &body);
}

}  // namespace engram::client
