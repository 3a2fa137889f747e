// engramd on a PostgreSQL database, end to end: the real engramd started
// with --db postgresql://... on a private server
// (tests/testing/postgres_cluster.h), taught over HTTP, restarted; what it
// was taught is recognised again with the same answer, and the URI's
// password shows nowhere.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

#include "clients/cpp/engram_client.h"
#include "tests/server/engramd_testing.h"
#include "tests/testing/postgres_cluster.h"
#include "tests/testing/status_matchers.h"

namespace engram::testing {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

TEST(PostgresEngramdTest, TaughtCategoriesAreRecognisedAfterARestart) {
  TempDir dir;
  const std::string tokens = WriteTokensFile(dir);
  PostgresCluster& cluster = SharedPostgresCluster();
  StatusOr<std::string> uri = cluster.NewDatabase();
  ASSERT_OK(uri);
  // The server trusts local connections; the password is there to be hidden.
  const std::string db =
      "postgresql://postgres:pg-secret-pw@" +
      uri->substr(std::string("postgresql://postgres@").size());

  api::RecognizeRequest ask;
  ask.cloud = ToWire(SyntheticView("can", 77));
  std::string before;
  {
    StatusOr<std::unique_ptr<EngramdProcess>> server =
        EngramdProcess::Start(db, dir.path(), {"--tokens", tokens});
    ASSERT_OK(server);
    client::Client teacher = ClientOn((*server)->port(), kTeacherToken);
    for (const std::string kind : {"box", "can"}) {
      for (uint64_t seed = 1; seed <= 3; ++seed) {
        api::TeachViewRequest teach;
        teach.cloud = ToWire(SyntheticView(kind, seed));
        ASSERT_OK(teacher.TeachView(kind, teach));
      }
    }
    client::Client robot = ClientOn((*server)->port(), kRobotToken);
    StatusOr<api::RecognizeResponse> r = robot.Recognize(ask);
    ASSERT_OK(r);
    ASSERT_TRUE(r->category.has_value());
    EXPECT_EQ(*r->category, "can");
    before = api::ToJson(*r).dump();
    client::Client admin = ClientOn((*server)->port(), kAdminToken);
    StatusOr<api::Json> info = admin.Info();
    ASSERT_OK(info);
    EXPECT_EQ((*info)["database"],
              "postgresql://postgres:***@" +
                  uri->substr(std::string("postgresql://postgres@").size()));
    EXPECT_EQ((*server)->Terminate(), 0);
    EXPECT_THAT((*server)->Log(), Not(HasSubstr("pg-secret-pw")));
  }

  StatusOr<std::unique_ptr<EngramdProcess>> again =
      EngramdProcess::Start(db, dir.path(), {"--tokens", tokens});
  ASSERT_OK(again);
  client::Client reader = ClientOn((*again)->port(), kReaderToken);
  StatusOr<api::CategoryList> list = reader.ListCategories();
  ASSERT_OK(list);
  EXPECT_EQ(list->categories.size(), 2u);
  EXPECT_EQ(list->total_views, 6u);
  client::Client robot = ClientOn((*again)->port(), kRobotToken);
  StatusOr<api::RecognizeResponse> r = robot.Recognize(ask);
  ASSERT_OK(r);
  ASSERT_TRUE(r->category.has_value());
  EXPECT_EQ(*r->category, "can");
  EXPECT_EQ(api::ToJson(*r).dump(), before);
  EXPECT_EQ((*again)->Terminate(), 0);
  EXPECT_THAT((*again)->Log(), Not(HasSubstr("pg-secret-pw")));
}

// A malformed URI stops engramd at start with the reason, and a refusal
// to weaken commits on PostgreSQL is a usage error.
TEST(PostgresEngramdTest, BadUriOrSynchronousModeIsRefusedAtStart) {
  TempDir dir;
  StatusOr<std::unique_ptr<EngramdProcess>> bad =
      EngramdProcess::Start("postgresql://ana:pg-secret-pw@db:notaport/engram",
                            dir.path(), {"--no-auth"});
  ASSERT_FALSE(bad.ok());
  EXPECT_THAT(bad.status().message(),
              AllOf(HasSubstr("open_database"), HasSubstr("INVALID_ARGUMENT"),
                    Not(HasSubstr("pg-secret-pw"))));
  StatusOr<std::unique_ptr<EngramdProcess>> normal =
      EngramdProcess::Start("postgresql:///engram", dir.path(),
                            {"--no-auth", "--synchronous", "normal"});
  ASSERT_FALSE(normal.ok());
  EXPECT_THAT(normal.status().message(), HasSubstr("synchronous_commit"));
}

}  // namespace
}  // namespace engram::testing
