// What every command of `engram --server URL COMMAND` shares: the connection
// options, the context a command runs in (its name, the options, the C++
// client), how the outcome of a client call becomes an exit code and an
// error message, the flags every command takes, the loading of point-cloud
// files and the formatting of numbers.
//
// Exit codes (docs/clients.md): 0 success, 1 a local failure (a file that
// cannot be read), 2 usage error, 3 the server answered with an error
// (4xx/5xx, or an answer that is not what the API promises), 4 no answer
// (cannot connect, connection lost, timeout). Errors go to stderr, as text,
// or with --json as {"error": {"code", "message"}, "http_status"}.
//
// Not thread-safe: a command runs on one thread with one Context.
#ifndef ENGRAM_TOOLS_REMOTE_REMOTE_COMMON_H_
#define ENGRAM_TOOLS_REMOTE_REMOTE_COMMON_H_

#include <memory>
#include <optional>
#include <set>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "api/json_fields.h"
#include "api/messages.h"
#include "clients/cpp/engram_client.h"
#include "common/flags.h"
#include "common/status.h"
#include "tools/commands.h"

namespace engram::tools::remote {

/// The JSON type every command reads and prints.
using api::Json;

/// The global flags of remote mode.
struct RemoteOptions {
  std::string url;
  ServerAddress address;
  std::string token;
  bool json = false;
  int timeout_ms = 30000;
};

/// What a failed request turns into: the exit code and how to say it
/// (`http_status` 0 when no answer is to be named).
struct Failure {
  int exit_code = kExitFailure;
  Status status;
  int http_status = 0;
};

/// One command's run: its name (for messages), the options and the client
/// (clouds with colours go as xyzrgb32, others as xyz32).
struct Context {
  RemoteOptions options;
  std::string command;
  std::unique_ptr<client::Client> client;
};

/// Prints `f` to stderr; `what` (a file, or empty) says what it is about.
void PrintError(const Context& ctx, const Failure& f, const std::string& what);
/// PrintError, then f's exit code.
int Report(const Context& ctx, const Failure& f, const std::string& what);
/// A 2xx answer whose JSON is not what the API promises.
Failure BadAnswer(const Status& s);

/// What one client call came to.
template <typename T>
struct Answer {
  /// Set when the call failed: no answer (kExitUnreachable), or an error
  /// answer or one that is not JSON (kExitServerError, with its HTTP status).
  std::optional<Failure> failure;
  /// Without failure: the typed answer; absent when the JSON is not what the
  /// API promises (`invalid` says why).
  std::optional<T> value;
  Status invalid;
  /// Without failure, in --json mode: the answer's JSON as the server sent
  /// it (printed as it is, even when `value` is absent).
  api::Json json;
};

/// For a failed client call: the Failure, or nullopt when the server
/// answered 2xx with JSON that the typed parse refused (then *json is that
/// JSON).
std::optional<Failure> ClassifyFailure(const Context& ctx, const Status& status,
                                       api::Json* json);
/// The JSON of the last answer (a 2xx JSON answer, by precondition).
api::Json LastAnswerJson(const Context& ctx);

/// Turns the result of a call on ctx.client into an Answer.
/// @pre `result` is what the client's last call returned.
template <typename T>
Answer<T> Await(const Context& ctx, StatusOr<T> result) {
  Answer<T> a;
  if (result.ok()) {
    a.value = std::move(result).value();
    if (ctx.options.json) {
      if constexpr (std::is_same_v<T, api::Json>) {
        a.json = *a.value;
      } else {
        a.json = LastAnswerJson(ctx);
      }
    }
    return a;
  }
  a.failure = ClassifyFailure(ctx, result.status(), &a.json);
  a.invalid = result.status();
  return a;
}

/// A point-cloud file (.pcd, .ply, Washington .txt) as a wire cloud in
/// `frame`, non-finite points dropped. NotFound/InvalidArgument from the
/// reader.
StatusOr<api::WireCloud> LoadCloud(const std::string& path,
                                   const std::string& frame);

/// A request about one view: `cloud`, and the table normal when given;
/// the caller sets the request's other fields.
template <typename Request>
Request ViewRequest(const api::WireCloud& cloud,
                    const std::optional<api::Vec3>& table_normal) {
  Request r;
  r.cloud = cloud;
  r.table_normal = table_normal;
  return r;
}

/// `v` with `digits` decimals; Vec: the three, space-separated.
std::string Fixed(double v, int digits = 3);
std::string Vec(const api::Vec3& v, int digits = 3);

/// The flags of one command, or the exit code when parsing ends the command
/// (a usage error, or --help printed).
struct Parsed {
  std::optional<Flags> flags;
  std::optional<int> exit;
};

/// Parses `args` with `value_flags` plus --frame; --help prints `usage`;
/// --json switches ctx to JSON output.
Parsed ParseFlags(Context& ctx, const char* usage,
                  const std::vector<std::string>& args,
                  std::set<std::string> value_flags);
/// Prints why and the usage to stderr; kExitUsage.
int UsageError(const Context& ctx, const std::string& why, const char* usage);

/// --NAME x,y,z when given. InvalidArgument naming the flag otherwise.
StatusOr<std::optional<api::Vec3>> OptionalVec(const Flags& flags,
                                               const std::string& name);
/// --table-normal, which must not be zero.
StatusOr<std::optional<api::Vec3>> TableNormal(const Flags& flags);

/// The grasp workspace of --base/--reach and --box-min/--box-max, already
/// parsed and checked by the caller (which words its own usage errors);
/// nullopt when neither --base nor --box-min was given.
std::optional<api::WireWorkspace> GraspWorkspace(
    const std::optional<api::Vec3>& base, double reach,
    const std::optional<api::Vec3>& box_min,
    const std::optional<api::Vec3>& box_max);

/// Writes `text` to `path`, replacing it; false when it cannot be written.
bool WriteTextFile(const std::string& path, const std::string& text);

/// `j` to stdout, indented by 2, with a newline.
void PrintJson(const api::Json& j);

/// The common shape of a command that prints the server's JSON: with
/// --json the answer as it is, else print(value); kExitOk. A failure or an
/// answer that is not the API's is reported (about `what`).
template <typename T, typename Print>
int Show(const Context& ctx, Answer<T> a, const std::string& what,
         const Print& print) {
  if (a.failure) return Report(ctx, *a.failure, what);
  if (ctx.options.json) {
    PrintJson(a.json);
    return kExitOk;
  }
  if (!a.value) return Report(ctx, BadAnswer(a.invalid), what);
  print(*a.value);
  return kExitOk;
}

/// Runs `request` (a client call taking the file's cloud) for every FILE:
/// loads it, sends it, prints the answer (print(file, value) per file, or
/// with --json the array of {"file", "response"} at the end). Stops at the
/// first failure, printing with --json the answers so far.
template <typename Request, typename Print>
int ForEachFile(Context& ctx, const std::vector<std::string>& files,
                const std::string& frame, const Request& request,
                const Print& print) {
  api::Json all = api::Json::array();
  for (const std::string& file : files) {
    StatusOr<api::WireCloud> cloud = LoadCloud(file, frame);
    if (!cloud.ok()) {
      return Report(ctx, {kExitFailure, cloud.status(), 0}, "");
    }
    auto a = Await(ctx, request(*cloud));
    if (a.failure) {
      if (ctx.options.json && !all.empty()) PrintJson(all);
      return Report(ctx, *a.failure, file);
    }
    if (ctx.options.json) {
      all.push_back({{"file", file}, {"response", std::move(a.json)}});
      continue;
    }
    if (!a.value) return Report(ctx, BadAnswer(a.invalid), file);
    print(file, *a.value);
  }
  if (ctx.options.json) PrintJson(all);
  return kExitOk;
}

}  // namespace engram::tools::remote

#endif  // ENGRAM_TOOLS_REMOTE_REMOTE_COMMON_H_
