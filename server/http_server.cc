#include "server/http_server.h"

#include <chrono>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <vector>

#include "api/errors.h"
#include "api/messages.h"
#include "server/cloud_decode.h"
#include "server/scene_service.h"
#include "storage/sqlite_store.h"

// cpp-httplib last: its macros clash with Eigen (docs/design.md section 13).
#include <httplib.h>

#ifndef ENGRAM_VERSION
#define ENGRAM_VERSION "0.0.0"
#endif

namespace engram::server {
namespace {

using api::Json;
using Clock = std::chrono::steady_clock;

constexpr const char* kJson = "application/json";
constexpr const char* kNoAuthPrincipal = "no-auth";

struct Reply {
  int status = 200;
  std::string body;
  std::string content_type = kJson;
};

Reply JsonReply(int status, const Json& body) {
  return {status, body.dump(-1, ' ', false, Json::error_handler_t::replace),
          kJson};
}

bool IsInternal(StatusCode code) {
  return code == StatusCode::kInternal || code == StatusCode::kDataLoss ||
         code == StatusCode::kUnknown;
}

Eigen::Vector3d NormalOrUp(const std::optional<api::Vec3>& n) {
  return n ? Eigen::Vector3d((*n)[0], (*n)[1], (*n)[2])
           : Eigen::Vector3d::UnitZ();
}

bool HasJsonContentType(const httplib::Request& req) {
  std::string type = req.get_header_value("Content-Type");
  for (char& c : type)
    c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  const std::string want = "application/json";
  if (type.compare(0, want.size(), want) != 0) return false;
  return type.size() == want.size() || type[want.size()] == ';' ||
         type[want.size()] == ' ';
}

StatusOr<Json> JsonBody(const httplib::Request& req) {
  if (!HasJsonContentType(req)) {
    const std::string type = req.get_header_value("Content-Type");
    return InvalidArgumentError("Content-Type must be application/json, got '" +
                                (type.empty() ? std::string("(none)") : type) +
                                "'");
  }
  return api::ParseJson(req.body);
}

std::string PathName(const httplib::Request& req) {
  return req.matches.size() > 1 ? req.matches[1].str() : std::string();
}

// A `name` query parameter in 1..max, or `fallback` when absent.
StatusOr<size_t> CountParam(const httplib::Request& req, const char* name,
                            size_t fallback, size_t max) {
  if (!req.has_param(name)) return fallback;
  const std::string a = req.get_param_value(name);
  if (a.empty() || a.size() > 9 ||
      a.find_first_not_of("0123456789") != std::string::npos ||
      std::stoul(a) < 1 || std::stoul(a) > max) {
    return InvalidArgumentError("/" + std::string(name) +
                                ": expected a number in 1.." +
                                std::to_string(max) + ", got '" + a + "'");
  }
  return static_cast<size_t>(std::stoul(a));
}

// The web console's files (docs/web.md): Vite's index.html and hashed
// assets/. Content types for what a Vite build emits.
const char* WebContentType(const std::string& file) {
  const size_t dot = file.rfind('.');
  const std::string ext = dot == std::string::npos ? "" : file.substr(dot + 1);
  if (ext == "html") return "text/html; charset=utf-8";
  if (ext == "js" || ext == "mjs") return "text/javascript; charset=utf-8";
  if (ext == "css") return "text/css; charset=utf-8";
  if (ext == "svg") return "image/svg+xml";
  if (ext == "png") return "image/png";
  if (ext == "ico") return "image/x-icon";
  if (ext == "json" || ext == "map") return "application/json";
  if (ext == "woff2") return "font/woff2";
  return "application/octet-stream";
}

// A regular file's bytes; nullopt for anything else (missing, a folder).
std::optional<std::string> ReadWholeFile(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) return std::nullopt;
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

class HttpServer::Impl {
 public:
  Impl(KnowledgeService* service, TokenRegistry* tokens, Logger* log,
       HttpOptions options)
      : service_(service),
        scenes_(service),
        tokens_(tokens),
        log_(log),
        options_(std::move(options)),
        started_(Clock::now()) {
    const int threads = options_.threads;
    server_.new_task_queue = [threads] {
      return new httplib::ThreadPool(static_cast<size_t>(threads));
    };
    server_.set_tcp_nodelay(true);
    server_.set_payload_max_length(options_.max_body_bytes);
    server_.set_keep_alive_max_count(
        static_cast<size_t>(options_.keep_alive_max));
    // Short, because Stop() waits for idle keep-alive connections to time
    // out: a graceful stop takes at most this long.
    server_.set_keep_alive_timeout(2);
    server_.set_read_timeout(10, 0);
    server_.set_write_timeout(10, 0);
    // Debian's cpp-httplib compresses answers with brotli whenever the
    // client offers "br" (every browser does), at quality 11: 7.4 s for a
    // 1.8 MB scene answer, where gzip takes 0.26 s (docs/web.md). Offer the
    // library gzip only, and not even that for the display scene: base64
    // floats shrink by a third at most, and on the robot's network gzip
    // costs more time than the bytes it saves (0.26 s against 0.17 s
    // uncompressed for 1.8 MB, a new answer every frame). The request is
    // httplib's own mutable object, passed here as const; the handler runs
    // before anything reads the header.
    server_.set_pre_routing_handler(
        [](const httplib::Request& req, httplib::Response&) {
          const std::string_view path = req.path;
          const bool display_scene =
              path.size() >= 6 && path.substr(path.size() - 6) == "/scene";
          auto& headers = const_cast<httplib::Request&>(req).headers;
          auto [lo, hi] = headers.equal_range("Accept-Encoding");
          for (auto it = lo; it != hi; ++it) {
            it->second =
                !display_scene && it->second.find("gzip") != std::string::npos
                    ? "gzip"
                    : "identity";
          }
          return httplib::Server::HandlerResponse::Unhandled;
        });
    server_.set_exception_handler([this](const httplib::Request& req,
                                         httplib::Response& res,
                                         std::exception_ptr ep) {
      std::string what = "unknown exception";
      try {
        if (ep) std::rethrow_exception(ep);
      } catch (const std::exception& e) {
        what = e.what();
      } catch (...) {
      }
      log_->Error("exception",
                  {{"method", req.method}, {"path", req.path}, {"what", what}});
      res.status = 500;
      res.set_content(api::ErrorBody(InternalError("internal error")), kJson);
      metrics_.Record(req.method, "exception", 500, "INTERNAL", 0.0);
    });
    server_.set_error_handler(httplib::Server::HandlerWithResponse(
        [this](const httplib::Request& req, httplib::Response& res) {
          if (!res.body.empty())
            return httplib::Server::HandlerResponse::Unhandled;
          Status s;
          if (res.status == 404) {
            s = NotFoundError("no route for " + req.method + " " + req.path);
          } else if (res.status == 413) {
            s = ResourceExhaustedError("body: larger than the limit of " +
                                       std::to_string(options_.max_body_bytes) +
                                       " bytes");
          } else {
            s = Status(api::CodeForHttpStatus(res.status) == StatusCode::kOk
                           ? StatusCode::kUnknown
                           : api::CodeForHttpStatus(res.status),
                       "HTTP " + std::to_string(res.status));
          }
          res.set_content(api::ErrorBody(s), kJson);
          metrics_.Record(req.method, "unmatched", res.status,
                          std::string(StatusCodeName(s.code())), 0.0);
          if (options_.access_log) {
            log_->Info("request", {{"method", req.method},
                                   {"path", req.path},
                                   {"status", res.status},
                                   {"code", StatusCodeName(s.code())}});
          }
          return httplib::Server::HandlerResponse::Handled;
        }));
    RegisterRoutes();
  }

