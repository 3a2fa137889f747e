// Runs the real `engram` binary of this build as a user would, for the CLI
// tests: the command's stdout and exit code (stderr is discarded).
// BinaryDir() (tests/testing/paths.h) is where the build put the binaries.
// Thread-compatible: each call forks its own process.
#ifndef ENGRAM_TESTS_TESTING_ENGRAM_CLI_H_
#define ENGRAM_TESTS_TESTING_ENGRAM_CLI_H_

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

#include "tests/testing/paths.h"

namespace engram::testing {

struct CliRun {
  /// The process's exit code, or -1 when it did not exit normally (a signal)
  /// or could not be started.
  int exit_code = -1;
  std::string out;
};

/// Runs `command` through the shell and collects its stdout.
inline CliRun RunCommand(const std::string& command) {
  CliRun run;
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return run;
  std::array<char, 4096> buf;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), pipe)) > 0) {
    run.out.append(buf.data(), n);
  }
  const int status = pclose(pipe);
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return run;
}

/// `engram ARGS` from this build's tools/ folder, stderr discarded.
inline CliRun Engram(const std::string& args) {
  return RunCommand(::engram::testing::BinaryDir() + "/tools/engram " + args +
                    " 2>/dev/null");
}

}  // namespace engram::testing

#endif  // ENGRAM_TESTS_TESTING_ENGRAM_CLI_H_
