// The remote mode of `engram`: `engram --server URL [--token T] [--json]
// COMMAND ...` runs COMMAND against a live engramd through the C++ client
// instead of on a local knowledge base. This file parses the global flags
// and dispatches; the commands live in tools/remote/ by family (categories,
// affordances and grasps, scenes, server-wide), on the shared machinery of
// tools/remote/remote_common.h. Point clouds are read from PCD, PLY or
// Washington text files (non-finite points dropped: GOOD ignores them) and
// sent as little-endian float32 (with colour when the file has it), so the
// server sees exactly the file's coordinates.
//
// Exit codes (docs/clients.md): 0 success, 1 a local failure (a file that
// cannot be read), 2 usage error, 3 the server answered with an error
// (4xx/5xx, or an answer that is not what the API promises), 4 no answer
// (cannot connect, connection lost, timeout).
//
// Output: human-readable lines on stdout by default; with --json exactly one
// JSON document on stdout (the server's answer, or for commands over several
// files an array of {"file", "response"}). Errors go to stderr, as text, or
// with --json as {"error": {"code", "message"}, "http_status"}.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <optional>

#include "clients/cpp/engram_client.h"
#include "common/flags.h"
#include "tools/commands.h"
#include "tools/remote/remote_commands.h"

namespace engram::tools {
namespace {

struct RemoteCommand {
  const char* name;
  const char* summary;
  int (*run)(remote::Context&, const remote::Args&);
};

const std::vector<RemoteCommand>& RemoteCommands() {
  static const std::vector<RemoteCommand> commands = {
      {"info", "the server, your token's role, parameters and counts",
       &remote::Info},
      {"ask", "ask-category: category and affordance of views", &remote::Ask},
      {"teach", "teach-category: add views to a category", &remote::Teach},
      {"correct", "correct-category: the answer was wrong, it is NAME",
       &remote::Correct},
      {"teach-affordance", "teach the grasp affordance of views",
       &remote::TeachAffordance},
      {"teach-grasp", "teach a grasp: end-effector pose on an object",
       &remote::TeachGrasp},
      {"grasp", "plan a grasp: end-effector pose for an object",
       &remote::Grasp},
      {"scene", "post a scene for a robot; print its objects", &remote::Scene},
      {"objects", "a robot's world model (tracked objects), or the robots",
       &remote::Objects},
      {"categories", "list the categories, or one category's views",
       &remote::Categories},
      {"affordances", "list the affordances (JSON)", &remote::Affordances},
      {"grasps", "list the grasp templates (JSON)", &remote::Grasps},
      {"forget", "delete a category and its views (admin)", &remote::Forget},
      {"export", "the whole knowledge base as one JSON bundle",
       &remote::Export},
      {"import", "add a bundle written by export", &remote::Import},
  };
  return commands;
}

constexpr const char* kGlobalUsage =
    "usage: engram --server URL [--token TOKEN] [--json] [--timeout S]\n"
    "              COMMAND [ARGS]\n"
    "Runs COMMAND against a live engramd. URL is http://HOST[:PORT] (port\n"
    "8080 by default). TOKEN defaults to $ENGRAM_TOKEN (prefer it: command\n"
    "lines are visible to other users). --json prints one JSON document.\n"
    "--timeout: seconds per request (default 30).\n"
    "Exit codes: 0 ok, 1 local failure (unreadable file), 2 usage error,\n"
    "3 the server answered with an error, 4 no answer (cannot connect,\n"
    "connection lost, timeout).\n";

void PrintRemoteUsage(FILE* out) {
  std::fputs(kGlobalUsage, out);
  std::fprintf(out, "\ncommands:\n");
  for (const RemoteCommand& c : RemoteCommands()) {
    std::fprintf(out, "  %-17s %s\n", c.name, c.summary);
  }
  std::fprintf(out, "  %-17s %s\n", "eval",
               "the simulated teacher against the server (engram eval "
               "--help)");
}

int GlobalUsageError(const std::string& why) {
  std::fprintf(stderr, "engram: %s\n\n", why.c_str());
  PrintRemoteUsage(stderr);
  return kExitUsage;
}

}  // namespace

StatusOr<ServerAddress> ParseServerUrl(const std::string& url) {
  std::string rest = url;
  const std::string scheme = "http://";
  if (rest.rfind("https://", 0) == 0) {
    return InvalidArgumentError(
        "--server: https is not supported by this client; put engramd "
        "behind a TLS proxy on the robot's side, or use http:// on a "
        "trusted network");
  }
  if (rest.rfind(scheme, 0) == 0) {
    rest = rest.substr(scheme.size());
  } else if (rest.find("://") != std::string::npos) {
    return InvalidArgumentError("--server: '" + url +
                                "': only http:// URLs are supported");
  }
  while (!rest.empty() && rest.back() == '/') rest.pop_back();
  if (rest.find('/') != std::string::npos ||
      rest.find('?') != std::string::npos) {
    return InvalidArgumentError("--server: '" + url +
                                "': give http://HOST[:PORT] without a path");
  }
  ServerAddress a;
  std::string port;
  if (!rest.empty() && rest.front() == '[') {
    const size_t close = rest.find(']');
    if (close == std::string::npos) {
      return InvalidArgumentError("--server: '" + url + "': unclosed '['");
    }
    a.host = rest.substr(1, close - 1);
    const std::string after = rest.substr(close + 1);
    if (!after.empty()) {
      if (after[0] != ':') {
        return InvalidArgumentError("--server: '" + url + "': bad port");
      }
      port = after.substr(1);
    }
  } else {
    const size_t colon = rest.rfind(':');
    a.host = rest.substr(0, colon);
    if (colon != std::string::npos) port = rest.substr(colon + 1);
  }
  if (a.host.empty()) {
    return InvalidArgumentError("--server: '" + url + "': no host");
  }
  if (!port.empty()) {
    StatusOr<long long> p = ParseInt(port);
    if (!p.ok() || *p < 1 || *p > 65535) {
      return InvalidArgumentError("--server: '" + url +
                                  "': the port must be 1..65535");
    }
    a.port = static_cast<int>(*p);
  }
  return a;
}

bool IsGlobalRemoteFlag(const std::string& arg) {
  for (const char* f : {"--server", "--token", "--json", "--timeout"}) {
    const std::string flag = f;
    if (arg == flag || arg.rfind(flag + "=", 0) == 0) return true;
  }
  return false;
}

int RunRemoteMode(const std::vector<std::string>& args) {
  remote::RemoteOptions options;
  std::optional<std::string> server, token;
  std::string timeout = "30";
  size_t i = 0;
  for (; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (!IsGlobalRemoteFlag(a)) break;
    if (a == "--json") {
      options.json = true;
      continue;
    }
    std::string name = a, value;
    const size_t eq = a.find('=');
    if (eq != std::string::npos) {
      name = a.substr(0, eq);
      value = a.substr(eq + 1);
    } else {
      if (i + 1 >= args.size()) return GlobalUsageError(a + " needs a value");
      value = args[++i];
    }
    if (name == "--server") server = value;
    if (name == "--token") token = value;
    if (name == "--timeout") timeout = value;
  }
  if (!server) {
    return GlobalUsageError("--token, --json and --timeout need --server URL");
  }
  StatusOr<ServerAddress> address = ParseServerUrl(*server);
  if (!address.ok()) return GlobalUsageError(address.status().message());
  StatusOr<double> seconds = ParseDouble(timeout);
  if (!seconds.ok() || !(*seconds > 0) || *seconds > 3600) {
    return GlobalUsageError(
        "--timeout must be a number of seconds in (0, 3600]");
  }
  options.url = *server;
  options.address = *address;
  options.timeout_ms = static_cast<int>(std::lround(*seconds * 1000));
  if (!token) {
    const char* env = std::getenv("ENGRAM_TOKEN");
    if (env != nullptr) token = env;
  }
  options.token = token.value_or("");

  if (i >= args.size()) return GlobalUsageError("give a COMMAND");
  const std::string command = args[i];
  std::vector<std::string> rest(args.begin() + static_cast<long>(i) + 1,
                                args.end());
  if (command == "help" || command == "--help" || command == "-h") {
    PrintRemoteUsage(stdout);
    return kExitOk;
  }
  if (command == "eval") {
    rest.push_back("--server");
    rest.push_back(*server);
    if (!options.token.empty()) {
      rest.push_back("--token");
      rest.push_back(options.token);
    }
    rest.push_back("--timeout");
    rest.push_back(timeout);
    return RunEval(rest);
  }
  for (const RemoteCommand& c : RemoteCommands()) {
    if (command != c.name) continue;
    remote::Context ctx;
    ctx.options = options;
    ctx.command = command;
    client::ClientOptions co;
    co.host = options.address.host;
    co.port = options.address.port;
    co.token = options.token;
    co.timeout_ms = options.timeout_ms;
    co.encoding = api::CloudEncoding::kXyz32;
    co.send_colors = true;  // a coloured file's colours go as xyzrgb32
    ctx.client = std::make_unique<client::Client>(co);
    return c.run(ctx, rest);
  }
  return GlobalUsageError("'" + command +
                          "' does not run against a server (it is local, or "
                          "unknown)");
}

}  // namespace engram::tools
