// `engram knowledge copy --from SRC --to DST`: a knowledge base taught
// through the real engramd on a SQLite file, copied to a PostgreSQL
// database (tests/testing/postgres_cluster.h) and from there to a new
// SQLite file. engramd started on each copy answers a fixed set of
// recognize and plan requests byte for byte as the original did, with the
// tokens and the revoked secrets it had.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "clients/cpp/engram_client.h"
#include "tests/server/engramd_testing.h"
#include "tests/testing/engram_cli.h"
#include "tests/testing/postgres_cluster.h"
#include "tests/testing/status_matchers.h"

namespace engram::testing {
namespace {

using ::testing::HasSubstr;
using Json = nlohmann::json;

// The answers of the engramd on `port` to the fixed requests, as JSON text:
// recognitions of views never taught, grasp plans with and without the
// affordance named, and the listings.
std::vector<std::string> Answers(int port) {
  std::vector<std::string> out;
  client::Client robot = ClientOn(port, kRobotToken);
  for (const std::string kind : {"box", "can", "mug"}) {
    for (uint64_t seed : {40, 41}) {
      api::RecognizeRequest ask;
      ask.cloud = ToWire(SyntheticView(kind, seed));
      ask.top = 3;
      StatusOr<api::RecognizeResponse> r = robot.Recognize(ask);
      out.push_back(r.ok() ? api::ToJson(*r).dump() : r.status().ToString());
    }
  }
  for (const bool named : {true, false}) {
    api::PlanGraspRequest plan;
    plan.cloud = ToWire(GraspObject(/*seed=*/22));
    if (named) plan.affordance = "side_grasp";
    StatusOr<api::PlanGraspResponse> r = robot.PlanGrasp(plan);
    out.push_back(r.ok() ? api::ToJson(*r).dump() : r.status().ToString());
  }
  client::Client admin = ClientOn(port, kAdminToken);
  for (const char* path :
       {"/v1/categories", "/v1/affordances", "/v1/grasps", "/v1/tokens"}) {
    StatusOr<client::RawResponse> r = admin.Send("GET", path);
    out.push_back(r.ok() ? std::to_string(r->status) + " " + r->body
                         : r.status().ToString());
  }
  return out;
}

int Status(int port, const std::string& token) {
  StatusOr<client::RawResponse> r =
      ClientOn(port, token).Send("GET", "/v1/categories");
  return r.ok() ? r->status : -1;
}

// `engram knowledge copy` with stderr kept.
CliRun Copy(const std::string& from, const std::string& to) {
  return RunCommand(BinaryDir() + "/tools/engram knowledge copy --from '" +
                    from + "' --to '" + to + "' 2>&1");
}

TEST(KnowledgeCopyTest, CopiesAnswerAsTheOriginalSqliteToPostgresToSqlite) {
  TempDir dir;
  const std::string original = dir.File("original.db");
  const std::string tokens = WriteTokensFile(dir);
  std::vector<std::string> before;
  std::string revoked_secret;
  {
    auto server =
        EngramdProcess::Start(original, dir.path(), {"--tokens", tokens});
    ASSERT_OK(server);
    client::Client teacher = ClientOn((*server)->port(), kTeacherToken);
    for (const std::string kind : {"box", "can", "mug"}) {
      for (uint64_t seed = 1; seed <= 3; ++seed) {
        api::TeachViewRequest teach;
        teach.cloud = ToWire(SyntheticView(kind, seed));
        teach.correction = seed == 3;
        ASSERT_OK(teacher.TeachView(kind, teach));
      }
    }
    ASSERT_OK(TeachSideGrasp(teacher));
    // A token made through the API, and one made and revoked.
    client::Client admin = ClientOn((*server)->port(), kAdminToken);
    ASSERT_OK(admin.Send("POST", "/v1/tokens",
                         R"({"name": "cam9", "role": "robot"})"));
    StatusOr<client::RawResponse> made =
        admin.Send("POST", "/v1/tokens", R"({"name": "old", "role": "robot"})");
    ASSERT_OK(made);
    ASSERT_EQ(made->status, 201) << made->body;
    revoked_secret = Json::parse(made->body)["token"].get<std::string>();
    ASSERT_EQ(admin.Send("DELETE", "/v1/tokens/old")->status, 200);
    before = Answers((*server)->port());
    EXPECT_EQ((*server)->Terminate(), 0);
  }
  ASSERT_THAT(before[0], HasSubstr("\"category\":\"box\""));
  ASSERT_THAT(before[6], HasSubstr("\"found\":true"));

  StatusOr<std::string> postgres = SharedPostgresCluster().NewDatabase();
  ASSERT_OK(postgres);
  const std::string copy = dir.File("copy.db");
  const CliRun to_postgres = Copy(original, *postgres);
  ASSERT_EQ(to_postgres.exit_code, 0) << to_postgres.out;
  const Json counts = Json::parse(to_postgres.out);
  EXPECT_EQ(counts["views"], 9);
  EXPECT_EQ(counts["affordance_instances"], 1);
  EXPECT_EQ(counts["grasp_templates"], 1);
  EXPECT_EQ(counts["tokens"], 5);
  EXPECT_EQ(counts["revoked_tokens"], 1);
  EXPECT_EQ(counts["ids_kept"], true);
  const CliRun to_sqlite = Copy(*postgres, copy);
  ASSERT_EQ(to_sqlite.exit_code, 0) << to_sqlite.out;
  EXPECT_EQ(Json::parse(to_sqlite.out)["views"], 9);

  // A destination that holds anything is refused, and left as it was.
  const CliRun again = Copy(original, copy);
  EXPECT_EQ(again.exit_code, 1) << again.out;
  EXPECT_THAT(again.out, HasSubstr("the destination is not empty (3 "
                                   "categories, 9 views"));
  EXPECT_EQ(Copy(dir.File("missing.db"), dir.File("new.db")).exit_code, 1);

  for (const std::string& db : {*postgres, copy}) {
    SCOPED_TRACE(db);
    // The tokens file names the revoked secret again: it stays revoked.
    const std::string file = dir.File("tokens_again.txt");
    std::ofstream(file) << "old robot " << revoked_secret << "\n";
    auto server = EngramdProcess::Start(db, dir.path(), {"--tokens", file});
    ASSERT_OK(server);
    const std::vector<std::string> after = Answers((*server)->port());
    ASSERT_EQ(after.size(), before.size());
    for (size_t i = 0; i < before.size(); ++i) {
      EXPECT_EQ(after[i], before[i]) << "answer " << i;
    }
    EXPECT_EQ(Status((*server)->port(), revoked_secret), 401);
    EXPECT_EQ(Status((*server)->port(), kReaderToken), 200);
    EXPECT_EQ((*server)->Terminate(), 0);
  }
}

}  // namespace
}  // namespace engram::testing
