// A gtest fixture for the CLI tests that run `engram --server URL ...`
// against a live engramd: every test gets a fresh server (and knowledge
// base) with one token per role, and runs this build's `engram` with stdout
// and stderr captured apart, so that a test can assert what the user sees on
// each. It exists so that the remote CLI suites share one way of starting
// the server and running the binary.
// Thread-compatible: one fixture per test, each run forks its own process.
#ifndef ENGRAM_TESTS_TESTING_REMOTE_CLI_FIXTURE_H_
#define ENGRAM_TESTS_TESTING_REMOTE_CLI_FIXTURE_H_

#include <gtest/gtest.h>

#include <fstream>
#include <memory>
#include <sstream>
#include <string>

#include "tests/server/engramd_testing.h"
#include "tests/testing/engram_cli.h"
#include "tests/testing/paths.h"
#include "tests/testing/status_matchers.h"

namespace engram::testing {

/// What one run of `engram` printed, stdout and stderr apart.
struct RemoteCliRun {
  /// The process's exit code, or -1 when it did not exit normally (a signal)
  /// or could not be started.
  int exit_code = -1;
  std::string out;
  std::string err;
};

class RemoteCliFixture : public ::testing::Test {
 protected:
  /// Starts engramd on a fresh database with WriteTokensFile's tokens.
  void SetUp() override {
    cli_dir_ = std::make_unique<TempDir>();
    server_dir_ = std::make_unique<TempDir>();
    auto server =
        EngramdProcess::Start(server_dir_->File("k.db"), server_dir_->path(),
                              {"--tokens", WriteTokensFile(*server_dir_)});
    ASSERT_OK(server);
    server_ = *std::move(server);
  }
  void TearDown() override {
    server_.reset();
    server_dir_.reset();
    cli_dir_.reset();
  }

  /// The base URL of this test's server.
  std::string Url() const {
    return "http://127.0.0.1:" + std::to_string(server_->port());
  }

  /// Runs `ENV engram ARGS` (ENV: shell variable assignments, may be empty)
  /// with stdout and stderr captured apart.
  RemoteCliRun Engram(const std::string& args,
                      const std::string& env = "") const {
    static int counter = 0;
    const std::string err_path =
        cli_dir_->File("stderr." + std::to_string(++counter));
    const CliRun run = RunCommand(env + " " + ::engram::testing::BinaryDir() +
                                  "/tools/engram " + args + " 2>" + err_path);
    std::ifstream in(err_path, std::ios::binary);
    std::stringstream err;
    err << in.rdbuf();
    return {run.exit_code, run.out, err.str()};
  }

  /// `engram --server URL --token TOKEN ARGS` against this test's server.
  RemoteCliRun As(const char* token, const std::string& args) const {
    return Engram("--server " + Url() + " --token " + token + " " + args);
  }

 private:
  std::unique_ptr<TempDir> cli_dir_;
  std::unique_ptr<TempDir> server_dir_;
  std::unique_ptr<EngramdProcess> server_;
};

}  // namespace engram::testing

#endif  // ENGRAM_TESTS_TESTING_REMOTE_CLI_FIXTURE_H_
