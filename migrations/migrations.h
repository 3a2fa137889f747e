// The schema migrations of engram's knowledge base, embedded at build time.
//
// Each file migrations/NNNN_name.sql becomes one entry of All(); numbers
// start at 1 and have no gaps (the build fails otherwise). The SQLite store
// applies the ones a database lacks, in order, each in its own transaction,
// and records the version in `PRAGMA user_version`. The PostgreSQL store has
// its own list, PostgresAll(), from migrations/postgresql/NNNN_name.sql: one
// file for each SQLite file, with the same number and name (the build fails
// otherwise), doing the same in PostgreSQL's types; it applies the missing
// ones together in one transaction and records the version in the table
// schema_version. A migration is never edited once released: a change of
// schema is a new file in both folders. Immutable data: thread-safe.
#ifndef ENGRAM_MIGRATIONS_MIGRATIONS_H_
#define ENGRAM_MIGRATIONS_MIGRATIONS_H_

#include <string_view>
#include <vector>

namespace engram::migrations {

struct Migration {
  /// 1, 2, 3, ...: the schema version the database has after it.
  int version;
  /// The file name, for messages.
  std::string_view name;
  /// The SQL, run as one script.
  std::string_view sql;
};

/// Every migration, by increasing version; All().back().version is the
/// newest schema this binary knows.
const std::vector<Migration>& All();

/// The newest schema version this binary knows.
inline int LatestVersion() { return All().back().version; }

/// The PostgreSQL store's migrations, by increasing version: the same
/// versions and names as All().
const std::vector<Migration>& PostgresAll();

}  // namespace engram::migrations

#endif  // ENGRAM_MIGRATIONS_MIGRATIONS_H_
