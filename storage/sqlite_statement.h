// The SQLite helpers of the SQLite store (storage/sqlite_store.cc): a
// prepared statement, a transaction that rolls back unless committed, and
// the one mapping of SQLite's result codes to a Status. Private to the
// storage/ .cc files; SQLite itself is included by the .cc files only, so
// this header names its handles by forward declaration.
#ifndef ENGRAM_STORAGE_SQLITE_STATEMENT_H_
#define ENGRAM_STORAGE_SQLITE_STATEMENT_H_

#include <cstdint>
#include <string>

#include "common/status.h"

struct sqlite3;
struct sqlite3_stmt;

namespace engram::storage::internal {

/// SQLite's result code `rc` (with `db`'s message when given) as a Status:
/// Unavailable for the machine's condition (busy, locked, full, I/O,
/// read-only, no permission), DataLoss for a corrupt file or not a
/// database, AlreadyExists for a constraint, Internal for anything else.
Status SqliteError(int rc, sqlite3* db, const std::string& what);

class Statement {
 public:
  Statement(sqlite3* db, const char* sql);
  ~Statement();
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  /// The error of preparing or binding, if any.
  Status status(const std::string& what) const;
  /// Binding errors are kept and reported by the next Step.
  void Bind(int i, int64_t v);
  void Bind(int i, double v);
  void Bind(int i, const std::string& v);
  void BindBlob(int i, const std::string& v);
  /// SQLITE_ROW -> true, SQLITE_DONE -> false.
  StatusOr<bool> Step(const std::string& what);
  Status Run(const std::string& what);
  int64_t Int(int col) const;
  double Double(int col) const;
  std::string Text(int col) const;
  std::string Blob(int col) const;

 private:
  void Check(int rc);
  sqlite3* db_;
  sqlite3_stmt* stmt_ = nullptr;
  int rc_;
};

/// Runs `sql` (statements without results).
Status Exec(sqlite3* db, const char* sql, const std::string& what);
/// The first column of the first row of `sql`; Internal if no row.
StatusOr<int64_t> QueryInt(sqlite3* db, const char* sql,
                           const std::string& what);

// Rolls back unless Commit() succeeded, so that every early return of a
// failed step leaves the database as it was.
class Transaction {
 public:
  explicit Transaction(sqlite3* db) : db_(db) {}
  ~Transaction();
  Transaction(const Transaction&) = delete;
  Transaction& operator=(const Transaction&) = delete;
  /// BEGIN IMMEDIATE: takes the write lock now.
  Status Begin();
  /// BEGIN (deferred): a read transaction, whose snapshot of the database
  /// is taken at its first read.
  Status BeginRead();
  Status Commit();

 private:
  sqlite3* db_;
  bool open_ = false;
};

}  // namespace engram::storage::internal

#endif  // ENGRAM_STORAGE_SQLITE_STATEMENT_H_
