// HttpServer: engram's HTTP/JSON API (docs/api.md) over cpp-httplib.
//
// Maps each route to a KnowledgeService use case: authenticates the bearer
// token, checks the role, decodes the body (application/json only, within
// the body limit), runs the use case and writes the answer or the JSON error
// body of api/errors.h. It is the one place where third-party exceptions are
// caught: an exception or an Internal/DataLoss/Unknown status is answered
// "internal error" and its detail goes to the log. Every request is counted
// in Metrics and, unless quiet, logged as one JSON line.
//
// Concurrency: a pool of `threads` workers serves connections (a keep-alive
// connection holds its worker while it is open); handlers share the
// service's read lock, so readers never wait for each other. Nagle is off
// on every connection (docs/design.md section 13). Bind, Serve and Stop may be
// called from different threads; Stop makes Serve return after in-flight
// requests finish.
#ifndef ENGRAM_SERVER_HTTP_SERVER_H_
#define ENGRAM_SERVER_HTTP_SERVER_H_

#include <chrono>
#include <memory>
#include <string>

#include "common/status.h"
#include "server/auth.h"
#include "server/connection_pool.h"
#include "server/knowledge_service.h"
#include "server/log.h"
#include "server/metrics.h"
#include "server/replication.h"
#include "server/scene_service.h"

namespace engram::server {

struct HttpOptions {
  std::string host = "127.0.0.1";
  /// 0: an OS-chosen free port (Bind returns it).
  int port = 8080;
  int threads = 64;
  size_t max_body_bytes = size_t{32} << 20;
  int keep_alive_max = 10000;
  /// Deadlines and per-client caps (the pool's workers are `threads`, the
  /// requests per connection `keep_alive_max`).
  ConnectionLimits connections;
  /// Every caller is the admin "no-auth" (the caller checked the address).
  bool no_auth = false;
  bool robots_may_teach = false;
  bool access_log = true;
  /// Reported by /v1/info.
  std::string db_path;
  /// The built web console (index.html and assets/), served at `/`; when
  /// it has no index.html, `/` answers a page saying how to build it.
  std::string web_root;
  /// How long a request with X-Engram-After-Change waits for this replica
  /// to apply that change before 503 (docs/fleet.md).
  std::chrono::milliseconds after_change_timeout{1000};
  /// What GET /readyz reports; null: always ready (nothing to catch up).
  const Replicator* replicator = nullptr;
};

class HttpServer {
 public:
  /// Serves the route table (api/routes.h) with the handlers of
  /// server/routes.h over these components, which engramd_main builds.
  /// @pre the pointers outlive the server.
  HttpServer(KnowledgeService* service, SceneService* scenes,
             TokenRegistry* tokens, Logger* log, HttpOptions options);
  ~HttpServer();
  HttpServer(const HttpServer&) = delete;
  HttpServer& operator=(const HttpServer&) = delete;

  /// Binds the listening socket; returns the port. Unavailable if the
  /// address cannot be bound (in use, not local).
  StatusOr<int> Bind();
  /// Serves until Stop(). @pre Bind() succeeded.
  Status Serve();
  /// Stops accepting, lets in-flight requests finish; Serve then returns.
  void Stop();

 private:
  class Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace engram::server

#endif  // ENGRAM_SERVER_HTTP_SERVER_H_
