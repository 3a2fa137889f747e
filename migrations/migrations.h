// The schema migrations of engram's knowledge base, embedded at build time.
//
// Each file migrations/NNNN_name.sql becomes one entry; numbers start at 1
// and have no gaps (the build fails otherwise). storage/ applies the ones a
// database lacks, in order, each in its own transaction, and records the
// version in `PRAGMA user_version`. A migration is never edited once
// released: a change of schema is a new file. Immutable data: thread-safe.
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

}  // namespace engram::migrations

#endif  // ENGRAM_MIGRATIONS_MIGRATIONS_H_
