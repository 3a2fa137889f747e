// The subcommands of the `engram` program. Each takes the arguments after
// its name and returns the process exit code: 0 success, 2 usage error,
// 1 failure (bad input file, failed computation); against a server
// (`engram --server URL ...`, docs/clients.md) also 3 the server answered
// with an error and 4 no answer.
#ifndef ENGRAM_TOOLS_COMMANDS_H_
#define ENGRAM_TOOLS_COMMANDS_H_

#include <string>
#include <vector>

#include "common/status.h"

namespace engram::tools {

inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;
inline constexpr int kExitUsage = 2;
inline constexpr int kExitServerError = 3;
inline constexpr int kExitUnreachable = 4;

struct Command {
  const char* name;
  const char* summary;
  int (*run)(const std::vector<std::string>& args);
};

int RunDescribe(const std::vector<std::string>& args);
int RunSynth(const std::vector<std::string>& args);
int RunTeach(const std::vector<std::string>& args);
int RunCorrect(const std::vector<std::string>& args);
int RunAsk(const std::vector<std::string>& args);
int RunForget(const std::vector<std::string>& args);
int RunTeachAffordance(const std::vector<std::string>& args);
int RunTeachGrasp(const std::vector<std::string>& args);
int RunGrasp(const std::vector<std::string>& args);
int RunKnowledge(const std::vector<std::string>& args);
int RunGraspBench(const std::vector<std::string>& args);
int RunSegmentEval(const std::vector<std::string>& args);
int RunDatagen(const std::vector<std::string>& args);
int RunEval(const std::vector<std::string>& args);
int RunDemoTeach(const std::vector<std::string>& args);

/// Remote mode (tools/remote_command.cc): `engram --server URL [--token T]
/// [--json] [--timeout S] COMMAND ARGS` runs COMMAND against engramd.
/// IsGlobalRemoteFlag says whether argv[1] starts that mode.
bool IsGlobalRemoteFlag(const std::string& arg);
int RunRemoteMode(const std::vector<std::string>& args);

/// Where --server points: http://HOST[:PORT] (IPv6 as [::1]; port 8080 by
/// default). InvalidArgument naming --server for anything else (https, a
/// path, a bad port).
struct ServerAddress {
  std::string host;
  int port = 8080;
};
StatusOr<ServerAddress> ParseServerUrl(const std::string& url);

/// Every subcommand, in the order `engram help` lists them.
const std::vector<Command>& AllCommands();

}  // namespace engram::tools

#endif  // ENGRAM_TOOLS_COMMANDS_H_