  StatusOr<int> Bind() {
    int port = options_.port;
    if (port == 0) {
      port = server_.bind_to_any_port(options_.host);
      if (port < 0) port = -1;
    } else if (!server_.bind_to_port(options_.host, port)) {
      port = -1;
    }
    if (port < 0) {
      return UnavailableError("cannot listen on " + options_.host + ":" +
                              std::to_string(options_.port));
    }
    port_ = port;
    return port;
  }

  Status Serve() {
    if (!server_.listen_after_bind()) {
      return UnavailableError("the listening socket failed");
    }
    return OkStatus();
  }

  void Stop() { server_.stop(); }

 private:
  using Handler =
      std::function<StatusOr<Reply>(const httplib::Request&, const Principal&)>;

  void Add(const char* method, const std::string& pattern, std::string route,
           std::optional<Permission> permission, Handler handler) {
    auto wrapped = [this, route, permission, handler](
                       const httplib::Request& req, httplib::Response& res) {
      Handle(route, permission, handler, req, res);
    };
    const std::string m = method;
    if (m == "GET") {
      server_.Get(pattern, wrapped);
    } else if (m == "POST") {
      server_.Post(pattern, wrapped);
    } else if (m == "DELETE") {
      server_.Delete(pattern, wrapped);
    }
  }

