// HttpRequest and Reply: what a route handler sees of an HTTP request and
// what it answers, without the HTTP library.
//
// The boundary (server/http_server.cc) fills an HttpRequest from
// cpp-httplib's request after matching a row of the route table
// (api/routes.h): the path parameters in template order, the query, the
// content type and a view of the body (never copied: a scene is megabytes).
// Handlers (server/*_routes.cc) turn it into domain values through the wire
// layer (server/wire.h) and answer a Reply. Plain values: a request is read
// by one thread.
#ifndef ENGRAM_SERVER_HTTP_REQUEST_H_
#define ENGRAM_SERVER_HTTP_REQUEST_H_

#include <functional>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "api/json_fields.h"
#include "api/routes.h"
#include "common/status.h"
#include "server/auth.h"

namespace engram::server {

inline constexpr const char* kJsonContentType = "application/json";

struct HttpRequest {
  std::string_view method;
  std::string_view path;
  /// The route's path parameters, in template order ({robot}, {track_id}).
  std::vector<std::string> params;
  std::multimap<std::string, std::string> query;
  std::string content_type;
  /// Valid while the handler runs.
  std::string_view body;

  /// The `i`th path parameter; "" when the route has fewer.
  const std::string& param(size_t i) const;
  /// The query parameter `name`, nullopt when absent.
  std::optional<std::string> query_value(const std::string& name) const;
};

struct Reply {
  int status = 200;
  std::string body;
  std::string content_type = kJsonContentType;
  /// The change-log id of what a write changed (0: none), sent as the
  /// X-Engram-Change header: a client may send it back as
  /// X-Engram-After-Change to any replica (docs/fleet.md).
  int64_t change = 0;
};

/// `body` as compact JSON (invalid UTF-8 replaced, never thrown).
Reply JsonReply(int status, const api::Json& body);
/// The same, for a write whose change-log id is `change`.
Reply JsonReply(int status, const api::Json& body, int64_t change);

/// The handler of one route: Status errors become the JSON error body of
/// api/errors.h at the boundary.
using Handler =
    std::function<StatusOr<Reply>(const HttpRequest&, const Principal&)>;
using HandlerMap = std::map<api::RouteId, Handler>;

/// Fills a HandlerMap: add(id, handler). A second handler for one route is
/// a bug (KS_CHECK).
class HandlerAdder {
 public:
  explicit HandlerAdder(HandlerMap* handlers) : handlers_(handlers) {}
  void operator()(api::RouteId id, Handler handler) const;

 private:
  HandlerMap* handlers_;
};
/// The success status of `id`'s row (200, 201).
int SuccessStatus(api::RouteId id);

}  // namespace engram::server

#endif  // ENGRAM_SERVER_HTTP_REQUEST_H_
