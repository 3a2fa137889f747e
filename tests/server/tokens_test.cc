// Tokens across restarts of the real engramd: the database is the source of
// truth, the tokens file (read at every start) only adds what it never saw.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>

#include "tests/server/engramd_testing.h"
#include "tests/testing/status_matchers.h"

namespace engram::testing {
namespace {

// An admin deleted a robot's token through the API; at the next start the
// tokens file put it back, and the robot was let in again.
TEST(TokensTest, TokenDeletedThroughTheApiStaysDeletedAfterRestart) {
  TempDir dir;
  const std::string db = dir.File("engram.db");
  const std::string tokens = WriteTokensFile(dir);
  {
    auto server = EngramdProcess::Start(db, dir.path(), {"--tokens", tokens});
    ASSERT_OK(server);
    client::Client admin = ClientOn((*server)->port(), kAdminToken);
    StatusOr<client::RawResponse> deleted =
        admin.Send("DELETE", "/v1/tokens/r2");
    ASSERT_OK(deleted);
    ASSERT_EQ(deleted->status, 200) << deleted->body;
  }
  std::ofstream(tokens, std::ios::app)
      << "newcomer robot newcomer-secret-0123456789\n";
  auto server = EngramdProcess::Start(db, dir.path(), {"--tokens", tokens});
  ASSERT_OK(server);
  client::Client robot = ClientOn((*server)->port(), kRobotToken);
  EXPECT_THAT(robot.ListCategories(), StatusIs(StatusCode::kUnauthenticated));
  client::Client newcomer =
      ClientOn((*server)->port(), "newcomer-secret-0123456789");
  EXPECT_OK(newcomer.ListCategories());
  EXPECT_OK(ClientOn((*server)->port(), kTeacherToken).ListCategories());
}

}  // namespace
}  // namespace engram::testing