  StatusOr<Principal> Authenticate(const httplib::Request& req,
                                   Permission permission) const {
    Principal who;
    if (options_.no_auth) {
      who = {kNoAuthPrincipal, Role::kAdmin};
    } else {
      const std::string header = req.get_header_value("Authorization");
      const std::string prefix = "Bearer ";
      if (header.empty()) {
        return UnauthenticatedError(
            "missing Authorization: Bearer <token> header");
      }
      if (header.compare(0, prefix.size(), prefix) != 0 ||
          header.size() == prefix.size()) {
        return UnauthenticatedError(
            "the Authorization header must be 'Bearer <token>'");
      }
      ASSIGN_OR_RETURN(who,
                       tokens_->Authenticate(header.substr(prefix.size())));
    }
    if (!Allows(who.role, permission, options_.robots_may_teach)) {
      return PermissionDeniedError("token '" + who.name + "' (role " +
                                   std::string(RoleName(who.role)) +
                                   ") may not do this");
    }
    return who;
  }

  void Handle(const std::string& route, std::optional<Permission> permission,
              const Handler& handler, const httplib::Request& req,
              httplib::Response& res) {
    const Clock::time_point start = Clock::now();
    Principal who;
    Status status;
    Reply reply;
    if (permission) {
      StatusOr<Principal> p = Authenticate(req, *permission);
      if (p.ok()) {
        who = *p;
      } else {
        status = p.status();
      }
    }
    if (status.ok()) {
      StatusOr<Reply> out = handler(req, who);
      if (out.ok()) {
        reply = *std::move(out);
      } else {
        status = out.status();
      }
    }
    std::string code;
    if (!status.ok()) {
      code = std::string(StatusCodeName(status.code()));
      if (IsInternal(status.code())) {
        log_->Error("internal_error", {{"route", route},
                                       {"path", req.path},
                                       {"status", status.ToString()}});
        status = Status(status.code(), "internal error");
      }
      reply = {api::HttpStatusFor(status.code()), api::ErrorBody(status),
               kJson};
    }
    res.status = reply.status;
    res.set_content(std::move(reply.body), reply.content_type.c_str());
    const double seconds =
        std::chrono::duration<double>(Clock::now() - start).count();
    metrics_.Record(req.method, route, res.status, code, seconds);
    if (options_.access_log) {
      Json line = {{"method", req.method}, {"route", route},
                   {"path", req.path},     {"status", res.status},
                   {"ms", seconds * 1e3},  {"bytes_in", req.body.size()}};
      if (!who.name.empty()) line["principal"] = who.name;
      if (!code.empty()) {
        line["code"] = code;
        line["message"] = status.message();
      }
      log_->Info("request", std::move(line));
    }
  }

  StatusOr<perception::PointCloud> Cloud(const api::WireCloud& wire) const {
    return ToPointCloud(wire, "/cloud", service_->limits());
  }

