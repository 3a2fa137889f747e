// The SQLite implementation of KnowledgeStore: one database file in WAL mode.
//
// Opening applies the embedded migrations (migrations/) that the file lacks,
// each in its own transaction; a file whose schema is newer than this binary
// is refused. Commits use synchronous=FULL by default, so an acknowledged
// change survives SIGKILL and power loss (as far as the disk keeps fsync's
// promise). SQLite itself stays inside sqlite_store.cc and its helpers,
// sqlite_statement.cc.
//
// One process per file: the store holds an exclusive lock on PATH.lock (a
// file of its own beside the database, storage/lock_file.h) for as long as
// it is open, because each engramd keeps its learners in memory and two on
// one file would silently disagree; several engramd share a PostgreSQL
// database instead. The lock is not SQLite's: sqlite3 and backups still
// read the file while the store has it.
//
// Thread-safe: one connection, calls serialised by an internal mutex. WAL
// lets other processes (sqlite3, backups) read while engramd writes, and
// LoadContents (an export) reads through a connection of its own, in one
// read transaction, so that the writes it would otherwise hold up go on.
#ifndef ENGRAM_STORAGE_SQLITE_STORE_H_
#define ENGRAM_STORAGE_SQLITE_STORE_H_

#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "common/status.h"
#include "storage/knowledge_store.h"

namespace engram::storage {

enum class Synchronous { kFull, kNormal, kOff };

/// Parses "full", "normal" or "off".
StatusOr<Synchronous> ParseSynchronous(const std::string& text);

struct SqliteStoreOptions {
  /// FULL: every commit is fsynced before it returns (the default; what makes
  /// a 2xx durable). NORMAL in WAL mode may lose the last commits on power
  /// loss, never on a process crash. OFF is for throwaway databases.
  Synchronous synchronous = Synchronous::kFull;
  /// How long a write waits for another process holding the lock.
  int busy_timeout_ms = 5000;
  /// The time stamp for new rows; defaults to the UTC wall clock as
  /// "2019-05-20T12:34:56.789Z". Tests pass a fixed clock.
  std::function<std::string()> clock;
  /// When set, called with the table ("views", "affordance_instances" or
  /// "grasp_templates") and row id of each stored cloud just before the
  /// store decodes it, on the calling thread, with no lock of the store's
  /// held during LoadContents of a file database: tests count the clouds a
  /// call decodes, or act while a long read is under way.
  std::function<void(const char* table, int64_t id)> on_cloud_decode;
};

/// Opens (creating if needed) the database at `path` (":memory:" for a
/// private in-memory one, which takes no lock) and migrates it, holding
/// the lock SqliteLockPath(path) until the store is destroyed. Errors:
/// FailedPrecondition if another store has the file open, in this process
/// or another (the message names the path, the holder's pid and PostgreSQL
/// for several engramd on one knowledge base; nothing is opened), or if the
/// schema is newer than this binary (the message gives both versions),
/// Unavailable if the file is locked, cannot be opened or written (read-only,
/// no permission, disk full, I/O error: the machine's condition), DataLoss
/// if it is not a database or is another program's (tables but no engram
/// schema version; untouched), Internal for anything else SQLite reports
/// (the message has SQLite's). Every store method reports SQLite's errors
/// the same way.
StatusOr<std::unique_ptr<KnowledgeStore>> OpenSqliteStore(
    const std::string& path, const SqliteStoreOptions& options = {});

/// The lock file of the database at `path`: `path` + ".lock".
std::string SqliteLockPath(const std::string& path);

/// The newest schema version this binary knows.
int LatestSchemaVersion();

/// The schema version of the database at `path` without migrating it
/// (0 for a new or empty file). NotFound if there is no file.
StatusOr<int> ReadSchemaVersion(const std::string& path);

}  // namespace engram::storage

#endif  // ENGRAM_STORAGE_SQLITE_STORE_H_
