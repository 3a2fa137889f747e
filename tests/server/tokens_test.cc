// Tokens across restarts of the real engramd: the database is the source of
// truth, the tokens file (read at every start) only adds what it never saw.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>

#include "api/scene_messages.h"
#include "tests/server/engramd_testing.h"
#include "tests/testing/status_matchers.h"

namespace engram::testing {
namespace {

using ::testing::HasSubstr;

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

// Any robot token could post scenes as any robot name, and so overwrite
// another robot's world model. A token may now name the robots it acts as.
TEST(TokensTest, RobotTokenPostsScenesOnlyAsItsRobots) {
  TempDir dir;
  const std::string tokens = dir.File("tokens.txt");
  std::ofstream(tokens) << "ada admin " << kAdminToken << "\n"
                        << "cam1 robot cam1-secret-0123456789 r1,r1b\n"
                        << "any robot " << kRobotToken << "\n";
  auto server = EngramdProcess::Start(dir.File("engram.db"), dir.path(),
                                      {"--tokens", tokens});
  ASSERT_OK(server);
  const int port = (*server)->port();
  api::SceneRequest scene;
  for (const perception::Point& p : SyntheticView("box", 1, 500).points) {
    scene.cloud.cloud.points.push_back({p.x(), p.y(), p.z()});
  }
  client::Client cam1 = ClientOn(port, "cam1-secret-0123456789");
  EXPECT_OK(cam1.PostScene("r1", scene));
  EXPECT_OK(cam1.PostScene("r1b", scene));
  EXPECT_THAT(cam1.PostScene("r2", scene),
              StatusIs(StatusCode::kPermissionDenied,
                       HasSubstr("may act as r1, r1b, not as robot 'r2'")));
  EXPECT_THAT(cam1.Send("POST", "/v1/robots/r2/objects/1/grasps/plan", "{}")
                  .value()
                  .status,
              403);
  // A token that names no robots acts as any.
  client::Client any = ClientOn(port, kRobotToken);
  EXPECT_OK(any.PostScene("r2", scene));

  // Through the API: created bound, listed with its robots.
  client::Client admin = ClientOn(port, kAdminToken);
  StatusOr<client::RawResponse> created =
      admin.Send("POST", "/v1/tokens",
                 R"({"name": "cam2", "role": "robot", "robots": ["r2"]})");
  ASSERT_OK(created);
  ASSERT_EQ(created->status, 201) << created->body;
  const api::Json answer = api::Json::parse(created->body);
  EXPECT_EQ(answer["robots"], api::Json::array({"r2"}));
  client::Client cam2 = ClientOn(port, answer["token"].get<std::string>());
  EXPECT_OK(cam2.PostScene("r2", scene));
  EXPECT_THAT(cam2.PostScene("r1", scene),
              StatusIs(StatusCode::kPermissionDenied));
  StatusOr<client::RawResponse> list = admin.Send("GET", "/v1/tokens");
  ASSERT_OK(list);
  EXPECT_THAT(list->body, HasSubstr(R"("robots":["r1","r1b"])"));
  EXPECT_THAT(admin
                  .Send("POST", "/v1/tokens",
                        R"({"name": "x", "role": "robot", "robots": ["a/b"]})")
                  .value()
                  .body,
              HasSubstr("/robots/0"));
}

}  // namespace
}  // namespace engram::testing