  void RegisterRoutes() {
    Add("GET", "/healthz", "/healthz", std::nullopt,
        [](const httplib::Request&, const Principal&) -> StatusOr<Reply> {
          return JsonReply(200, {{"status", "ok"}});
        });
    Add("GET", "/metrics", "/metrics", Permission::kAsk,
        [this](const httplib::Request&, const Principal&) -> StatusOr<Reply> {
          const double uptime =
              std::chrono::duration<double>(Clock::now() - started_).count();
          return Reply{
              200,
              metrics_.Render(service_->Summary(),
                              options_.no_auth ? 0 : tokens_->size(), uptime),
              "text/plain; version=0.0.4"};
        });
    Add("GET", "/v1/info", "/v1/info", Permission::kAsk,
        [this](const httplib::Request&,
               const Principal& who) -> StatusOr<Reply> {
          const KnowledgeSummary k = service_->Summary();
          Json info = {
              {"name", "engramd"},
              {"version", ENGRAM_VERSION},
              {"schema_version", storage::LatestSchemaVersion()},
              {"database", options_.db_path},
              {"auth", options_.no_auth ? "none" : "bearer"},
              {"robots_may_teach", options_.robots_may_teach},
              {"principal", {{"name", who.name}, {"role", RoleName(who.role)}}},
              {"parameters", service_->Parameters()},
              {"limits",
               {{"max_body_bytes", options_.max_body_bytes},
                {"max_points", service_->limits().max_points},
                {"min_points", service_->limits().min_points}}},
              {"counts",
               {{"categories", k.categories},
                {"views", k.views},
                {"corrections", k.corrections},
                {"affordance_instances", k.affordance_instances},
                {"grasp_templates", k.grasp_templates}}}};
          return JsonReply(200, info);
        });
    Add("POST", "/v1/recognize", "/v1/recognize", Permission::kAsk,
        [this](const httplib::Request& req,
               const Principal&) -> StatusOr<Reply> {
          ASSIGN_OR_RETURN(Json body, JsonBody(req));
          ASSIGN_OR_RETURN(
              api::RecognizeRequest r,
              api::ParseRecognizeRequest(body, service_->limits()));
          ASSIGN_OR_RETURN(perception::PointCloud cloud, Cloud(r.cloud));
          ASSIGN_OR_RETURN(
              api::RecognizeResponse out,
              service_->Recognize(cloud, r.cloud.frame,
                                  NormalOrUp(r.table_normal), r.top));
          return JsonReply(200, api::ToJson(out));
        });
    Add("GET", "/v1/categories", "/v1/categories", Permission::kAsk,
        [this](const httplib::Request&, const Principal&) -> StatusOr<Reply> {
          return JsonReply(200, api::ToJson(service_->ListCategories()));
        });
    Add("POST", R"(/v1/categories/(.+)/views)", "/v1/categories/{name}/views",
        Permission::kTeach,
        [this](const httplib::Request& req,
               const Principal& who) -> StatusOr<Reply> {
          const std::string name = PathName(req);
          RETURN_IF_ERROR(api::ValidateName(name, "/name"));
          ASSIGN_OR_RETURN(Json body, JsonBody(req));
          ASSIGN_OR_RETURN(
              api::TeachViewRequest r,
              api::ParseTeachViewRequest(body, service_->limits()));
          ASSIGN_OR_RETURN(perception::PointCloud cloud, Cloud(r.cloud));
          ASSIGN_OR_RETURN(api::TeachViewResponse out,
                           service_->TeachView(name, cloud, r.cloud.frame,
                                               r.correction, who.name));
          return JsonReply(201, api::ToJson(out));
        });
    Add("GET", R"(/v1/categories/([^/]+)/views)", "/v1/categories/{name}/views",
        Permission::kAsk,
        [this](const httplib::Request& req,
               const Principal&) -> StatusOr<Reply> {
          ASSIGN_OR_RETURN(const size_t limit, CountParam(req, "limit", 3, 50));
          ASSIGN_OR_RETURN(const size_t points,
                           CountParam(req, "points", 2000, 20000));
          ASSIGN_OR_RETURN(
              Json out, service_->CategoryViews(PathName(req), limit, points));
          return JsonReply(200, out);
        });
    Add("GET", R"(/v1/categories/(.+))", "/v1/categories/{name}",
        Permission::kAsk,
        [this](const httplib::Request& req,
               const Principal&) -> StatusOr<Reply> {
          ASSIGN_OR_RETURN(Json out, service_->GetCategory(PathName(req)));
          return JsonReply(200, out);
        });
    Add("DELETE", R"(/v1/categories/(.+))", "/v1/categories/{name}",
        Permission::kAdmin,
        [this](const httplib::Request& req,
               const Principal& who) -> StatusOr<Reply> {
          const std::string name = PathName(req);
          ASSIGN_OR_RETURN(const size_t removed,
                           service_->DeleteCategory(name, who.name));
          return JsonReply(200,
                           {{"deleted", name}, {"views_removed", removed}});
        });
    Add("POST", R"(/v1/affordances/(.+)/views)", "/v1/affordances/{name}/views",
        Permission::kTeach,
        [this](const httplib::Request& req,
               const Principal& who) -> StatusOr<Reply> {
          const std::string name = PathName(req);
          RETURN_IF_ERROR(api::ValidateName(name, "/name"));
          ASSIGN_OR_RETURN(Json body, JsonBody(req));
          ASSIGN_OR_RETURN(
              api::TeachAffordanceRequest r,
              api::ParseTeachAffordanceRequest(body, service_->limits()));
          ASSIGN_OR_RETURN(perception::PointCloud cloud, Cloud(r.cloud));
          ASSIGN_OR_RETURN(
              api::TeachAffordanceResponse out,
              service_->TeachAffordance(name, cloud, r.cloud.frame,
                                        NormalOrUp(r.table_normal), who.name));
          return JsonReply(201, api::ToJson(out));
        });
    Add("GET", "/v1/affordances", "/v1/affordances", Permission::kAsk,
        [this](const httplib::Request&, const Principal&) -> StatusOr<Reply> {
          return JsonReply(200, service_->ListAffordances());
        });
    Add("POST", "/v1/grasps/plan", "/v1/grasps/plan", Permission::kPlan,
        [this](const httplib::Request& req,
               const Principal&) -> StatusOr<Reply> {
          ASSIGN_OR_RETURN(Json body, JsonBody(req));
          ASSIGN_OR_RETURN(
              api::PlanGraspRequest r,
              api::ParsePlanGraspRequest(body, service_->limits()));
          ASSIGN_OR_RETURN(perception::PointCloud cloud, Cloud(r.cloud));
          std::optional<models::Workspace> workspace;
          if (r.workspace) {
            models::Workspace w;
            if (r.workspace->base) {
              const api::Vec3& b = *r.workspace->base;
              w.base_position = Eigen::Vector3d(b[0], b[1], b[2]);
              w.max_reach = r.workspace->max_reach;
            }
            if (r.workspace->box_min && r.workspace->box_max) {
              const api::Vec3& lo = *r.workspace->box_min;
              const api::Vec3& hi = *r.workspace->box_max;
              w.box_min = Eigen::Vector3d(lo[0], lo[1], lo[2]);
              w.box_max = Eigen::Vector3d(hi[0], hi[1], hi[2]);
            }
            RETURN_IF_ERROR(
                models::ValidateWorkspace(w).WithContext("/workspace"));
            workspace = w;
          }
          ASSIGN_OR_RETURN(api::PlanGraspResponse out,
                           service_->PlanGrasp(cloud, r.cloud.frame,
                                               NormalOrUp(r.table_normal),
                                               r.affordance, workspace));
          return JsonReply(200, api::ToJson(out));
        });
    Add("POST", "/v1/grasps", "/v1/grasps", Permission::kTeach,
        [this](const httplib::Request& req,
               const Principal& who) -> StatusOr<Reply> {
          ASSIGN_OR_RETURN(Json body, JsonBody(req));
          ASSIGN_OR_RETURN(
              api::TeachGraspRequest r,
              api::ParseTeachGraspRequest(body, service_->limits()));
          ASSIGN_OR_RETURN(perception::PointCloud cloud, Cloud(r.cloud));
          StatusOr<Eigen::Quaterniond> q =
              perception::QuaternionFromXyzw(r.pose.orientation);
          if (!q.ok()) return q.status().WithContext("/pose/orientation");
          perception::Pose X_WG;
          X_WG.position = Eigen::Vector3d(
              r.pose.position[0], r.pose.position[1], r.pose.position[2]);
          X_WG.orientation = *q;
          ASSIGN_OR_RETURN(
              api::TeachGraspResponse out,
              service_->TeachGrasp(r.affordance, cloud, r.cloud.frame,
                                   NormalOrUp(r.table_normal), X_WG, who.name));
          return JsonReply(201, api::ToJson(out));
        });
    Add("GET", "/v1/grasps", "/v1/grasps", Permission::kAsk,
        [this](const httplib::Request&, const Principal&) -> StatusOr<Reply> {
          ASSIGN_OR_RETURN(Json out, service_->ListGrasps());
          return JsonReply(200, out);
        });
    Add("GET", "/v1/export", "/v1/export", Permission::kTransfer,
        [this](const httplib::Request&, const Principal&) -> StatusOr<Reply> {
          ASSIGN_OR_RETURN(Json out, service_->Export());
          return JsonReply(200, out);
        });
    Add("POST", "/v1/import", "/v1/import", Permission::kTransfer,
        [this](const httplib::Request& req,
               const Principal& who) -> StatusOr<Reply> {
          ASSIGN_OR_RETURN(Json body, JsonBody(req));
          ASSIGN_OR_RETURN(Json out, service_->Import(body, who.name));
          return JsonReply(200, out);
        });
    Add("GET", "/v1/tokens", "/v1/tokens", Permission::kAdmin,
        [this](const httplib::Request&, const Principal&) -> StatusOr<Reply> {
          Json list = Json::array();
          for (const TokenRegistry::Listed& t : tokens_->List()) {
            list.push_back({{"name", t.name},
                            {"role", RoleName(t.role)},
                            {"created_at", t.created_at},
                            {"created_by", t.created_by}});
          }
          return JsonReply(200, {{"tokens", std::move(list)}});
        });
    Add("POST", "/v1/tokens", "/v1/tokens", Permission::kAdmin,
        [this](const httplib::Request& req,
               const Principal& who) -> StatusOr<Reply> {
          ASSIGN_OR_RETURN(Json body, JsonBody(req));
          ASSIGN_OR_RETURN(api::CreateTokenRequest r,
                           api::ParseCreateTokenRequest(body));
          ASSIGN_OR_RETURN(const Role role, ParseRole(r.role));
          ASSIGN_OR_RETURN(std::string secret,
                           tokens_->Issue(r.name, role, who.name));
          return JsonReply(
              201, {{"name", r.name}, {"role", r.role}, {"token", secret}});
        });
    Add("DELETE", R"(/v1/tokens/(.+))", "/v1/tokens/{name}", Permission::kAdmin,
        [this](const httplib::Request& req,
               const Principal& who) -> StatusOr<Reply> {
          const std::string name = PathName(req);
          RETURN_IF_ERROR(api::ValidateName(name, "/name"));
          RETURN_IF_ERROR(tokens_->Remove(name, who.name));
          return JsonReply(200, {{"deleted", name}});
        });
    RegisterSceneRoutes();
    RegisterConsoleRoutes();
  }

