// The libpq helpers of the PostgreSQL store (storage/postgres_store.cc): a
// connection URI parsed into libpq's keywords, a connection with its
// session set up, parameterised queries in binary format and their results,
// a transaction that rolls back unless committed, and the one mapping of
// PostgreSQL's errors to a Status. Private to the storage/ .cc files; libpq
// itself is included by the .cc files only, so this header names its
// handles by forward declaration.
#ifndef ENGRAM_STORAGE_POSTGRES_CONNECTION_H_
#define ENGRAM_STORAGE_POSTGRES_CONNECTION_H_

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "common/status.h"

struct pg_conn;
struct pg_result;

namespace engram::storage::internal {

/// What a connection is opened with: libpq's keywords and values, taken
/// from a URI and completed with engram's defaults.
struct PgConnectInfo {
  std::vector<std::string> keywords;
  std::vector<std::string> values;
  /// The URI with its password replaced by "***", for messages.
  std::string redacted;
  /// The password as written in the URI and as decoded, never to appear in
  /// a message.
  std::vector<std::string> secrets;
  /// SET lock_timeout of each session, in milliseconds.
  int lock_timeout_ms = 5000;
};

/// Parses a postgresql:// or postgres:// URI (libpq's syntax). Defaults
/// that the URI does not set: connect_timeout `connect_timeout_s`, TCP
/// keepalives (a peer gone is noticed within about 25 s), application name
/// "engram"; client_encoding is always UTF8. InvalidArgument for another
/// scheme, a URI libpq cannot parse or a port that is not a number in
/// 1..65535; the message never holds the password.
StatusOr<PgConnectInfo> ParsePostgresUri(const std::string& uri,
                                         int connect_timeout_s,
                                         int lock_timeout_ms);

/// `uri` with the password of its user part and of a password= parameter
/// replaced by "***".
std::string RedactPostgresUri(const std::string& uri);

/// The parameters of one query, all sent in binary format with their types.
class PgParams {
 public:
  PgParams& Int(int64_t v);
  PgParams& Double(double v);
  PgParams& Bool(bool v);
  PgParams& Text(std::string v);
  /// bytea.
  PgParams& Bytes(std::string v);
  /// A NULL of type text.
  PgParams& NullText();

  size_t size() const { return values_.size(); }
  const std::vector<unsigned>& types() const { return types_; }
  const std::vector<std::string>& values() const { return values_; }
  const std::vector<bool>& nulls() const { return nulls_; }

 private:
  PgParams& Add(unsigned type, std::string bytes);
  std::vector<unsigned> types_;
  std::vector<std::string> values_;
  std::vector<bool> nulls_;
};

/// One row of a result in binary format. Int reads int2, int4, int8 and
/// boolean columns (0 or 1), Double float8, Text and Blob text and bytea;
/// another type is a bug of the query (KS_CHECK). NULL reads as 0 or "".
class PgRow {
 public:
  PgRow(const pg_result* result, int row) : result_(result), row_(row) {}
  int64_t Int(int col) const;
  double Double(int col) const;
  std::string Text(int col) const;
  std::string Blob(int col) const { return Text(col); }

 private:
  const pg_result* result_;
  int row_;
};

class PgResult {
 public:
  explicit PgResult(pg_result* result);
  int rows() const;
  PgRow row(int i) const { return PgRow(result_.get(), i); }
  /// The rows an INSERT, UPDATE or DELETE touched.
  int64_t affected() const;

 private:
  std::unique_ptr<pg_result, void (*)(pg_result*)> result_;
};

class PgConnection {
 public:
  /// Connects and sets the session up: synchronous_commit on (a commit
  /// returns once its WAL is flushed), the lock timeout, notices dropped.
  /// Unavailable with libpq's message when the server cannot be reached or
  /// refuses the connection.
  static StatusOr<std::unique_ptr<PgConnection>> Connect(
      const PgConnectInfo& info);
  ~PgConnection();
  PgConnection(const PgConnection&) = delete;
  PgConnection& operator=(const PgConnection&) = delete;

  /// Runs one statement with `params` ($1, $2, ...), rows in binary format.
  StatusOr<PgResult> Exec(const std::string& sql, const PgParams& params,
                          const std::string& what);
  StatusOr<PgResult> Exec(const std::string& sql, const std::string& what) {
    return Exec(sql, PgParams(), what);
  }
  /// Runs `sql`, one or more statements without parameters or results.
  Status ExecScript(const std::string& sql, const std::string& what);

  /// Waits up to `timeout_ms` for a notification of a channel this
  /// session LISTENs to, and consumes every one that arrived: true when
  /// there was one, false at the timeout. Unavailable (and lost()) when
  /// the connection is lost. @pre no statement is running.
  StatusOr<bool> WaitForNotification(int timeout_ms);

  /// Whether the connection to the server is lost.
  bool lost() const;
  /// PQreset (one attempt) and the session set up again. Unavailable when
  /// the server still cannot be reached.
  Status Reconnect();
  /// Whether a COMMIT was sent since ClearCommitInDoubt and its answer lost
  /// with the connection: that change may or may not be stored.
  bool commit_in_doubt() const { return commit_in_doubt_; }
  void ClearCommitInDoubt() { commit_in_doubt_ = false; }
  void MarkCommitInDoubt() { commit_in_doubt_ = true; }

 private:
  PgConnection(pg_conn* conn, const PgConnectInfo& info)
      : conn_(conn), info_(info) {}
  Status SetUpSession();
  // The failure of a statement (`result` may be null) as a Status; marks
  // the connection broken when it was lost.
  Status Error(const pg_result* result, const std::string& what);

  pg_conn* conn_;
  const PgConnectInfo info_;
  // A failure showed that the server went away, whatever PQstatus says.
  bool broken_ = false;
  bool commit_in_doubt_ = false;
};

/// Rolls back unless Commit() succeeded, so that every early return of a
/// failed step leaves the database as it was.
class PgTransaction {
 public:
  enum class Kind {
    /// READ COMMITTED, for a change.
    kWrite,
    /// REPEATABLE READ READ ONLY: every statement sees the database as of
    /// the first one.
    kSnapshot,
  };
  explicit PgTransaction(PgConnection* conn) : conn_(conn) {}
  ~PgTransaction();
  PgTransaction(const PgTransaction&) = delete;
  PgTransaction& operator=(const PgTransaction&) = delete;
  Status Begin(Kind kind);
  /// A write's COMMIT whose answer is lost marks the connection's commit
  /// in doubt.
  Status Commit();

 private:
  PgConnection* conn_;
  bool open_ = false;
  Kind kind_ = Kind::kWrite;
};

}  // namespace engram::storage::internal

#endif  // ENGRAM_STORAGE_POSTGRES_CONNECTION_H_
