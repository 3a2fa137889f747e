#include "server/http_server.h"

#include <atomic>
#include <charconv>
#include <chrono>
#include <cstdint>
#include <exception>
#include <functional>
#include <string>
#include <thread>
#include <vector>

#include "api/errors.h"
#include "api/routes.h"
#include "common/check.h"
#include "server/config.h"
#include "server/guarded_http.h"
#include "server/http_request.h"
#include "server/routes.h"

// cpp-httplib last: its macros clash with Eigen (docs/design.md section 13).
#include <httplib.h>

namespace engram::server {
namespace {

using api::Json;
using Clock = std::chrono::steady_clock;

constexpr const char* kNoAuthPrincipal = "no-auth";
// Connections the kernel holds for the accept loop; Linux caps it at
// net.core.somaxconn (4096).
constexpr int kListenBacklog = 1024;

bool IsInternal(StatusCode code) {
  return code == StatusCode::kInternal || code == StatusCode::kDataLoss ||
         code == StatusCode::kUnknown;
}

// The permission a row asks for; nullopt for a public route.
std::optional<Permission> PermissionFor(api::Access access) {
  switch (access) {
    case api::Access::kPublic:
      return std::nullopt;
    case api::Access::kAsk:
      return Permission::kAsk;
    case api::Access::kPlan:
      return Permission::kPlan;
    case api::Access::kTeach:
      return Permission::kTeach;
    case api::Access::kTransfer:
      return Permission::kTransfer;
    case api::Access::kAdmin:
      return Permission::kAdmin;
  }
  return Permission::kAdmin;
}

// What a handler sees of httplib's request (server/http_request.h), with
// the body read by the route's body reader.
HttpRequest ToHttpRequest(const httplib::Request& req, std::string body) {
  HttpRequest out;
  out.method = req.method;
  out.path = req.path;
  for (size_t i = 1; i < req.matches.size(); ++i) {
    out.params.push_back(req.matches[i].str());
  }
  out.query = std::multimap<std::string, std::string>(req.params.begin(),
                                                      req.params.end());
  out.content_type = req.get_header_value("Content-Type");
  out.body = std::move(body);
  return out;
}

// Whether the request's body comes in chunks (Transfer-Encoding: chunked).
bool IsChunked(const httplib::Request& req) {
  return req.get_header_value("Transfer-Encoding").find("chunked") !=
         std::string::npos;
}

// The host of a Host header: "localhost:8080" -> "localhost",
// "[::1]:8080" -> "::1", "127.0.0.1" -> "127.0.0.1".
std::string HostName(const std::string& header) {
  if (!header.empty() && header.front() == '[') {
    const size_t close = header.find(']');
    return close == std::string::npos ? header : header.substr(1, close - 1);
  }
  const size_t colon = header.find(':');
  if (colon != std::string::npos &&
      header.find(':', colon + 1) == std::string::npos) {
    return header.substr(0, colon);
  }
  return header;
}

}  // namespace

class HttpServer::Impl {
 public:
  Impl(KnowledgeService* service, SceneService* scenes, TokenRegistry* tokens,
       Logger* log, HttpOptions options)
      : service_(service),
        scenes_(scenes),
        tokens_(tokens),
        log_(log),
        options_(std::move(options)),
        started_(Clock::now()),
        http_(Limits(options_), [this](int status, const Status& error,
                                       const std::string& client) {
          Refused(status, error, client);
        }) {
    server_.set_tcp_nodelay(true);
    server_.set_payload_max_length(options_.max_body_bytes);
    // Debian's cpp-httplib compresses answers with brotli whenever the
    // client offers "br" (every browser does), at quality 11: 7.4 s for a
    // 1.8 MB scene answer, where gzip takes 0.26 s (docs/web.md). Offer the
    // library gzip only, and not even that for the display scene: base64
    // floats shrink by a third at most, and on the robot's network gzip
    // costs more time than the bytes it saves (0.26 s against 0.17 s
    // uncompressed for 1.8 MB, a new answer every frame). The request is
    // httplib's own mutable object, passed here as const; the handler runs
    // before anything reads the header.
    //
    // A request whose method takes no body but that announces one (chunked,
    // or a length) is refused here, before httplib would read that body
    // whole: only the routes with a body read it, under the limit (Add).
    server_.set_pre_routing_handler([this](const httplib::Request& req,
                                           httplib::Response& res) {
      if (!http_.OnHeaders(req, res)) {
        return httplib::Server::HandlerResponse::Handled;
      }
      const bool takes_body =
          req.method == "POST" || req.method == "PUT" || req.method == "PATCH";
      if (!takes_body && (IsChunked(req) || req.get_header_value<uint64_t>(
                                                "Content-Length") > 0)) {
        res.status = 400;
        res.set_header("Connection", "close");
        GuardedHttp::CloseAfterThisRequest();
        res.set_content(
            api::ErrorBody(InvalidArgumentError("body: a " + req.method +
                                                " request carries no body")),
            kJsonContentType);
        metrics_.Record(req.method, "unmatched", 400, "INVALID_ARGUMENT", 0.0);
        return httplib::Server::HandlerResponse::Handled;
      }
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
      res.set_content(api::ErrorBody(InternalError("internal error")),
                      kJsonContentType);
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
          res.set_content(api::ErrorBody(s), kJsonContentType);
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
    http_.SetBacklog(kListenBacklog);
    port_ = port;
    return port;
  }

  Status Serve() {
    serving_ = true;
    // httplib's stop() does nothing until its accept loop runs, so a Stop()
    // that came first is honoured here instead of being lost.
    if (stop_requested_) {
      serving_ = false;
      return OkStatus();
    }
    const bool listened = server_.listen_after_bind();
    serving_ = false;
    if (!listened) return UnavailableError("the listening socket failed");
    return OkStatus();
  }

  void Stop() {
    stop_requested_ = true;
    // Serve() passed its check before the flag was set: wait until the
    // accept loop runs (or Serve returned), then stop it.
    while (serving_ && !server_.is_running()) std::this_thread::yield();
    server_.stop();
  }

 private:
  static ConnectionLimits Limits(const HttpOptions& options) {
    ConnectionLimits limits = options.connections;
    limits.pool.workers = options.threads;
    limits.keep_alive_max = static_cast<size_t>(options.keep_alive_max);
    return limits;
  }

  // A connection or request refused by the limits of ConnectionLimits,
  // before any handler ran.
  void Refused(int status, const Status& error, const std::string& client) {
    metrics_.Record("-", "refused", status,
                    std::string(StatusCodeName(error.code())), 0.0);
    if (options_.access_log) {
      log_->Info("refused", {{"status", status},
                             {"code", StatusCodeName(error.code())},
                             {"client", client},
                             {"message", error.message()}});
    }
  }

  // One row of the route table on httplib's matcher: the row's path
  // template becomes a regex (api::PathPattern) and its label in metrics
  // and logs.
  void Add(const api::Route& route, Handler handler) {
    const std::string label(route.path);
    const std::optional<Permission> permission = PermissionFor(route.access);
    // Methods without a body: httplib has read none (the pre-routing
    // handler refuses one).
    auto wrapped = [this, label, permission, handler](
                       const httplib::Request& req, httplib::Response& res) {
      Handle(label, permission, handler, req, res,
             [](std::string*) { return OkStatus(); });
    };
    // Methods with a body: httplib hands over before reading it, so the
    // token is checked first and the body is read in pieces under the limit
    // (httplib itself bounds Content-Length only, and would read a chunked
    // body whole).
    auto with_body = [this, label, permission, handler](
                         const httplib::Request& req, httplib::Response& res,
                         const httplib::ContentReader& read) {
      // Without Content-Length or chunked framing a request's body is empty
      // (RFC 9112, 6.3); httplib would read one until the connection closes.
      const bool framed = req.has_header("Content-Length") || IsChunked(req);
      bool body_read = false;
      Handle(label, permission, handler, req, res, [&](std::string* body) {
        body_read = true;
        if (!framed) return OkStatus();
        // Past the limit the rest is read and dropped, so that the
        // connection stays in step for the next request: memory stays at
        // the limit whatever the body's length or framing.
        bool too_large = false;
        // The declared length at once: growing by doubling would hold the
        // old and the new buffer together, up to three times the body.
        const uint64_t declared =
            req.get_header_value<uint64_t>("Content-Length");
        if (!IsChunked(req) && declared <= options_.max_body_bytes) {
          body->reserve(static_cast<size_t>(declared));
        }
        // A compressed body is inflated as it is read: past the limit the
        // rest would be inflated only to be dropped (a few KB of gzip can
        // inflate to gigabytes), so reading stops there and the connection
        // closes after the answer.
        const bool compressed = req.has_header("Content-Encoding");
        const bool complete = read([&](const char* data, size_t n) {
          if (too_large || body->size() + n > options_.max_body_bytes) {
            too_large = true;
            return !compressed;
          }
          body->append(data, n);
          return true;
        });
        if (too_large || res.status == 413) {
          if (compressed) GuardedHttp::CloseAfterThisRequest();
          body->clear();
          body->shrink_to_fit();
          return ResourceExhaustedError(
              "body: larger than the limit of " +
              std::to_string(options_.max_body_bytes) + " bytes");
        }
        if (!complete) {
          return InvalidArgumentError(
              "body: the request's body is malformed or ended before its end");
        }
        return OkStatus();
      });
      // Refused before its body was read (a bad token): drop the body the
      // same way.
      if (!body_read && framed) read([](const char*, size_t) { return true; });
    };
    const std::string pattern = api::PathPattern(route);
    const std::string_view m = route.method;
    if (m == "GET") {
      server_.Get(pattern, std::move(wrapped));
    } else if (m == "POST") {
      server_.Post(pattern, std::move(with_body));
    } else if (m == "PUT") {
      server_.Put(pattern, std::move(with_body));
    } else if (m == "PATCH") {
      server_.Patch(pattern, std::move(with_body));
    } else if (m == "DELETE") {
      server_.Delete(pattern, std::move(wrapped));
    } else if (m == "OPTIONS") {
      server_.Options(pattern, std::move(wrapped));
    } else {
      KS_CHECK(false) << "route " << route.path << ": method " << m
                      << " is not one cpp-httplib serves";
    }
  }

  StatusOr<Principal> Authenticate(const httplib::Request& req,
                                   Permission permission) const {
    Principal who;
    if (options_.no_auth) {
      // Without tokens the loopback address is the only guard, and a web
      // page on this machine can reach it under a name of its own (DNS
      // rebinding): its requests carry that name as Host.
      if (req.has_header("Host")) {
        const std::string host = HostName(req.get_header_value("Host"));
        if (!IsLoopback(host)) {
          return PermissionDeniedError(
              "Host: '" + host +
              "' is not a loopback name; without tokens engramd answers only "
              "requests addressed to localhost, 127.0.0.1 or ::1");
        }
      }
      who = {kNoAuthPrincipal, Role::kAdmin, {}};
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

  // Read-your-writes across replicas: a request with
  // X-Engram-After-Change: N waits until this replica has applied change N
  // (at most options_.after_change_timeout). InvalidArgument for a value
  // that is not a change id; past the wait, Unavailable with Retry-After
  // and the change this replica has applied (X-Engram-Applied-Change).
  Status AwaitChange(const httplib::Request& req, httplib::Response& res) {
    if (!req.has_header("X-Engram-After-Change")) return OkStatus();
    const std::string text = req.get_header_value("X-Engram-After-Change");
    int64_t change = 0;
    const char* end = text.data() + text.size();
    const auto [p, ec] = std::from_chars(text.data(), end, change);
    if (text.empty() || ec != std::errc() || p != end || change < 0) {
      return InvalidArgumentError(
          "X-Engram-After-Change: expected a change id (an integer >= 0, the "
          "X-Engram-Change of a write), got '" +
          text.substr(0, 40) + "'");
    }
    if (service_->WaitForChange(change, options_.after_change_timeout)) {
      return OkStatus();
    }
    const int64_t applied = service_->applied_change();
    res.set_header("Retry-After", "1");
    res.set_header("X-Engram-Applied-Change", std::to_string(applied));
    return Status(StatusCode::kUnavailable,
                  "X-Engram-After-Change: this replica has applied changes up "
                  "to " +
                      std::to_string(applied) + ", not yet " +
                      std::to_string(change) + "; retry");
  }

  // Authenticates, reads the body with `read_body` (only then), runs the
  // handler and writes its answer or the error body.
  void Handle(const std::string& route, std::optional<Permission> permission,
              const Handler& handler, const httplib::Request& req,
              httplib::Response& res,
              const std::function<Status(std::string*)>& read_body) {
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
    if (status.ok()) status = AwaitChange(req, res);
    std::string body;
    if (status.ok()) status = read_body(&body);
    const size_t bytes_in = body.size();
    if (status.ok()) {
      StatusOr<Reply> out = handler(ToHttpRequest(req, std::move(body)), who);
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
      } else if (status.code() == StatusCode::kUnavailable &&
                 !res.has_header("X-Engram-Applied-Change")) {
        // Only the store says Unavailable (busy, disk full, read-only, the
        // database unreachable), or AwaitChange (its own message, said to
        // the client): the store's detail is for the operator, the client
        // may retry.
        log_->Error("store_unavailable", {{"route", route},
                                          {"path", req.path},
                                          {"status", status.ToString()}});
        status = UnavailableError(
            "the knowledge store cannot take this request now (the server "
            "log says why); retry later");
        res.set_header("Retry-After", "1");
      }
      reply = {api::HttpStatusFor(status.code()), api::ErrorBody(status),
               kJsonContentType};
    }
    res.status = reply.status;
    if (reply.change != 0) {
      res.set_header("X-Engram-Change", std::to_string(reply.change));
    }
    res.set_content(std::move(reply.body), reply.content_type.c_str());
    const double seconds =
        std::chrono::duration<double>(Clock::now() - start).count();
    metrics_.Record(req.method, route, res.status, code, seconds);
    if (options_.access_log) {
      Json line = {{"method", req.method}, {"route", route},
                   {"path", req.path},     {"status", res.status},
                   {"ms", seconds * 1e3},  {"bytes_in", bytes_in}};
      if (!who.name.empty()) line["principal"] = who.name;
      if (!code.empty()) {
        line["code"] = code;
        line["message"] = status.message();
      }
      log_->Info("request", std::move(line));
    }
  }

  // Registers every row of the route table with its handler, most specific
  // template first (api::MatchOrder), so that the rows' order never decides
  // which route a path takes.
  void RegisterRoutes() {
    HandlerMap handlers;
    const RouteContext context{service_,  scenes_,   tokens_,
                               &options_, &metrics_, started_};
    AddAdminHandlers(context, &handlers);
    AddKnowledgeHandlers(context, &handlers);
    AddSceneHandlers(context, &handlers);
    AddConsoleHandlers(context, &handlers);
    for (const api::Route& route : api::MatchOrder()) {
      auto it = handlers.find(route.id);
      KS_CHECK(it != handlers.end())
          << "no handler for " << route.method << " " << route.path;
      Add(route, std::move(it->second));
      handlers.erase(it);
    }
    KS_CHECK(handlers.empty()) << "a handler for a route not in the table";
  }

  KnowledgeService* service_;
  SceneService* scenes_;
  TokenRegistry* tokens_;
  Logger* log_;
  HttpOptions options_;
  Clock::time_point started_;
  Metrics metrics_;
  GuardedHttp http_;
  httplib::Server& server_ = http_.server();
  int port_ = 0;
  // Serve() and Stop() run on different threads (http_server.h).
  std::atomic<bool> serving_{false};
  std::atomic<bool> stop_requested_{false};
};

HttpServer::HttpServer(KnowledgeService* service, SceneService* scenes,
                       TokenRegistry* tokens, Logger* log, HttpOptions options)
    : impl_(std::make_unique<Impl>(service, scenes, tokens, log,
                                   std::move(options))) {}

HttpServer::~HttpServer() = default;

StatusOr<int> HttpServer::Bind() { return impl_->Bind(); }
Status HttpServer::Serve() { return impl_->Serve(); }
void HttpServer::Stop() { impl_->Stop(); }

}  // namespace engram::server