  // What the web console needs beyond the use cases (docs/web.md): who the
  // token is and what it may do, the audit log, and the console's files.
  void RegisterConsoleRoutes() {
    Add("GET", "/v1/whoami", "/v1/whoami", Permission::kAsk,
        [this](const httplib::Request&,
               const Principal& who) -> StatusOr<Reply> {
          const bool robots = options_.robots_may_teach;
          return JsonReply(
              200,
              {{"name", who.name},
               {"role", RoleName(who.role)},
               {"may",
                {{"ask", Allows(who.role, Permission::kAsk, robots)},
                 {"plan", Allows(who.role, Permission::kPlan, robots)},
                 {"teach", Allows(who.role, Permission::kTeach, robots)},
                 {"transfer", Allows(who.role, Permission::kTransfer, robots)},
                 {"admin", Allows(who.role, Permission::kAdmin, robots)}}}});
        });
    Add("GET", "/v1/audit", "/v1/audit", Permission::kTransfer,
        [this](const httplib::Request& req,
               const Principal&) -> StatusOr<Reply> {
          ASSIGN_OR_RETURN(const size_t limit,
                           CountParam(req, "limit", 50, 1000));
          std::optional<int64_t> before;
          if (req.has_param("before")) {
            ASSIGN_OR_RETURN(const size_t b,
                             CountParam(req, "before", 0, 999999999));
            before = static_cast<int64_t>(b);
          }
          ASSIGN_OR_RETURN(Json out, service_->Audit(before, limit));
          return JsonReply(200, out);
        });
    Add("GET", "/", "/", std::nullopt,
        [this](const httplib::Request&, const Principal&) -> StatusOr<Reply> {
          std::optional<std::string> index =
              ReadWholeFile(options_.web_root + "/index.html");
          if (!index) {
            return Reply{
                404,
                "engramd: the web console is not built (no index.html in '" +
                    options_.web_root +
                    "').\nBuild it with scripts/build.sh (needs node and npm; "
                    "see docs/web.md), or start engramd with --web-root DIR.\n"
                    "The API is served as usual: docs/api.md.\n",
                "text/plain; charset=utf-8"};
          }
          return Reply{200, *std::move(index), "text/html; charset=utf-8"};
        });
    Add("GET", R"(/assets/([A-Za-z0-9_.-]{1,128}))", "/assets/{file}",
        std::nullopt,
        [this](const httplib::Request& req,
               const Principal&) -> StatusOr<Reply> {
          const std::string file = PathName(req);
          std::optional<std::string> bytes;
          if (file.find("..") == std::string::npos) {
            bytes = ReadWholeFile(options_.web_root + "/assets/" + file);
          }
          if (!bytes) return NotFoundError("no console asset '" + file + "'");
          return Reply{200, *std::move(bytes), WebContentType(file)};
        });
  }

