#include "storage/open_store.h"

namespace engram::storage {

StatusOr<std::unique_ptr<KnowledgeStore>> OpenStore(
    const std::string& db, const StoreOptions& options) {
  if (IsPostgresUri(db)) return OpenPostgresStore(db, options.postgres);
  return OpenSqliteStore(db, options.sqlite);
}

std::string DisplayedDb(const std::string& db) {
  return IsPostgresUri(db) ? RedactedPostgresUri(db) : db;
}

}  // namespace engram::storage
