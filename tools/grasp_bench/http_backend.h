// engram over HTTP: the benchmark's robot talking to a live engramd.
//
// The same three calls as the in-process backend, sent through the C++
// client (clients/cpp) to POST /v1/affordances/{name}, /v1/grasps and
// /v1/grasps/plan, so the benchmark measures the server exactly as a robot
// meets it: float32 clouds on the wire, the server's own parameters, its
// database. The server's plan request has no field that selects templates
// other than by affordance, so only the engram method is available this way
// (the baselines run in process). Not thread-safe (one client connection).
#ifndef ENGRAM_TOOLS_GRASP_BENCH_HTTP_BACKEND_H_
#define ENGRAM_TOOLS_GRASP_BENCH_HTTP_BACKEND_H_

#include <memory>
#include <string>

#include "tools/grasp_bench/protocol.h"

namespace engram::grasp_bench {

struct HttpBackendOptions {
  std::string host = "127.0.0.1";
  int port = 8080;
  /// A token whose role may teach (teacher or admin); empty sends none
  /// (a server started with --no-auth).
  std::string token;
  int timeout_ms = 60000;
};

/// A backend that sends every call to engramd. Grasp answers
/// Unimplemented for the baselines; the server's errors come back as its
/// Status (Unavailable when it cannot be reached).
std::unique_ptr<EngramBackend> MakeHttpBackend(
    const HttpBackendOptions& options);

}  // namespace engram::grasp_bench

#endif  // ENGRAM_TOOLS_GRASP_BENCH_HTTP_BACKEND_H_