  // Scenes and tracked objects (docs/api.md "Scenes"): posting a scene is a
  // robot's act (kPlan), reading the world model anyone's (kAsk), teaching
  // by TrackID follows the teach endpoints (kTeach), planning kPlan.
  void RegisterSceneRoutes() {
    Add("POST", R"(/v1/robots/([^/]+)/scenes)", "/v1/robots/{robot}/scenes",
        Permission::kPlan,
        [this](const httplib::Request& req,
               const Principal&) -> StatusOr<Reply> {
          if (!HasJsonContentType(req)) RETURN_IF_ERROR(JsonBody(req).status());
          ASSIGN_OR_RETURN(api::SceneResponse out,
                           scenes_.PostScene(PathName(req), req.body));
          return JsonReply(200, api::ToJson(out));
        });
    Add("GET", "/v1/robots", "/v1/robots", Permission::kAsk,
        [this](const httplib::Request&, const Principal&) -> StatusOr<Reply> {
          return JsonReply(200, api::ToJson(scenes_.ListRobots()));
        });
    Add("GET", R"(/v1/robots/([^/]+)/objects)", "/v1/robots/{robot}/objects",
        Permission::kAsk,
        [this](const httplib::Request& req,
               const Principal&) -> StatusOr<Reply> {
          ASSIGN_OR_RETURN(api::ObjectListResponse out,
                           scenes_.ListObjects(PathName(req)));
          return JsonReply(200, api::ToJson(out));
        });
    Add("GET", R"(/v1/robots/([^/]+)/objects/([0-9]{1,18}))",
        "/v1/robots/{robot}/objects/{track_id}", Permission::kAsk,
        [this](const httplib::Request& req,
               const Principal&) -> StatusOr<Reply> {
          ASSIGN_OR_RETURN(api::SceneObjectWire out,
                           scenes_.GetObject(PathName(req), TrackId(req)));
          return JsonReply(200, api::ToJson(out));
        });
    Add("GET", R"(/v1/robots/([^/]+)/scene)", "/v1/robots/{robot}/scene",
        Permission::kAsk,
        [this](const httplib::Request& req,
               const Principal&) -> StatusOr<Reply> {
          std::optional<int64_t> after;
          if (req.has_param("after")) {
            const std::string a = req.get_param_value("after");
            if (a.empty() || a.size() > 18 ||
                a.find_first_not_of("0123456789") != std::string::npos) {
              return InvalidArgumentError(
                  "/after: expected a frame number, got '" + a + "'");
            }
            after = std::stoll(a);
          }
          ASSIGN_OR_RETURN(std::optional<Json> out,
                           scenes_.LatestScene(PathName(req), after));
          if (!out) return Reply{204, "", kJson};
          return JsonReply(200, *out);
        });
    AddTrackAction(
        "category", Permission::kTeach, 201, api::ParseTrackCategoryRequest,
        [this](const std::string& robot, int64_t track_id,
               const api::TrackCategoryRequest& r, const Principal& who) {
          return scenes_.TeachCategory(robot, track_id, r.category,
                                       r.correction, who.name);
        });
    AddTrackAction("recognize", Permission::kAsk, 200,
                   api::ParseTrackRecognizeRequest,
                   [this](const std::string& robot, int64_t track_id,
                          const int& top, const Principal&) {
                     return scenes_.Recognize(robot, track_id, top);
                   });
    AddTrackAction(
        "affordance", Permission::kTeach, 201, api::ParseTrackAffordanceRequest,
        [this](const std::string& robot, int64_t track_id,
               const std::string& affordance, const Principal& who) {
          return scenes_.TeachAffordance(robot, track_id, affordance, who.name);
        });
    AddTrackAction(
        "grasps/plan", Permission::kPlan, 200, api::ParseTrackPlanRequest,
        [this](const std::string& robot, int64_t track_id,
               const api::TrackPlanRequest& r,
               const Principal&) -> StatusOr<api::PlanGraspResponse> {
          std::optional<models::Workspace> workspace;
          if (r.workspace) {
            ASSIGN_OR_RETURN(workspace, ToWorkspace(*r.workspace));
          }
          return scenes_.PlanGrasp(robot, track_id, r.affordance, workspace);
        });
    AddTrackAction(
        "grasps", Permission::kTeach, 201, api::ParseTrackGraspRequest,
        [this](const std::string& robot, int64_t track_id,
               const api::TrackGraspRequest& r,
               const Principal& who) -> StatusOr<api::TeachGraspResponse> {
          StatusOr<Eigen::Quaterniond> q =
              perception::QuaternionFromXyzw(r.pose.orientation);
          if (!q.ok()) return q.status().WithContext("/pose/orientation");
          perception::Pose X_WG;
          X_WG.position = Eigen::Vector3d(
              r.pose.position[0], r.pose.position[1], r.pose.position[2]);
          X_WG.orientation = *q;
          return scenes_.TeachGrasp(robot, track_id, r.affordance, X_WG,
                                    who.name);
        });
  }

