// cpp-httplib's server with the waits of each connection bounded.
//
// Debian's cpp-httplib 0.11.4 is a compiled library that reads a request's
// head with a per-read timeout only: a client that sends one header byte
// every few seconds holds a worker forever, and a request line without an
// end grows without bound. It also keeps an idle keep-alive connection's
// worker while other connections wait. GuardedHttp's server replaces the
// library's
// per-connection loop (the one virtual it offers, process_and_close_socket)
// and the socket stream under it, and keeps the library's request parser,
// router and response writer:
// - a request's head must arrive within `header_timeout` of its first byte
//   and within `max_header_bytes`, the whole request within
//   `request_timeout`; past either the client gets 408 or 431 with an
//   error body and the connection is closed;
// - a client (an address; behind a trusted proxy, the address the proxy
//   forwarded) may hold at most `max_connections_per_client` connections,
//   the next one is answered 429 before anything is read;
// - a connection the pool could not give a worker (server/connection_pool.h)
//   is answered 503 with Retry-After before anything is read;
// - an idle keep-alive connection gives its worker up after
//   `keep_alive_idle`, and at once when other connections wait.
// Every refusal is written before the socket is closed, and what the client
// already sent is drained briefly first, so that the answer is not lost to
// a reset.
//
// The header keeps httplib out (its macros clash with Eigen,
// docs/design.md): the server's class lives in guarded_http.cc.
#ifndef ENGRAM_SERVER_GUARDED_HTTP_H_
#define ENGRAM_SERVER_GUARDED_HTTP_H_

#include <functional>
#include <memory>
#include <string>

#include "common/status.h"
#include "server/connection_pool.h"

namespace httplib {
class Server;
struct Request;
struct Response;
}  // namespace httplib

namespace engram::server {

/// Why a connection or request was refused before a handler ran: the HTTP
/// status, the error (its message names the limit) and the client key.
using RefusalObserver = std::function<void(int http_status, const Status& error,
                                           const std::string& client)>;

class GuardedServer;

class GuardedHttp {
 public:
  /// `on_refused` (may be empty) is called on the serving thread.
  GuardedHttp(ConnectionLimits limits, RefusalObserver on_refused);
  ~GuardedHttp();
  GuardedHttp(const GuardedHttp&) = delete;
  GuardedHttp& operator=(const GuardedHttp&) = delete;

  /// The server to register routes on, bind and listen with.
  httplib::Server& server();

  /// To be called by the pre-routing handler once a request's head is
  /// read: starts the body's deadline, and behind a trusted proxy counts
  /// the forwarded client. Returns false when the request is refused; `res`
  /// then holds the answer.
  bool OnHeaders(const httplib::Request& req, httplib::Response& res);

  /// Lets the kernel queue up to `backlog` connections not yet accepted
  /// (httplib listens with a backlog of 5: a burst of connections beyond it
  /// waits for SYN retries, seconds). @pre bound.
  void SetBacklog(int backlog);

  /// Closes the connection after the answer of the request being handled
  /// on this thread.
  static void CloseAfterThisRequest();

 private:
  std::unique_ptr<GuardedServer> server_;
};

}  // namespace engram::server

#endif  // ENGRAM_SERVER_GUARDED_HTTP_H_
