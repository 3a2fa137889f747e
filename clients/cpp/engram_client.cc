#include "clients/cpp/engram_client.h"

#include "api/errors.h"

// cpp-httplib last (../shared/STYLE.md).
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

StatusOr<Json> Client::CreateToken(const std::string& name,
                                   const std::string& role) {
  const Json body = {{"name", name}, {"role", role}};
  return Call("POST", "/v1/tokens", &body);
}

}  // namespace engram::client