  // An action on one tracked object, POST
  // /v1/robots/{robot}/objects/{track_id}/ACTION: the JSON body is parsed by
  // `parse`, then `act(robot, track_id, request, principal)` gives a
  // StatusOr of a response, answered with `status` and its api::ToJson.
  // One place for the shape that every by-TrackID action shares.
  template <typename Request, typename Act>
  void AddTrackAction(const std::string& action, Permission permission,
                      int status, StatusOr<Request> (*parse)(const Json&),
                      Act act) {
    Add("POST", R"(/v1/robots/([^/]+)/objects/([0-9]{1,18})/)" + action,
        "/v1/robots/{robot}/objects/{track_id}/" + action, permission,
        [status, parse, act](const httplib::Request& req,
                             const Principal& who) -> StatusOr<Reply> {
          ASSIGN_OR_RETURN(Json body, JsonBody(req));
          ASSIGN_OR_RETURN(Request r, parse(body));
          ASSIGN_OR_RETURN(auto out, act(PathName(req), TrackId(req), r, who));
          return JsonReply(status, api::ToJson(out));
        });
  }

  static int64_t TrackId(const httplib::Request& req) {
    // The route's regex admits 1 to 18 digits only: no overflow.
    return req.matches.size() > 2 ? std::stoll(req.matches[2].str()) : 0;
  }

