// Demonstration (a) of docs/scenes.md run as a test: `engram demo-teach`
// against the real engramd. Prior knowledge of two categories comes from batch
// views; in the generated scenes the two new categories are taught online
// by TrackID and recognised in the later scenes.
#include <gtest/gtest.h>

#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

#include "tests/server/engramd_testing.h"
#include "tests/testing/paths.h"
#include "tests/testing/status_matchers.h"

namespace engram::testing {
namespace {

// Runs `command`, returns its exit status and stdout.
std::pair<int, std::string> RunCommand(const std::string& command) {
  std::string out;
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return {-1, ""};
  char buf[4096];
  size_t n = 0;
  while ((n = std::fread(buf, 1, sizeof buf, pipe)) > 0) out.append(buf, n);
  const int status = pclose(pipe);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

TEST(SceneDemoTest, NewCategoriesTaughtOnlineByTrackIdAreRecognisedLater) {
  const std::string engram = ::engram::testing::BinaryDir() + "/tools/engram";
  ASSERT_EQ(access(engram.c_str(), X_OK), 0)
      << engram << " is missing: build the engram target";
  TempDir dir;
  const std::string tokens = WriteTokensFile(dir);
  StatusOr<std::unique_ptr<EngramdProcess>> server = EngramdProcess::Start(
      dir.File("engram.db"), dir.path(), {"--tokens", tokens});
  ASSERT_OK(server);
  const std::string url =
      "http://127.0.0.1:" + std::to_string((*server)->port());
  // A reader may not teach: the demo stops with the server's error.
  auto [refused, unused] =
      RunCommand(engram + " demo-teach --server " + url + " --token " +
                 kReaderToken + " 2>/dev/null");
  EXPECT_EQ(refused, 3) << "exit 3: the server refused";
  auto [status, out] = RunCommand(engram + " demo-teach --server " + url +
                                  " --token " + kTeacherToken + " --json");
  ASSERT_EQ(status, 0) << out;
  const nlohmann::json summary = nlohmann::json::parse(out, nullptr, false);
  ASSERT_FALSE(summary.is_discarded()) << out;
  EXPECT_EQ(summary["taught_online"], 2) << "each new category taught once";
  int asked = 0, right = 0;
  for (const std::string category : {"bowl", "banana"}) {
    const nlohmann::json& c = summary["new_categories"][category];
    ASSERT_TRUE(c["first_taught_in_scene"].is_number()) << category;
    EXPECT_GE(c["right_after"].get<int>(), 1)
        << category << " never recognised after it was taught";
    asked += c["asked_after"].get<int>();
    right += c["right_after"].get<int>();
  }
  EXPECT_GE(2 * right, asked) << "new categories: " << right << " of " << asked
                              << " right after teaching";
  int prior_asked = 0, prior_right = 0;
  for (const std::string category : {"can", "cereal_box"}) {
    prior_asked += summary["prior_categories"][category]["asked"].get<int>();
    prior_right += summary["prior_categories"][category]["right"].get<int>();
  }
  EXPECT_GE(2 * prior_right, prior_asked) << "prior categories";
  // Every step names a track and the action taken.
  ASSERT_FALSE(summary["steps"].empty());
  for (const nlohmann::json& step : summary["steps"]) {
    EXPECT_TRUE(step["track_id"].is_number());
    EXPECT_TRUE(step["action"] == "ok" || step["action"] == "correct" ||
                step["action"] == "teach (new category)");
  }
}

}  // namespace
}  // namespace engram::testing
