// The SQLite store's own cases: its file (WAL, the schema version in PRAGMA
// user_version, files that are not engram's, its lock). What both stores do
// alike is in store_contract_test.cc.
#include "storage/sqlite_store.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sqlite3.h>
#include <unistd.h>

#include <fstream>
#include <iterator>

#include "migrations/migrations.h"
#include "tests/testing/status_matchers.h"
#include "tests/testing/temp_dir.h"

namespace engram::storage {
namespace {

using ::engram::testing::StatusIs;
using ::engram::testing::TempDir;
using ::testing::AllOf;
using ::testing::HasSubstr;

TEST(MigrationsTest, NumberedFromOneWithoutGaps) {
  const auto& all = migrations::All();
  ASSERT_FALSE(all.empty());
  for (size_t i = 0; i < all.size(); ++i) {
    EXPECT_EQ(all[i].version, static_cast<int>(i) + 1) << all[i].name;
    EXPECT_FALSE(all[i].sql.empty());
  }
  EXPECT_EQ(LatestSchemaVersion(), all.back().version);
}

TEST(SqliteStoreTest, NewFileGetsEveryMigrationAndWal) {
  TempDir dir;
  const std::string path = dir.File("k.db");
  { ASSERT_OK(OpenSqliteStore(path)); }
  StatusOr<int> version = ReadSchemaVersion(path);
  ASSERT_OK(version);
  EXPECT_EQ(*version, LatestSchemaVersion());
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  sqlite3_stmt* st = nullptr;
  sqlite3_prepare_v2(db, "PRAGMA journal_mode", -1, &st, nullptr);
  ASSERT_EQ(sqlite3_step(st), SQLITE_ROW);
  EXPECT_STREQ(reinterpret_cast<const char*>(sqlite3_column_text(st, 0)),
               "wal");
  sqlite3_finalize(st);
  sqlite3_close(db);
}

TEST(SqliteStoreTest, DatabaseNewerThanBinaryIsRefusedUntouched) {
  TempDir dir;
  const std::string path = dir.File("k.db");
  { ASSERT_OK(OpenSqliteStore(path)); }
  const int newer = LatestSchemaVersion() + 1;
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  const std::string sql = "PRAGMA user_version = " + std::to_string(newer);
  ASSERT_EQ(sqlite3_exec(db, sql.c_str(), nullptr, nullptr, nullptr),
            SQLITE_OK);
  sqlite3_close(db);
  EXPECT_THAT(OpenSqliteStore(path),
              StatusIs(StatusCode::kFailedPrecondition,
                       HasSubstr("schema version " + std::to_string(newer))));
  EXPECT_EQ(*ReadSchemaVersion(path), newer);
}

TEST(SqliteStoreTest, FileThatIsNotADatabaseIsDataLoss) {
  TempDir dir;
  const std::string path = dir.File("junk.db");
  std::ofstream(path) << std::string(4096, 'x');
  EXPECT_THAT(OpenSqliteStore(path), StatusIs(StatusCode::kDataLoss));
}

TEST(SqliteStoreTest, AnotherProgramsDatabaseIsDataLossAndUntouched) {
  TempDir dir;
  const std::string path = dir.File("other.db");
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(db, "CREATE TABLE notes (text TEXT)", nullptr, nullptr,
                         nullptr),
            SQLITE_OK);
  sqlite3_close(db);
  std::ifstream before_in(path, std::ios::binary);
  const std::string before((std::istreambuf_iterator<char>(before_in)),
                           std::istreambuf_iterator<char>());
  EXPECT_THAT(OpenSqliteStore(path),
              StatusIs(StatusCode::kDataLoss,
                       HasSubstr("not an engram knowledge base")));
  std::ifstream after_in(path, std::ios::binary);
  const std::string after((std::istreambuf_iterator<char>(after_in)),
                          std::istreambuf_iterator<char>());
  EXPECT_EQ(after, before);
  EXPECT_EQ(*ReadSchemaVersion(path), 0);
}

// Each engramd keeps its learners in memory: a second store on the file
// would silently disagree with the first, so it is refused, naming who has
// the file and what serves one knowledge base from several engramd.
TEST(SqliteStoreTest, SecondStoreOnTheFileIsRefusedUntilTheFirstCloses) {
  TempDir dir;
  const std::string path = dir.File("k.db");
  StatusOr<std::unique_ptr<KnowledgeStore>> first = OpenSqliteStore(path);
  ASSERT_OK(first);
  ASSERT_OK((*first)->PutSetting("good.bins", "15", "test"));
  EXPECT_THAT(OpenSqliteStore(path),
              StatusIs(StatusCode::kFailedPrecondition,
                       AllOf(HasSubstr(path +
                                       " is in use by another engram process "
                                       "(pid " +
                                       std::to_string(getpid())),
                             HasSubstr("one engramd per SQLite file"),
                             HasSubstr("PostgreSQL (--db postgresql://"))));
  // The lock is a file of its own: SQLite's readers are not held up.
  sqlite3* reader = nullptr;
  ASSERT_EQ(
      sqlite3_open_v2(path.c_str(), &reader, SQLITE_OPEN_READONLY, nullptr),
      SQLITE_OK);
  EXPECT_EQ(sqlite3_exec(reader, "SELECT count(*) FROM settings", nullptr,
                         nullptr, nullptr),
            SQLITE_OK);
  sqlite3_close(reader);
  EXPECT_EQ(*ReadSchemaVersion(path), LatestSchemaVersion());
  first->reset();
  StatusOr<std::unique_ptr<KnowledgeStore>> second = OpenSqliteStore(path);
  ASSERT_OK(second);
  EXPECT_EQ(*(*(*second)->GetSetting("good.bins")), "15");
}

TEST(SqliteStoreTest, InMemoryDatabasesTakeNoLock) {
  StatusOr<std::unique_ptr<KnowledgeStore>> a = OpenSqliteStore(":memory:");
  ASSERT_OK(a);
  StatusOr<std::unique_ptr<KnowledgeStore>> b = OpenSqliteStore(":memory:");
  ASSERT_OK(b);
}

}  // namespace
}  // namespace engram::storage