  static StatusOr<models::Workspace> ToWorkspace(const api::WireWorkspace& ws) {
    models::Workspace w;
    if (ws.base) {
      const api::Vec3& b = *ws.base;
      w.base_position = Eigen::Vector3d(b[0], b[1], b[2]);
      w.max_reach = ws.max_reach;
    }
    if (ws.box_min && ws.box_max) {
      const api::Vec3& lo = *ws.box_min;
      const api::Vec3& hi = *ws.box_max;
      w.box_min = Eigen::Vector3d(lo[0], lo[1], lo[2]);
      w.box_max = Eigen::Vector3d(hi[0], hi[1], hi[2]);
    }
    RETURN_IF_ERROR(models::ValidateWorkspace(w).WithContext("/workspace"));
    return w;
  }

  KnowledgeService* service_;
  SceneService scenes_;
  TokenRegistry* tokens_;
  Logger* log_;
  HttpOptions options_;
  Clock::time_point started_;
  Metrics metrics_;
  httplib::Server server_;
  int port_ = 0;
};

HttpServer::HttpServer(KnowledgeService* service, TokenRegistry* tokens,
                       Logger* log, HttpOptions options)
    : impl_(std::make_unique<Impl>(service, tokens, log, std::move(options))) {}

HttpServer::~HttpServer() = default;

StatusOr<int> HttpServer::Bind() { return impl_->Bind(); }
Status HttpServer::Serve() { return impl_->Serve(); }
void HttpServer::Stop() { impl_->Stop(); }

}  // namespace engram::server
