// Tokens across restarts of the real engramd: the database is the source of
// truth, the tokens file (read at every start) only adds what it never saw.
// Replicas sharing a database share their tokens: those run on a PostgreSQL
// database of a private server (tests/testing/postgres_cluster.h).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <fstream>
#include <functional>
#include <optional>
#include <thread>

#include "api/scene_messages.h"
#include "server/auth.h"
#include "tests/server/engramd_testing.h"
#include "tests/testing/postgres_cluster.h"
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

// Polls `call` until it answers `want` or `within` has passed; returns how
// long it took, or nullopt if it never did.
std::optional<std::chrono::milliseconds> Eventually(
    const std::function<int()>& call, int want,
    std::chrono::milliseconds within) {
  const auto start = std::chrono::steady_clock::now();
  while (true) {
    const int got = call();
    const auto took = std::chrono::duration_cast<std::chrono::milliseconds>(
        std::chrono::steady_clock::now() - start);
    if (got == want) return took;
    if (took > within) return std::nullopt;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

// Several engramd may serve one database (replicas on one PostgreSQL
// database; a SQLite file has one engramd). Each cached the tokens and
// reloaded them only after its own changes, so a token created through one
// was unknown to the others, and a token deleted (revoked) through one kept
// working on the others until they restarted.
TEST(TokensTest, TokenRevokedOnOneReplicaIsRefusedByTheOther) {
  TempDir dir;
  StatusOr<std::string> db = SharedPostgresCluster().NewDatabase();
  ASSERT_OK(db);
  const std::string tokens = WriteTokensFile(dir);
  auto a = EngramdProcess::Start(*db, dir.path(), {"--tokens", tokens});
  ASSERT_OK(a);
  auto b = EngramdProcess::Start(*db, dir.path(), {"--tokens", tokens});
  ASSERT_OK(b);
  client::Client admin_a = ClientOn((*a)->port(), kAdminToken);
  client::Client admin_b = ClientOn((*b)->port(), kAdminToken);
  // The bound docs/api.md states, with room for a loaded machine.
  const std::chrono::milliseconds slack(1000);

  const auto status = [](client::Client& c) {
    StatusOr<client::RawResponse> r = c.Send("GET", "/v1/categories");
    return r.ok() ? r->status : -1;
  };
  const auto ms = [](const std::optional<std::chrono::milliseconds>& t) {
    return t ? static_cast<long long>(t->count()) : -1LL;
  };

  // Created on A: works on B, and B lists it.
  StatusOr<client::RawResponse> created = admin_a.Send(
      "POST", "/v1/tokens", R"({"name": "cam9", "role": "robot"})");
  ASSERT_OK(created);
  ASSERT_EQ(created->status, 201) << created->body;
  client::Client cam9_b =
      ClientOn((*b)->port(),
               api::Json::parse(created->body)["token"].get<std::string>());
  const auto works = Eventually([&] { return status(cam9_b); }, 200,
                                server::kUnknownTokenCheckInterval + slack);
  EXPECT_TRUE(works.has_value()) << "a token created on A never worked on B";
  EXPECT_THAT(admin_b.Send("GET", "/v1/tokens").value().body,
              HasSubstr("\"cam9\""));

  // A token both have used, deleted (revoked) on A: refused by B within the
  // bound, and for good.
  client::Client robot_a = ClientOn((*a)->port(), kRobotToken);
  client::Client robot_b = ClientOn((*b)->port(), kRobotToken);
  ASSERT_EQ(status(robot_a), 200);
  ASSERT_EQ(status(robot_b), 200);
  StatusOr<client::RawResponse> deleted =
      admin_a.Send("DELETE", "/v1/tokens/r2");
  ASSERT_OK(deleted);
  ASSERT_EQ(deleted->status, 200) << deleted->body;
  EXPECT_EQ(status(robot_a), 401);
  const auto refused = Eventually([&] { return status(robot_b); }, 401,
                                  server::kTokenCheckInterval + slack);
  EXPECT_TRUE(refused.has_value()) << "a token revoked on A still works on B";
  std::printf(
      "created on A, worked on B after %lld ms; revoked on A, refused by B "
      "after %lld ms\n",
      ms(works), ms(refused));
  EXPECT_EQ(status(robot_b), 401);
  // The other tokens still work on both.
  EXPECT_EQ(status(cam9_b), 200);
  EXPECT_OK(ClientOn((*a)->port(), kTeacherToken).ListCategories());
  EXPECT_OK(ClientOn((*b)->port(), kTeacherToken).ListCategories());
}

}  // namespace
}  // namespace engram::testing
