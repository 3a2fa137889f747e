#include "storage/sqlite_statement.h"

#include <sqlite3.h>

namespace engram::storage::internal {

// The only place where a SQLite result code becomes a Status.
Status SqliteError(int rc, sqlite3* db, const std::string& what) {
  std::string msg = "sqlite: " + what + ": ";
  msg += db != nullptr ? sqlite3_errmsg(db) : sqlite3_errstr(rc);
  switch (rc & 0xff) {
    // The machine's condition, not the caller's request: the same request
    // may succeed once the disk has room, is writable or is not busy.
    case SQLITE_BUSY:
    case SQLITE_LOCKED:
    case SQLITE_FULL:
    case SQLITE_IOERR:
    case SQLITE_CANTOPEN:
    case SQLITE_READONLY:
    case SQLITE_PERM:
      return UnavailableError(msg);
    case SQLITE_CORRUPT:
    case SQLITE_NOTADB:
      return DataLossError(msg);
    case SQLITE_CONSTRAINT:
      return AlreadyExistsError(msg);
    default:
      return InternalError(msg);
  }
}

Statement::Statement(sqlite3* db, const char* sql) : db_(db) {
  rc_ = sqlite3_prepare_v2(db, sql, -1, &stmt_, nullptr);
}

Statement::~Statement() { sqlite3_finalize(stmt_); }

Status Statement::status(const std::string& what) const {
  return rc_ == SQLITE_OK ? OkStatus() : SqliteError(rc_, db_, what);
}

void Statement::Bind(int i, int64_t v) {
  Check(sqlite3_bind_int64(stmt_, i, v));
}

void Statement::Bind(int i, double v) {
  Check(sqlite3_bind_double(stmt_, i, v));
}

void Statement::Bind(int i, const std::string& v) {
  Check(sqlite3_bind_text(stmt_, i, v.data(), static_cast<int>(v.size()),
                          SQLITE_TRANSIENT));
}

void Statement::BindBlob(int i, const std::string& v) {
  Check(sqlite3_bind_blob(stmt_, i, v.data(), static_cast<int>(v.size()),
                          SQLITE_TRANSIENT));
}

StatusOr<bool> Statement::Step(const std::string& what) {
  if (rc_ != SQLITE_OK) return SqliteError(rc_, db_, what);
  const int rc = sqlite3_step(stmt_);
  if (rc == SQLITE_ROW) return true;
  if (rc == SQLITE_DONE) return false;
  return SqliteError(rc, db_, what);
}

Status Statement::Run(const std::string& what) {
  ASSIGN_OR_RETURN(const bool row, Step(what));
  (void)row;
  return OkStatus();
}

int64_t Statement::Int(int col) const {
  return sqlite3_column_int64(stmt_, col);
}

double Statement::Double(int col) const {
  return sqlite3_column_double(stmt_, col);
}

std::string Statement::Text(int col) const {
  const unsigned char* p = sqlite3_column_text(stmt_, col);
  const int n = sqlite3_column_bytes(stmt_, col);
  return p == nullptr ? std::string()
                      : std::string(reinterpret_cast<const char*>(p),
                                    static_cast<size_t>(n));
}

std::string Statement::Blob(int col) const {
  const void* p = sqlite3_column_blob(stmt_, col);
  const int n = sqlite3_column_bytes(stmt_, col);
  return p == nullptr
             ? std::string()
             : std::string(static_cast<const char*>(p), static_cast<size_t>(n));
}

void Statement::Check(int rc) {
  if (rc != SQLITE_OK && rc_ == SQLITE_OK) rc_ = rc;
}

Status Exec(sqlite3* db, const char* sql, const std::string& what) {
  char* err = nullptr;
  const int rc = sqlite3_exec(db, sql, nullptr, nullptr, &err);
  if (rc == SQLITE_OK) return OkStatus();
  std::string msg = "sqlite: " + what + ": " + (err ? err : sqlite3_errstr(rc));
  sqlite3_free(err);
  Status s = SqliteError(rc, nullptr, what);
  return Status(s.code(), msg);
}

StatusOr<int64_t> QueryInt(sqlite3* db, const char* sql,
                           const std::string& what) {
  Statement st(db, sql);
  ASSIGN_OR_RETURN(const bool row, st.Step(what));
  if (!row) return InternalError("sqlite: " + what + ": no row");
  return st.Int(0);
}

Transaction::~Transaction() {
  if (open_) sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
}

Status Transaction::Begin() {
  RETURN_IF_ERROR(Exec(db_, "BEGIN IMMEDIATE", "begin"));
  open_ = true;
  return OkStatus();
}

Status Transaction::BeginRead() {
  RETURN_IF_ERROR(Exec(db_, "BEGIN", "begin read"));
  open_ = true;
  return OkStatus();
}

Status Transaction::Commit() {
  RETURN_IF_ERROR(Exec(db_, "COMMIT", "commit"));
  open_ = false;
  return OkStatus();
}

}  // namespace engram::storage::internal
