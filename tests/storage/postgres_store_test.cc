// The PostgreSQL store's own cases, against a real server
// (tests/testing/postgres_cluster.h): its migrations (all missing versions
// in one transaction, once when two processes open a new database at once,
// a newer schema refused), its URIs, and the server going away under it
// (stopped, immediately as in a crash, and started again). What both stores
// do alike is in store_contract_test.cc.
#include "storage/postgres_store.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <atomic>
#include <string>
#include <thread>
#include <vector>

#include "migrations/migrations.h"
#include "tests/testing/postgres_cluster.h"
#include "tests/testing/status_matchers.h"

namespace engram::storage {
namespace {

using ::engram::testing::PostgresCluster;
using ::engram::testing::SharedPostgresCluster;
using ::engram::testing::StatusIs;
using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::Not;

NewView SmallView(const std::string& category) {
  NewView v;
  v.category = category;
  for (int i = 0; i < 5; ++i) v.cloud.points.emplace_back(0.01 * i, 0.02, 0.5);
  v.descriptor = {1.0f, 2.0f};
  v.points_used = 5;
  v.frame = "cam";
  return v;
}

std::unique_ptr<KnowledgeStore> OpenOrDie(const std::string& uri) {
  StatusOr<std::unique_ptr<KnowledgeStore>> store = OpenPostgresStore(uri);
  KS_CHECK(store.ok()) << store.status().ToString();
  return *std::move(store);
}

std::string Version(const PostgresCluster& cluster, const std::string& uri) {
  StatusOr<std::string> v =
      cluster.QueryText(uri, "SELECT version FROM schema_version");
  return v.ok() ? *v : v.status().ToString();
}

// A database with the migrations up to `version` applied by hand, as a
// binary of that version would have left it.
std::string DatabaseAtVersion(PostgresCluster& cluster, int version) {
  StatusOr<std::string> uri = cluster.NewDatabase();
  KS_CHECK(uri.ok()) << uri.status().ToString();
  for (const migrations::Migration& m : migrations::PostgresAll()) {
    if (m.version > version) break;
    KS_CHECK(cluster.Execute(*uri, std::string(m.sql)).ok()) << m.name;
  }
  KS_CHECK(cluster
               .Execute(*uri, "UPDATE schema_version SET version = " +
                                  std::to_string(version))
               .ok());
  return *uri;
}

// A server of the test's own, which it may stop, with a database and a
// store on it.
struct OwnServer {
  std::unique_ptr<PostgresCluster> cluster;
  std::string uri;
  std::unique_ptr<KnowledgeStore> store;
};

OwnServer StartOwnServer() {
  OwnServer own;
  StatusOr<std::unique_ptr<PostgresCluster>> cluster =
      PostgresCluster::Create();
  KS_CHECK(cluster.ok()) << cluster.status().ToString();
  own.cluster = *std::move(cluster);
  StatusOr<std::string> uri = own.cluster->NewDatabase();
  KS_CHECK(uri.ok()) << uri.status().ToString();
  own.uri = *uri;
  own.store = OpenOrDie(own.uri);
  return own;
}

TEST(PostgresMigrationsTest, OneFileForEachSqliteFileWithItsVersionAndName) {
  const auto& sqlite = migrations::All();
  const auto& postgres = migrations::PostgresAll();
  ASSERT_EQ(postgres.size(), sqlite.size());
  for (size_t i = 0; i < sqlite.size(); ++i) {
    EXPECT_EQ(postgres[i].version, sqlite[i].version);
    EXPECT_EQ(postgres[i].name, sqlite[i].name);
    EXPECT_FALSE(postgres[i].sql.empty());
  }
}

// This binary's schema version.
std::string Latest() {
  return std::to_string(migrations::PostgresAll().back().version);
}

TEST(PostgresStoreTest, NewDatabaseGetsEveryMigration) {
  PostgresCluster& cluster = SharedPostgresCluster();
  StatusOr<std::string> uri = cluster.NewDatabase();
  ASSERT_OK(uri);
  auto store = OpenOrDie(*uri);
  EXPECT_EQ(Version(cluster, *uri),
            std::to_string(migrations::PostgresAll().back().version));
  EXPECT_EQ(*store->IntegrityCheck(), "ok");
  EXPECT_EQ(*store->TokensGeneration(), 0);
}

// The missing versions are applied together: the version row and what the
// last migration inserted were written by one transaction.
TEST(PostgresStoreTest, VersionTwoIsBroughtToTheLatestInOneTransaction) {
  PostgresCluster& cluster = SharedPostgresCluster();
  const std::string uri = DatabaseAtVersion(cluster, 2);
  auto store = OpenOrDie(uri);
  EXPECT_EQ(Version(cluster, uri), Latest());
  EXPECT_EQ(*cluster.QueryText(uri,
                               "SELECT (SELECT xmin::text FROM schema_version)"
                               " = (SELECT xmin::text FROM tokens_generation)"),
            "t");
  // 0003's column and 0004's trigger are there.
  ASSERT_OK(store->PutToken(
      {"r1", "robot", std::string(64, 'a'), "", "", {"r2", "r3"}}, "admin"));
  StatusOr<std::vector<TokenRecord>> tokens = store->LoadTokens();
  ASSERT_OK(tokens);
  ASSERT_EQ(tokens->size(), 1u);
  EXPECT_EQ((*tokens)[0].robots, (std::vector<std::string>{"r2", "r3"}));
  EXPECT_EQ(*store->TokensGeneration(), 1);
}

// A migration that fails leaves the database at its version, with none of
// the other missing migrations applied.
TEST(PostgresStoreTest, AFailingMigrationChangesNothing) {
  PostgresCluster& cluster = SharedPostgresCluster();
  const std::string uri = DatabaseAtVersion(cluster, 2);
  ASSERT_OK(cluster.Execute(uri, "CREATE TABLE tokens_generation (x integer)"));
  EXPECT_THAT(
      OpenPostgresStore(uri),
      StatusIs(StatusCode::kInternal, HasSubstr("0004_tokens_generation.sql")));
  EXPECT_EQ(Version(cluster, uri), "2");
  EXPECT_EQ(*cluster.QueryText(uri,
                               "SELECT count(*) FROM information_schema."
                               "columns WHERE table_name = 'tokens' AND "
                               "column_name = 'robots'"),
            "0");
}

TEST(PostgresStoreTest, DatabaseNewerThanBinaryIsRefusedNamingBothVersions) {
  PostgresCluster& cluster = SharedPostgresCluster();
  StatusOr<std::string> uri = cluster.NewDatabase();
  ASSERT_OK(uri);
  { OpenOrDie(*uri); }
  ASSERT_OK(cluster.Execute(*uri, "UPDATE schema_version SET version = 99"));
  EXPECT_THAT(
      OpenPostgresStore(*uri),
      StatusIs(StatusCode::kFailedPrecondition,
               AllOf(HasSubstr("schema version 99"),
                     HasSubstr("newer than this engramd's " + Latest()))));
  EXPECT_EQ(Version(cluster, *uri), "99");
}

TEST(PostgresStoreTest, AnotherProgramsDatabaseIsDataLossAndUntouched) {
  PostgresCluster& cluster = SharedPostgresCluster();
  StatusOr<std::string> uri = cluster.NewDatabase();
  ASSERT_OK(uri);
  ASSERT_OK(cluster.Execute(*uri, "CREATE TABLE notes (body text)"));
  EXPECT_THAT(OpenPostgresStore(*uri),
              StatusIs(StatusCode::kDataLoss,
                       HasSubstr("not an engram knowledge base")));
  EXPECT_EQ(*cluster.QueryText(*uri,
                               "SELECT count(*) FROM pg_tables WHERE "
                               "schemaname = 'public'"),
            "1");
}

// Two processes starting on one new database at the same moment: the
// advisory lock lets one migrate while the other waits, then finds the
// schema migrated (a second migration would fail on the existing tables).
TEST(PostgresStoreTest, TwoStoresOpeningOneNewDatabaseAtOnceMigrateItOnce) {
  PostgresCluster& cluster = SharedPostgresCluster();
  for (int round = 0; round < 3; ++round) {
    StatusOr<std::string> uri = cluster.NewDatabase();
    ASSERT_OK(uri);
    std::atomic<int> ready{0};
    std::vector<Status> opened(2, InternalError("not run"));
    std::vector<std::thread> threads;
    for (int i = 0; i < 2; ++i) {
      threads.emplace_back([&, i] {
        ready.fetch_add(1);
        while (ready.load() < 2) {
        }
        opened[static_cast<size_t>(i)] = OpenPostgresStore(*uri).status();
      });
    }
    for (std::thread& t : threads) t.join();
    EXPECT_OK(opened[0]);
    EXPECT_OK(opened[1]);
    EXPECT_EQ(Version(cluster, *uri), Latest());
    EXPECT_EQ(
        *cluster.QueryText(*uri, "SELECT count(*) FROM tokens_generation"),
        "1");
  }
}

TEST(PostgresStoreTest, MalformedUriIsInvalidArgumentWithoutThePassword) {
  for (const std::string uri :
       {"postgresql://ana:secret-pw@[::1/engram",
        "postgresql://ana:secret-pw@db/engram?no_such_option=1",
        "postgresql://ana:secret-pw@db:99999/engram",
        "postgresql://ana:secret-pw@db:port/engram",
        "postgresql://ana:secret-pw%zz@db/engram",
        "postgres://db/engram?password=secret-pw&sslmode=%zz",
        "mysql://ana:secret-pw@db/engram"}) {
    EXPECT_THAT(OpenPostgresStore(uri), StatusIs(StatusCode::kInvalidArgument,
                                                 Not(HasSubstr("secret"))))
        << uri;
  }
}

TEST(PostgresStoreTest, UnreachableServerIsUnavailableWithoutThePassword) {
  const std::string uri =
      "postgresql://ana:secret-pw@/engram?host=/nonexistent-engram-dir&port=5";
  StatusOr<std::unique_ptr<KnowledgeStore>> store = OpenPostgresStore(uri);
  EXPECT_THAT(store, StatusIs(StatusCode::kUnavailable,
                              AllOf(HasSubstr("cannot connect to "
                                              "postgresql://ana:***@/engram"),
                                    HasSubstr("No such file or directory"),
                                    Not(HasSubstr("secret-pw")))));
  EXPECT_EQ(RedactedPostgresUri(uri),
            "postgresql://ana:***@/engram?host=/nonexistent-engram-dir&port=5");
  EXPECT_EQ(RedactedPostgresUri("postgres://h/db?password=x&port=1"),
            "postgres://h/db?password=***&port=1");
  EXPECT_TRUE(IsPostgresUri("postgres://h/db"));
  EXPECT_FALSE(IsPostgresUri("var/engram.db"));
}

// The server's own crash after a change was acknowledged: the change was
// committed with synchronous_commit on, so the WAL has it.
TEST(PostgresStoreTest, AcknowledgedWriteSurvivesAnImmediateStop) {
  OwnServer own = StartOwnServer();
  PostgresCluster* cluster = own.cluster.get();
  KnowledgeStore* store = own.store.get();
  StatusOr<AddViewResult> added = store->AddView(SmallView("mug"), "t");
  ASSERT_OK(added);
  ASSERT_OK(cluster->Stop(PostgresCluster::StopMode::kImmediate));
  ASSERT_OK(cluster->Start());
  auto reopened = OpenOrDie(own.uri);
  StatusOr<std::vector<ViewRecord>> views = reopened->LoadViews(true);
  ASSERT_OK(views);
  ASSERT_EQ(views->size(), 1u);
  EXPECT_EQ((*views)[0].id, added->view_id);
  EXPECT_EQ((*views)[0].cloud.size(), 5u);
  EXPECT_EQ(reopened->LoadAudit(0, 10)->size(), 1u);
  // The first store reconnects by itself.
  EXPECT_EQ(store->LoadViews(false)->size(), 1u);
}

TEST(PostgresStoreTest, ServerAwayIsUnavailableThenTheStoreReconnects) {
  OwnServer own = StartOwnServer();
  PostgresCluster* cluster = own.cluster.get();
  KnowledgeStore* store = own.store.get();
  ASSERT_OK(store->AddView(SmallView("mug"), "t"));
  ASSERT_OK(cluster->Stop());
  EXPECT_THAT(store->Counts(),
              StatusIs(StatusCode::kUnavailable, HasSubstr("connection")));
  EXPECT_THAT(store->AddView(SmallView("mug"), "t"),
              StatusIs(StatusCode::kUnavailable, HasSubstr("reconnecting")));
  EXPECT_THAT(store->LoadContents(), StatusIs(StatusCode::kUnavailable));
  EXPECT_THAT(OpenPostgresStore(own.uri), StatusIs(StatusCode::kUnavailable));
  ASSERT_OK(cluster->Start());
  ASSERT_OK(store->AddView(SmallView("mug"), "t"));
  StatusOr<KnowledgeCounts> counts = store->Counts();
  ASSERT_OK(counts);
  EXPECT_EQ(counts->views, 2u);
  EXPECT_EQ(counts->audit_entries, 2u);
}

// A restart between two calls: the next call finds its connection lost
// before anything was sent, reconnects and runs; the caller sees nothing.
TEST(PostgresStoreTest, ARestartBetweenCallsIsNotSeen) {
  OwnServer own = StartOwnServer();
  PostgresCluster* cluster = own.cluster.get();
  KnowledgeStore* store = own.store.get();
  ASSERT_OK(store->AddView(SmallView("mug"), "t"));
  for (PostgresCluster::StopMode mode :
       {PostgresCluster::StopMode::kFast,
        PostgresCluster::StopMode::kImmediate}) {
    ASSERT_OK(cluster->Stop(mode));
    ASSERT_OK(cluster->Start());
    ASSERT_OK(store->AddView(SmallView("mug"), "t"));
  }
  ASSERT_OK(cluster->Stop());
  ASSERT_OK(cluster->Start());
  StatusOr<std::vector<ViewRecord>> views = store->LoadViews(false);
  ASSERT_OK(views);
  EXPECT_EQ(views->size(), 3u);
}

TEST(PostgresStoreTest, IntegrityCheckNamesAVersionThatIsNotThisBinarys) {
  PostgresCluster& cluster = SharedPostgresCluster();
  StatusOr<std::string> uri = cluster.NewDatabase();
  ASSERT_OK(uri);
  auto store = OpenOrDie(*uri);
  ASSERT_OK(cluster.Execute(*uri, "UPDATE schema_version SET version = 3"));
  EXPECT_EQ(*store->IntegrityCheck(), "schema version 3, expected " + Latest());
}

}  // namespace
}  // namespace engram::storage
