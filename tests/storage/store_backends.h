// The two knowledge stores as one test parameter, so that the contract of
// storage/knowledge_store.h is checked against both by the same cases: each
// test gets a database of its own (a SQLite file in a temporary directory,
// or a new database of the shared PostgreSQL cluster) and opens stores on
// it through storage::OpenStore, as engramd does.
#ifndef ENGRAM_TESTS_STORAGE_STORE_BACKENDS_H_
#define ENGRAM_TESTS_STORAGE_STORE_BACKENDS_H_

#include <gtest/gtest.h>
#include <sqlite3.h>

#include <functional>
#include <memory>
#include <ostream>
#include <string>

#include "common/check.h"
#include "storage/open_store.h"
#include "tests/testing/postgres_cluster.h"
#include "tests/testing/status_matchers.h"
#include "tests/testing/temp_dir.h"

namespace engram::storage {

enum class Backend { kSqlite, kPostgres };

inline std::string BackendName(const ::testing::TestParamInfo<Backend>& info) {
  return info.param == Backend::kSqlite ? "SQLite" : "PostgreSQL";
}

/// How gtest (and so ctest's test names) print the parameter.
inline void PrintTo(Backend backend, std::ostream* os) {
  *os << (backend == Backend::kSqlite ? "SQLite" : "PostgreSQL");
}

/// What a test sets of a store's options, the same for both.
struct StoreHooks {
  std::function<std::string()> clock = [] {
    return std::string("2019-05-20T12:00:00.000Z");
  };
  std::function<void(const char* table, int64_t id)> on_cloud_decode;
};

class StoreTest : public ::testing::TestWithParam<Backend> {
 protected:
  void SetUp() override {
    if (GetParam() == Backend::kSqlite) {
      db_ = dir_.File("k.db");
      return;
    }
    StatusOr<std::string> uri =
        ::engram::testing::SharedPostgresCluster().NewDatabase();
    ASSERT_OK(uri);
    db_ = *uri;
  }

  StatusOr<std::unique_ptr<KnowledgeStore>> TryOpen(
      const StoreHooks& hooks = {}) const {
    StoreOptions options;
    // NORMAL in WAL mode is durable against a crash of the process, all a
    // test needs; FULL's fsyncs only slow the suite.
    options.sqlite.synchronous = Synchronous::kNormal;
    options.sqlite.clock = hooks.clock;
    options.sqlite.on_cloud_decode = hooks.on_cloud_decode;
    options.postgres.clock = hooks.clock;
    options.postgres.on_cloud_decode = hooks.on_cloud_decode;
    return OpenStore(db_, options);
  }

  /// A store on this test's database; each call opens another one.
  std::unique_ptr<KnowledgeStore> Open(const StoreHooks& hooks = {}) const {
    StatusOr<std::unique_ptr<KnowledgeStore>> store = TryOpen(hooks);
    KS_CHECK(store.ok()) << store.status().ToString();
    return *std::move(store);
  }

  /// Runs `sql` on the database outside the stores: SQL that both dialects
  /// read alike.
  void ExecuteSql(const std::string& sql) const {
    if (GetParam() == Backend::kPostgres) {
      ASSERT_OK(::engram::testing::SharedPostgresCluster().Execute(db_, sql));
      return;
    }
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open(db_.c_str(), &db), SQLITE_OK);
    const int rc = sqlite3_exec(db, sql.c_str(), nullptr, nullptr, nullptr);
    sqlite3_close(db);
    ASSERT_EQ(rc, SQLITE_OK) << sql;
  }

  ::engram::testing::TempDir dir_;
  /// The SQLite path or the PostgreSQL URI.
  std::string db_;
};

}  // namespace engram::storage

#endif  // ENGRAM_TESTS_STORAGE_STORE_BACKENDS_H_
