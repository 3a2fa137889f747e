// The subcommands of the `engram` program. Each takes the arguments after
// its name and returns the process exit code: 0 success, 2 usage error,
// 1 failure (bad input file, failed computation).
#ifndef ENGRAM_TOOLS_COMMANDS_H_
#define ENGRAM_TOOLS_COMMANDS_H_

#include <string>
#include <vector>

namespace engram::tools {

inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;
inline constexpr int kExitUsage = 2;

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
int RunDatagen(const std::vector<std::string>& args);
int RunEval(const std::vector<std::string>& args);

/// Every subcommand, in the order `engram help` lists them.
const std::vector<Command>& AllCommands();

}  // namespace engram::tools

#endif  // ENGRAM_TOOLS_COMMANDS_H_
