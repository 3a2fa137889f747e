// Opening the knowledge store a --db value names, for engramd and the
// engram CLI alike: a PostgreSQL connection URI (postgresql:// or
// postgres://) opens the PostgreSQL store, anything else is the path of a
// SQLite database (":memory:" for a private in-memory one).
#ifndef ENGRAM_STORAGE_OPEN_STORE_H_
#define ENGRAM_STORAGE_OPEN_STORE_H_

#include <memory>
#include <string>

#include "common/status.h"
#include "storage/knowledge_store.h"
#include "storage/postgres_store.h"
#include "storage/sqlite_store.h"

namespace engram::storage {

/// The options of each store; only those of the store `db` names count.
struct StoreOptions {
  SqliteStoreOptions sqlite;
  PostgresStoreOptions postgres;
};

/// OpenPostgresStore(db) when IsPostgresUri(db), else OpenSqliteStore(db),
/// with their errors.
StatusOr<std::unique_ptr<KnowledgeStore>> OpenStore(
    const std::string& db, const StoreOptions& options = {});

/// `db` as logs and answers may show it: a URI without its password, a
/// path as it is.
std::string DisplayedDb(const std::string& db);

}  // namespace engram::storage

#endif  // ENGRAM_STORAGE_OPEN_STORE_H_
