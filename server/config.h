// engramd's configuration: command-line flags with documented defaults.
//
//   --db PATH|URI          knowledge base: a SQLite file (default
//                          var/engram.db) or a postgresql:// URI
//   --listen HOST:PORT     address to serve on (default 127.0.0.1:8080;
//                          port 0 picks a free one)
//   --port-file FILE       write the bound port there once listening
//   --tokens FILE          load bearer tokens (NAME ROLE SECRET lines)
//   --no-auth              no tokens: every caller is admin "no-auth";
//                          refused unless HOST is a loopback address
//   --robots-may-teach     robot tokens may teach too (default: ask, plan)
//   --threads N            worker threads (default 64); each keep-alive
//                          connection holds one while it is open
//   --max-body-bytes N     request body limit (default 33554432, 32 MiB)
//   --max-points N         point limit of one cloud (default 500000)
//   --synchronous MODE     full (default), normal or off (SQLite; a
//                          PostgreSQL database takes full only)
//   --bins N               GOOD bins for a new knowledge base (default 15)
//   --count-mode MODE      category model counts (default scaled_mass)
//   --scaled-mass X        mass per projection in scaled_mass mode (3000)
//   --unknown-threshold X  a fixed affordance Unknown distance (switches
//                          from the default rule, relative to the spread)
//   --relative-threshold X the factor of the relative rule (default 1)
//   --keep-alive-max N     requests per connection (default 10000)
//   --header-timeout S     a request's head must arrive within S seconds of
//                          its first byte (default 10), else 408
//   --request-timeout S    and its body within S seconds (default 60)
//   --max-connections-per-client N  connections one address may hold
//                          (default 32; the next gets 429)
//   --max-waiting N        connections that may wait for a busy worker
//                          (default 64; the next gets 503, as does one
//                          that waited 2 s)
//   --trusted-proxy A[,A]  peers whose X-Forwarded-For names the client
//   --after-change-timeout-ms N  how long a request with
//                          X-Engram-After-Change waits for this replica to
//                          apply that change (default 1000, at most 10000)
//   --forget-robots-after S  forget a robot (tracks, scenes) that has posted
//                          no scene for S seconds (default 3600; 0 never)
//   --quiet                no access log line per request
//   --web-root DIR         the built web console, served at / (default:
//                          this build's web/dist, compiled in)
// Plain data: thread-compatible.
#ifndef ENGRAM_SERVER_CONFIG_H_
#define ENGRAM_SERVER_CONFIG_H_

#include <chrono>
#include <string>
#include <vector>

#include "common/flags.h"
#include "common/status.h"
#include "server/connection_pool.h"
#include "server/knowledge_service.h"
#include "server/scene_service.h"
#include "storage/open_store.h"

namespace engram::server {

struct ServerConfig {
  /// A SQLite path or a PostgreSQL URI (storage::OpenStore).
  std::string db_path = "var/engram.db";
  std::string host = "127.0.0.1";
  int port = 8080;
  std::string port_file;
  std::string tokens_file;
  bool no_auth = false;
  bool robots_may_teach = false;
  int threads = 64;
  size_t max_body_bytes = size_t{32} << 20;
  int keep_alive_max = 10000;
  /// Deadlines, per-client caps, the wait for a worker (the workers and
  /// requests per connection are `threads` and `keep_alive_max`).
  ConnectionLimits connections;
  bool access_log = true;
  /// The web console's files (docs/web.md); the parser fills in the
  /// compiled-in default (this build's web/dist).
  std::string web_root;
  storage::Synchronous synchronous = storage::Synchronous::kFull;
  std::chrono::milliseconds after_change_timeout{1000};
  ServiceOptions service;
  /// Detection, tracking and display of posted scenes.
  SceneOptions scenes;
};

/// The usage text (the flags above).
std::string ServerUsage();

/// Parses the arguments after the program name. InvalidArgument naming the
/// flag for unknown flags, malformed values, or --no-auth on an address that
/// is not loopback.
StatusOr<ServerConfig> ParseServerFlags(const std::vector<std::string>& args);

/// The flags that set the descriptor and learner parameters (--bins,
/// --count-mode, --scaled-mass, --unknown-threshold, --relative-threshold,
/// as above), applied to `options`: engramd's and those of the engram CLI
/// on a local knowledge base, so that both mean the same by them.
/// InvalidArgument naming the flag for a malformed or out-of-range value.
Status ApplyLearnerFlags(const Flags& flags, ServiceOptions* options);

/// Whether `host` is a loopback address: 127.0.0.0/8, ::1 or "localhost".
bool IsLoopback(const std::string& host);

}  // namespace engram::server

#endif  // ENGRAM_SERVER_CONFIG_H_
