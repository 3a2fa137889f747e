// The PostgreSQL implementation of KnowledgeStore, so that several engramd
// replicas can share one database: the tables of migrations/postgresql/,
// reached through libpq with a connection URI.
//
// Opening applies the embedded migrations the database lacks, all in one
// transaction under a transaction-level advisory lock, so that processes
// opening one new database at once migrate it once; a database whose schema
// is newer than this binary is refused. Every change is one transaction
// with its audit row, committed with synchronous_commit on (set on the
// connection, whatever the server's default), so an acknowledged change
// survives the server's crash. Clouds and descriptors are stored as bytea,
// the same bytes as in SQLite (storage/cloud_blob.h). libpq stays inside
// postgres_store.cc and its helpers, postgres_connection.cc.
//
// Thread-safe: one connection, calls serialised by an internal mutex;
// LoadContents (an export) reads through a connection of its own, in one
// REPEATABLE READ read-only transaction, so that the writes go on.
//
// IntegrityCheck answers "ok" when the schema version is this binary's, every
// table of the schema reads whole in one snapshot (PostgreSQL checks each
// page as it reads it, and its checksum when the cluster has them; a damaged
// page is DataLoss) and tokens_generation has its one row; otherwise it
// names what differs. PostgreSQL has no integrity_check of its own to run.
//
// A lost connection (the server restarted, the network cut) is tried again
// once, with PQreset, by the next call, before it answers Unavailable; a
// call whose connection is lost before its COMMIT was sent reconnects once
// and runs again, so a server restart between two calls is not seen. A
// change whose COMMIT got no answer is Unavailable ("may or may not be
// stored") and is not run again.
#ifndef ENGRAM_STORAGE_POSTGRES_STORE_H_
#define ENGRAM_STORAGE_POSTGRES_STORE_H_

#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "common/status.h"
#include "storage/knowledge_store.h"

namespace engram::storage {

struct PostgresStoreOptions {
  /// How long connecting may take when the URI sets no connect_timeout.
  int connect_timeout_s = 10;
  /// How long a statement waits for a lock another session holds (the
  /// migration's advisory lock included) before Unavailable.
  int lock_timeout_ms = 5000;
  /// As SqliteStoreOptions::clock: the time stamp for new rows.
  std::function<std::string()> clock;
  /// As SqliteStoreOptions::on_cloud_decode; during LoadContents no lock
  /// of the store's is held.
  std::function<void(const char* table, int64_t id)> on_cloud_decode;
};

/// Whether `db` is a PostgreSQL connection URI: it starts with
/// "postgresql://" or "postgres://".
bool IsPostgresUri(const std::string& db);

/// `uri` with its password (of the user part, or a password= parameter)
/// replaced by "***": what logs and answers may show.
std::string RedactedPostgresUri(const std::string& uri);

/// Connects to the database `uri` names (libpq's URI syntax, for example
/// postgresql://engram@db.example:5432/engram or, on a Unix socket,
/// postgresql:///engram?host=/var/run/postgresql) and migrates it. The
/// database must exist; its schema (the first of the search path, usually
/// public) must be empty or engram's. Errors: InvalidArgument for a
/// malformed URI; Unavailable when the server cannot be reached, refuses
/// the connection or the connection is lost (the message has libpq's, never
/// the password); FailedPrecondition if the schema is newer than this
/// binary (the message gives both versions; the database is untouched);
/// DataLoss if the schema holds another program's tables (no engram schema
/// version; untouched). Every store method reports PostgreSQL's errors the
/// same way; DataLoss also for stored bytes that do not decode.
StatusOr<std::unique_ptr<KnowledgeStore>> OpenPostgresStore(
    const std::string& uri, const PostgresStoreOptions& options = {});

}  // namespace engram::storage

#endif  // ENGRAM_STORAGE_POSTGRES_STORE_H_
