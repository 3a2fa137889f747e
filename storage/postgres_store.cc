#include "storage/postgres_store.h"

#include <atomic>
#include <chrono>
#include <limits>
#include <memory>
#include <mutex>
#include <thread>
#include <utility>
#include <vector>

#include "common/clock.h"
#include "migrations/migrations.h"
#include "storage/cloud_blob.h"
#include "storage/postgres_connection.h"
#include "storage/store_common.h"

namespace engram::storage {
namespace {

using internal::AuditRow;
using internal::DecodeHook;
using internal::PgConnectInfo;
using internal::PgConnection;
using internal::PgParams;
using internal::PgResult;
using internal::PgTransaction;
using internal::Who;
using Kind = internal::PgTransaction::Kind;

// The channel every change notifies at commit.
constexpr const char* kChannel = "engram_changes";

// The key of the advisory lock the migration holds: "engram\0\1".
constexpr int64_t kMigrationLock = 0x656e6772616d0001;

std::string Select(const char* columns, const char* rest) {
  return std::string("SELECT ") + columns + " " + rest;
}

// The views of a query of kViewColumns.
std::string SelectViews(const char* rest) {
  return Select(internal::kViewColumns,
                "FROM views v JOIN categories c ON c.id = v.category_id ") +
         rest;
}

// Every row of `sql` as a record, made by `from_row` (one of the *FromRow
// of store_common.h).
template <typename Record, typename FromRow>
StatusOr<std::vector<Record>> Query(PgConnection& conn, const std::string& sql,
                                    const PgParams& params,
                                    const std::string& what, FromRow from_row) {
  ASSIGN_OR_RETURN(const PgResult result, conn.Exec(sql, params, what));
  std::vector<Record> out;
  out.reserve(static_cast<size_t>(result.rows()));
  for (int i = 0; i < result.rows(); ++i) {
    ASSIGN_OR_RETURN(Record r, from_row(result.row(i)));
    out.push_back(std::move(r));
  }
  return out;
}

StatusOr<std::vector<ViewRecord>> ReadViews(PgConnection& conn,
                                            const std::string& sql,
                                            const PgParams& params,
                                            bool with_clouds,
                                            const DecodeHook& hook) {
  return Query<ViewRecord>(
      conn, sql, params, "load views", [&](const internal::PgRow& row) {
        return internal::ViewFromRow(row, with_clouds, hook);
      });
}

// The instances `rest` (WHERE, ORDER BY; with `params`) selects.
StatusOr<std::vector<AffordanceRecord>> ReadAffordances(
    PgConnection& conn, bool with_clouds, const DecodeHook& hook,
    const std::string& rest = "ORDER BY id", const PgParams& params = {}) {
  return Query<AffordanceRecord>(
      conn,
      Select(internal::kAffordanceColumns,
             ("FROM affordance_instances " + rest).c_str()),
      params, "load affordance instances", [&](const internal::PgRow& row) {
        return internal::AffordanceFromRow(row, with_clouds, hook);
      });
}

// As ReadAffordances.
StatusOr<std::vector<GraspRecord>> ReadGrasps(
    PgConnection& conn, bool with_clouds, const DecodeHook& hook,
    const std::string& rest = "ORDER BY id", const PgParams& params = {}) {
  return Query<GraspRecord>(
      conn,
      Select(internal::kGraspColumns, ("FROM grasp_templates " + rest).c_str()),
      params, "load grasp templates", [&](const internal::PgRow& row) {
        return internal::GraspFromRow(row, with_clouds, hook);
      });
}

StatusOr<std::vector<AuditEntry>> ReadAudit(PgConnection& conn,
                                            const char* rest,
                                            const PgParams& params) {
  return Query<AuditEntry>(
      conn, Select(internal::kAuditColumns, rest), params, "load audit",
      [](const internal::PgRow& row) -> StatusOr<AuditEntry> {
        return internal::AuditFromRow(row);
      });
}

// The first column of the only row of `sql`; DataLoss if there is no row.
StatusOr<int64_t> QueryInt(PgConnection& conn, const std::string& sql,
                           const PgParams& params, const std::string& what) {
  ASSIGN_OR_RETURN(const PgResult result, conn.Exec(sql, params, what));
  if (result.rows() != 1) {
    return DataLossError("postgresql: " + what + ": no row");
  }
  return result.row(0).Int(0);
}

// The schema version (0 for an empty schema), inside the migration's
// transaction. DataLoss for another program's tables.
StatusOr<int64_t> SchemaVersion(PgConnection& conn) {
  ASSIGN_OR_RETURN(
      const int64_t has_table,
      QueryInt(conn, "SELECT to_regclass('schema_version') IS NOT NULL", {},
               "read schema version"));
  if (has_table == 0) {
    ASSIGN_OR_RETURN(const int64_t tables,
                     QueryInt(conn,
                              "SELECT count(*) FROM pg_catalog.pg_tables "
                              "WHERE schemaname = current_schema()",
                              {}, "read schema"));
    if (tables > 0) {
      return DataLossError(
          "a PostgreSQL database, but not an engram knowledge base (its "
          "schema has tables and no engram schema_version)");
    }
    return 0;
  }
  return QueryInt(conn, "SELECT version FROM schema_version WHERE id = 1", {},
                  "read schema version");
}

StatusOr<int64_t> LastChangeOf(PgConnection& conn) {
  return QueryInt(conn, "SELECT coalesce(max(id), 0) FROM change_log", {},
                  "read the last change");
}

// Applies the migrations the database lacks, together in one transaction
// under an advisory lock: a second process opening the database at the
// same time waits, then finds it migrated.
Status Migrate(PgConnection& conn) {
  PgTransaction tx(&conn);
  RETURN_IF_ERROR(tx.Begin(Kind::kWrite));
  RETURN_IF_ERROR(conn.Exec("SELECT pg_advisory_xact_lock($1)",
                            PgParams().Int(kMigrationLock),
                            "lock the schema for migration")
                      .status());
  ASSIGN_OR_RETURN(const int64_t version, SchemaVersion(conn));
  const std::vector<migrations::Migration>& all = migrations::PostgresAll();
  const int latest = all.back().version;
  if (version > latest) {
    return FailedPreconditionError(
        "the database has schema version " + std::to_string(version) +
        ", newer than this engramd's " + std::to_string(latest) +
        "; run a newer engramd (the database is left untouched)");
  }
  if (version == latest) return tx.Commit();
  for (const migrations::Migration& m : all) {
    if (m.version <= version) continue;
    RETURN_IF_ERROR(conn.ExecScript(std::string(m.sql),
                                    "migration " + std::string(m.name)));
  }
  RETURN_IF_ERROR(conn.Exec("UPDATE schema_version SET version = $1 "
                            "WHERE id = 1",
                            PgParams().Int(latest), "set schema version")
                      .status());
  return tx.Commit();
}

class PostgresStore final : public KnowledgeStore {
 public:
  PostgresStore(std::unique_ptr<PgConnection> conn, PgConnectInfo info,
                PostgresStoreOptions options)
      : conn_(std::move(conn)),
        info_(std::move(info)),
        options_(std::move(options)) {
    if (!options_.clock) options_.clock = UtcNowIso8601;
  }

  StatusOr<AddViewResult> AddView(const NewView& view,
                                  const std::string& actor) override {
    return Write([&]() -> StatusOr<AddViewResult> {
      ASSIGN_OR_RETURN(const AddViewResult result, InsertView(view, actor));
      RETURN_IF_ERROR(Audit(actor, internal::TeachViewAudit(view, result)));
      return result;
    });
  }

  StatusOr<size_t> DeleteCategory(const std::string& name,
                                  const std::string& actor) override {
    return Write([&]() -> StatusOr<size_t> {
      // FOR UPDATE: a view another process adds to it waits, then fails.
      ASSIGN_OR_RETURN(
          const PgResult found,
          conn_->Exec("SELECT id FROM categories WHERE name = $1 FOR UPDATE",
                      PgParams().Text(name), "find category"));
      if (found.rows() == 0) return internal::NoSuchCategory(name);
      const int64_t id = found.row(0).Int(0);
      ASSIGN_OR_RETURN(const int64_t views,
                       QueryInt(*conn_,
                                "SELECT count(*) FROM views "
                                "WHERE category_id = $1",
                                PgParams().Int(id), "count views"));
      RETURN_IF_ERROR(conn_
                          ->Exec("DELETE FROM categories WHERE id = $1",
                                 PgParams().Int(id), "delete category")
                          .status());
      RETURN_IF_ERROR(Change(ChangeKind::kDeleteCategory, 0, name));
      RETURN_IF_ERROR(Audit(actor, internal::DeleteCategoryAudit(
                                       name, static_cast<size_t>(views))));
      return static_cast<size_t>(views);
    });
  }

  StatusOr<int64_t> AddAffordanceInstance(const NewAffordanceInstance& instance,
                                          const std::string& actor) override {
    return Write([&]() -> StatusOr<int64_t> {
      ASSIGN_OR_RETURN(const int64_t id, InsertAffordance(instance, actor));
      RETURN_IF_ERROR(
          Audit(actor, internal::TeachAffordanceAudit(instance, id)));
      return id;
    });
  }

  StatusOr<int64_t> AddGraspTemplate(const NewGraspTemplate& grasp,
                                     const std::string& actor) override {
    return Write([&]() -> StatusOr<int64_t> {
      ASSIGN_OR_RETURN(const int64_t id, InsertGrasp(grasp, actor));
      RETURN_IF_ERROR(Audit(actor, internal::TeachGraspAudit(grasp, id)));
      return id;
    });
  }

  StatusOr<ImportIds> Import(const ImportBatch& batch,
                             const std::string& actor) override {
    return Write([&]() -> StatusOr<ImportIds> {
      size_t new_categories = 0;
      ASSIGN_OR_RETURN(
          ImportIds ids,
          internal::InsertBatch(
              batch,
              {[&](const NewView& v) { return InsertView(v, actor); },
               [&](const NewAffordanceInstance& a) {
                 return InsertAffordance(a, actor);
               },
               [&](const NewGraspTemplate& g) {
                 return InsertGrasp(g, actor);
               }},
              &new_categories));
      RETURN_IF_ERROR(
          Audit(actor, internal::ImportAudit(batch, new_categories)));
      return ids;
    });
  }

  StatusOr<std::vector<ViewRecord>> LoadViews(
      bool with_clouds,
      const std::optional<std::string>& category) const override {
    return Read([&]() {
      PgParams params;
      if (category) {
        params.Text(*category);
      } else {
        params.NullText();
      }
      return ReadViews(*conn_,
                       SelectViews("WHERE $1::text IS NULL OR c.name = $1 "
                                   "ORDER BY v.id"),
                       params, with_clouds, options_.on_cloud_decode);
    });
  }

  StatusOr<NewestViews> LoadNewestViews(const std::string& category,
                                        size_t limit) const override {
    return Read([&]() -> StatusOr<NewestViews> {
      // One snapshot: the count and the page agree.
      PgTransaction tx(conn_.get());
      RETURN_IF_ERROR(tx.Begin(Kind::kSnapshot));
      NewestViews page;
      ASSIGN_OR_RETURN(const int64_t total,
                       QueryInt(*conn_,
                                "SELECT count(*) FROM views v JOIN categories "
                                "c ON c.id = v.category_id WHERE c.name = $1",
                                PgParams().Text(category), "count views"));
      page.total = static_cast<size_t>(total);
      // The newest first by the primary key, reading only `limit` rows.
      ASSIGN_OR_RETURN(
          page.views,
          ReadViews(*conn_,
                    SelectViews("WHERE c.name = $1 ORDER BY v.id DESC "
                                "LIMIT $2"),
                    PgParams().Text(category).Int(static_cast<int64_t>(limit)),
                    /*with_clouds=*/true, options_.on_cloud_decode));
      RETURN_IF_ERROR(tx.Commit());
      return page;
    });
  }

  StatusOr<std::vector<AffordanceRecord>> LoadAffordanceInstances(
      bool with_clouds) const override {
    return Read([&]() {
      return ReadAffordances(*conn_, with_clouds, options_.on_cloud_decode);
    });
  }

  StatusOr<std::vector<GraspRecord>> LoadGraspTemplates(
      bool with_clouds) const override {
    return Read([&]() {
      return ReadGrasps(*conn_, with_clouds, options_.on_cloud_decode);
    });
  }

  StatusOr<KnowledgeContents> LoadContents(
      const ContentsOptions& options) const override {
    // A connection of its own, so that mu_ is not held while the contents
    // are read and decoded, and one REPEATABLE READ transaction on it: every
    // table as of its first query, whatever commits meanwhile.
    ASSIGN_OR_RETURN(std::unique_ptr<PgConnection> reader,
                     PgConnection::Connect(info_));
    PgTransaction tx(reader.get());
    RETURN_IF_ERROR(tx.Begin(Kind::kSnapshot));
    const DecodeHook& hook = options_.on_cloud_decode;
    KnowledgeContents out;
    ASSIGN_OR_RETURN(out.views, ReadViews(*reader, SelectViews("ORDER BY v.id"),
                                          {}, options.view_clouds, hook));
    ASSIGN_OR_RETURN(out.affordance_instances,
                     ReadAffordances(*reader, options.affordance_clouds, hook));
    ASSIGN_OR_RETURN(out.grasp_templates,
                     ReadGrasps(*reader, options.grasp_clouds, hook));
    ASSIGN_OR_RETURN(out.last_change, LastChangeOf(*reader));
    RETURN_IF_ERROR(tx.Commit());
    return out;
  }

  StatusOr<ChangeBatch> LoadChanges(int64_t after_id,
                                    size_t limit) const override {
    return Read([&]() -> StatusOr<ChangeBatch> {
      PgTransaction tx(conn_.get());
      RETURN_IF_ERROR(tx.Begin(Kind::kSnapshot));
      ChangeBatch batch;
      ASSIGN_OR_RETURN(
          batch.changes,
          Query<ChangeRecord>(
              *conn_,
              Select(internal::kChangeColumns,
                     "FROM change_log WHERE id > $1 ORDER BY id LIMIT $2"),
              PgParams().Int(after_id).Int(static_cast<int64_t>(limit)),
              "load changes", [](const internal::PgRow& row) {
                return internal::ChangeFromRow(row);
              }));
      if (batch.changes.empty()) return batch;
      const PgParams range =
          PgParams().Int(after_id).Int(batch.changes.back().id);
      const DecodeHook& hook = options_.on_cloud_decode;
      // Only the tables the changes added rows to: a teach reads one.
      if (internal::Has(batch, ChangeKind::kView)) {
        ASSIGN_OR_RETURN(
            batch.views,
            ReadViews(*conn_,
                      SelectViews(internal::AddedByChanges(
                                      "v.id", ChangeKind::kView, "$1", "$2")
                                      .c_str()),
                      range, /*with_clouds=*/false, hook));
      }
      if (internal::Has(batch, ChangeKind::kAffordanceInstance)) {
        ASSIGN_OR_RETURN(
            batch.affordance_instances,
            ReadAffordances(
                *conn_, /*with_clouds=*/false, hook,
                internal::AddedByChanges("id", ChangeKind::kAffordanceInstance,
                                         "$1", "$2"),
                range));
      }
      if (internal::Has(batch, ChangeKind::kGraspTemplate)) {
        ASSIGN_OR_RETURN(
            batch.grasp_templates,
            ReadGrasps(*conn_, /*with_clouds=*/true, hook,
                       internal::AddedByChanges(
                           "id", ChangeKind::kGraspTemplate, "$1", "$2"),
                       range));
      }
      RETURN_IF_ERROR(tx.Commit());
      return batch;
    });
  }

  StatusOr<int64_t> LastChange() const override {
    return Read([&]() { return LastChangeOf(*conn_); });
  }

  int64_t LastCommittedChange() const override {
    return committed_change_.load();
  }

  Status WaitForChanges(int timeout_ms) override {
    const auto deadline = std::chrono::steady_clock::now() +
                          std::chrono::milliseconds(timeout_ms);
    if (listener_ == nullptr || listener_->lost()) {
      listener_.reset();
      StatusOr<std::unique_ptr<PgConnection>> conn =
          PgConnection::Connect(info_);
      Status listening =
          conn.ok() ? (*conn)->ExecScript("LISTEN " + std::string(kChannel),
                                          "listen for changes")
                    : conn.status();
      if (!listening.ok()) {
        std::this_thread::sleep_until(deadline);
        return listening;
      }
      listener_ = *std::move(conn);
      // Changes committed while no one listened: the caller reads them now.
      return OkStatus();
    }
    StatusOr<bool> notified = listener_->WaitForNotification(timeout_ms);
    if (!notified.ok()) {
      listener_.reset();
      std::this_thread::sleep_until(deadline);
      return notified.status();
    }
    return OkStatus();
  }

  Status PutToken(const TokenRecord& token, const std::string& actor) override {
    return Write([&]() -> Status {
      ASSIGN_OR_RETURN(const PgResult revoked,
                       conn_->Exec("SELECT name FROM revoked_tokens "
                                   "WHERE token_sha256 = $1",
                                   PgParams().Text(token.token_sha256),
                                   "check revoked tokens"));
      if (revoked.rows() > 0) {
        return internal::RevokedSecret(token.name, revoked.row(0).Text(0));
      }
      // Replacing a token revokes the secret it had.
      RETURN_IF_ERROR(Revoke(token.name, actor, token.token_sha256));
      RETURN_IF_ERROR(
          conn_
              ->Exec("INSERT INTO tokens (name, role, token_sha256, "
                     "created_at, created_by, robots) VALUES ($1, $2, $3, $4, "
                     "$5, $6) ON CONFLICT (name) DO UPDATE SET role = "
                     "excluded.role, token_sha256 = excluded.token_sha256, "
                     "created_at = excluded.created_at, created_by = "
                     "excluded.created_by, robots = excluded.robots",
                     PgParams()
                         .Text(token.name)
                         .Text(token.role)
                         .Text(token.token_sha256)
                         .Text(Stamp(token.created_at))
                         .Text(Who(token.created_by, actor))
                         .Text(internal::JoinRobots(token.robots)),
                     "put token")
              .status());
      RETURN_IF_ERROR(Change(ChangeKind::kToken, 0, token.name));
      return Audit(actor, internal::PutTokenAudit(token));
    });
  }

  Status DeleteToken(const std::string& name,
                     const std::string& actor) override {
    return Write([&]() -> Status {
      RETURN_IF_ERROR(Revoke(name, actor, ""));
      ASSIGN_OR_RETURN(const PgResult deleted,
                       conn_->Exec("DELETE FROM tokens WHERE name = $1",
                                   PgParams().Text(name), "delete token"));
      if (deleted.affected() == 0) return internal::NoSuchToken(name);
      RETURN_IF_ERROR(Change(ChangeKind::kToken, 0, name));
      return Audit(actor, internal::DeleteTokenAudit(name));
    });
  }

  StatusOr<std::vector<TokenRecord>> LoadTokens() const override {
    return Read([&]() -> StatusOr<std::vector<TokenRecord>> {
      ASSIGN_OR_RETURN(const PgResult result,
                       conn_->Exec(Select(internal::kTokenColumns,
                                          "FROM tokens ORDER BY name"),
                                   "load tokens"));
      std::vector<TokenRecord> out;
      for (int i = 0; i < result.rows(); ++i) {
        out.push_back(internal::TokenFromRow(result.row(i)));
      }
      return out;
    });
  }

  StatusOr<int64_t> TokensGeneration() const override {
    return Read([&]() {
      return QueryInt(*conn_,
                      "SELECT generation FROM tokens_generation WHERE id = 1",
                      {}, "read the tokens generation");
    });
  }

  StatusOr<std::vector<RevokedToken>> LoadRevokedTokens() const override {
    return Read([&]() -> StatusOr<std::vector<RevokedToken>> {
      ASSIGN_OR_RETURN(
          const PgResult result,
          conn_->Exec("SELECT token_sha256, name, revoked_at, revoked_by FROM "
                      "revoked_tokens ORDER BY name, revoked_at, token_sha256",
                      "load revoked tokens"));
      std::vector<RevokedToken> out;
      for (int i = 0; i < result.rows(); ++i) {
        const auto row = result.row(i);
        out.push_back({row.Text(0), row.Text(1), row.Text(2), row.Text(3)});
      }
      return out;
    });
  }

  StatusOr<std::vector<Setting>> LoadSettings() const override {
    return Read([&]() -> StatusOr<std::vector<Setting>> {
      ASSIGN_OR_RETURN(
          const PgResult result,
          conn_->Exec("SELECT key, value FROM settings ORDER BY key",
                      "load settings"));
      std::vector<Setting> out;
      for (int i = 0; i < result.rows(); ++i) {
        out.push_back({result.row(i).Text(0), result.row(i).Text(1)});
      }
      return out;
    });
  }

  StatusOr<std::optional<std::string>> GetSetting(
      const std::string& key) const override {
    return Read([&]() -> StatusOr<std::optional<std::string>> {
      ASSIGN_OR_RETURN(const PgResult result,
                       conn_->Exec("SELECT value FROM settings WHERE key = $1",
                                   PgParams().Text(key), "get setting"));
      if (result.rows() == 0) return std::optional<std::string>();
      return std::optional<std::string>(result.row(0).Text(0));
    });
  }

  Status PutSetting(const std::string& key, const std::string& value,
                    const std::string& actor) override {
    return Write([&]() -> Status {
      RETURN_IF_ERROR(
          conn_
              ->Exec("INSERT INTO settings (key, value) VALUES ($1, $2) "
                     "ON CONFLICT (key) DO UPDATE SET value = excluded.value",
                     PgParams().Text(key).Text(value), "put setting")
              .status());
      RETURN_IF_ERROR(Change(ChangeKind::kSetting, 0, key));
      return Audit(actor, internal::PutSettingAudit(key, value));
    });
  }

  StatusOr<std::vector<AuditEntry>> LoadAudit(int64_t after_id,
                                              size_t limit) const override {
    return Read([&]() {
      return ReadAudit(
          *conn_, "FROM audit_log WHERE id > $1 ORDER BY id LIMIT $2",
          PgParams().Int(after_id).Int(static_cast<int64_t>(limit)));
    });
  }

  StatusOr<std::vector<AuditEntry>> LoadAuditNewest(
      std::optional<int64_t> before_id, size_t limit) const override {
    return Read([&]() {
      return ReadAudit(
          *conn_, "FROM audit_log WHERE id < $1 ORDER BY id DESC LIMIT $2",
          PgParams()
              .Int(before_id ? *before_id : std::numeric_limits<int64_t>::max())
              .Int(static_cast<int64_t>(limit)));
    });
  }

  StatusOr<KnowledgeCounts> Counts() const override {
    return Read([&]() -> StatusOr<KnowledgeCounts> {
      ASSIGN_OR_RETURN(
          const PgResult result,
          conn_->Exec(internal::CountsQuery("correction"), "counts"));
      if (result.rows() != 1) {
        return InternalError("postgresql: counts: no row");
      }
      return internal::CountsFromRow(result.row(0));
    });
  }

  // What it checks: storage/postgres_store.h.
  StatusOr<std::string> IntegrityCheck() const override {
    return Read([&]() -> StatusOr<std::string> {
      PgTransaction tx(conn_.get());
      RETURN_IF_ERROR(tx.Begin(Kind::kSnapshot));
      ASSIGN_OR_RETURN(const int64_t version, SchemaVersion(*conn_));
      const int latest = migrations::PostgresAll().back().version;
      if (version != latest) {
        return "schema version " + std::to_string(version) + ", expected " +
               std::to_string(latest);
      }
      for (const char* table :
           {"settings", "categories", "views", "affordance_instances",
            "grasp_templates", "tokens", "audit_log", "revoked_tokens",
            "tokens_generation", "change_log"}) {
        // A table name of this list, not a value: no parameter can name it.
        RETURN_IF_ERROR(conn_
                            ->Exec(std::string("SELECT count(*) FROM ") + table,
                                   std::string("read ") + table)
                            .status());
      }
      ASSIGN_OR_RETURN(
          const int64_t generations,
          QueryInt(*conn_, "SELECT count(*) FROM tokens_generation", {},
                   "read tokens_generation"));
      if (generations != 1) {
        return "tokens_generation has " + std::to_string(generations) +
               " rows, expected 1";
      }
      RETURN_IF_ERROR(tx.Commit());
      return std::string("ok");
    });
  }

 private:
  std::string Stamp(const std::string& given) const {
    return internal::Stamp(given, options_.clock);
  }

  // Runs `body` with mu_ held on a live connection: one lost before the
  // call is reconnected (once), and one lost during `body` before a COMMIT
  // was sent is reconnected and `body` run again (once), since the server
  // rolled back what it had done.
  template <typename Body>
  auto Call(Body&& body) const -> decltype(body()) {
    std::lock_guard<std::mutex> lock(mu_);
    if (conn_->lost()) RETURN_IF_ERROR(conn_->Reconnect());
    conn_->ClearCommitInDoubt();
    auto result = body();
    if (!result.ok() && conn_->lost() && !conn_->commit_in_doubt() &&
        conn_->Reconnect().ok()) {
      result = body();
    }
    return result;
  }

  template <typename Body>
  auto Read(Body&& body) const -> decltype(body()) {
    return Call(std::forward<Body>(body));
  }

  // `body` inside one write transaction, committed when it succeeds.
  template <typename Body>
  auto Write(Body&& body) -> decltype(body()) {
    return Call([&]() -> decltype(body()) {
      PgTransaction tx(conn_.get());
      RETURN_IF_ERROR(tx.Begin(Kind::kWrite));
      // Writes one at a time, whichever process makes them: the ids of the
      // change log and of the rows added then grow in commit order
      // (migrations/postgresql/0005_change_log.sql).
      RETURN_IF_ERROR(conn_->ExecScript(
          "LOCK TABLE change_log IN EXCLUSIVE MODE", "lock the change log"));
      pending_change_ = 0;
      auto result = body();
      if (!result.ok()) return result;
      if (pending_change_ != 0) {
        RETURN_IF_ERROR(conn_->ExecScript("NOTIFY " + std::string(kChannel),
                                          "notify the replicas"));
      }
      RETURN_IF_ERROR(tx.Commit());
      if (pending_change_ != 0) committed_change_.store(pending_change_);
      return result;
    });
  }

  // Inside a transaction.
  StatusOr<AddViewResult> InsertView(const NewView& view,
                                     const std::string& actor) {
    ASSIGN_OR_RETURN(std::string blob, EncodeCloudBlob(view.cloud));
    AddViewResult result;
    ASSIGN_OR_RETURN(
        PgResult found,
        conn_->Exec("SELECT id FROM categories WHERE name = $1",
                    PgParams().Text(view.category), "find category"));
    if (found.rows() == 0) {
      // Another process may make it meanwhile: then this one finds it.
      ASSIGN_OR_RETURN(
          found, conn_->Exec("INSERT INTO categories (name, created_at, "
                             "created_by) VALUES ($1, $2, $3) "
                             "ON CONFLICT (name) DO NOTHING RETURNING id",
                             PgParams()
                                 .Text(view.category)
                                 .Text(Stamp(view.provenance.taught_at))
                                 .Text(Who(view.provenance.taught_by, actor)),
                             "insert category"));
      result.created_category = found.rows() == 1;
      if (found.rows() == 0) {
        ASSIGN_OR_RETURN(
            found,
            conn_->Exec("SELECT id FROM categories WHERE name = $1",
                        PgParams().Text(view.category), "find category"));
      }
    }
    if (found.rows() != 1) {
      return InternalError("postgresql: category '" + view.category +
                           "' is neither there nor made");
    }
    ASSIGN_OR_RETURN(
        const PgResult inserted,
        conn_->Exec("INSERT INTO views (category_id, cloud, point_count, "
                    "descriptor, points_used, frame, correction, taught_by, "
                    "taught_at) VALUES ($1, $2, $3, $4, $5, $6, $7, $8, $9) "
                    "RETURNING id",
                    PgParams()
                        .Int(found.row(0).Int(0))
                        .Bytes(std::move(blob))
                        .Int(static_cast<int64_t>(view.cloud.size()))
                        .Bytes(EncodeFloatBlob(view.descriptor))
                        .Int(static_cast<int64_t>(view.points_used))
                        .Text(view.frame)
                        .Bool(view.correction)
                        .Text(Who(view.provenance.taught_by, actor))
                        .Text(Stamp(view.provenance.taught_at)),
                    "insert view"));
    result.view_id = inserted.row(0).Int(0);
    RETURN_IF_ERROR(Change(ChangeKind::kView, result.view_id, view.category));
    return result;
  }

  StatusOr<int64_t> InsertAffordance(const NewAffordanceInstance& a,
                                     const std::string& actor) {
    ASSIGN_OR_RETURN(std::string blob, EncodeCloudBlob(a.cloud));
    ASSIGN_OR_RETURN(
        const int64_t id,
        QueryInt(*conn_,
                 "INSERT INTO affordance_instances (affordance, cloud, "
                 "point_count, table_normal_x, table_normal_y, "
                 "table_normal_z, descriptor, frame, taught_by, taught_at) "
                 "VALUES ($1, $2, $3, $4, $5, $6, $7, $8, $9, $10) "
                 "RETURNING id",
                 PgParams()
                     .Text(a.affordance)
                     .Bytes(std::move(blob))
                     .Int(static_cast<int64_t>(a.cloud.size()))
                     .Double(a.table_normal.x())
                     .Double(a.table_normal.y())
                     .Double(a.table_normal.z())
                     .Bytes(EncodeFloatBlob(a.descriptor))
                     .Text(a.frame)
                     .Text(Who(a.provenance.taught_by, actor))
                     .Text(Stamp(a.provenance.taught_at)),
                 "insert affordance instance"));
    RETURN_IF_ERROR(Change(ChangeKind::kAffordanceInstance, id, a.affordance));
    return id;
  }

  StatusOr<int64_t> InsertGrasp(const NewGraspTemplate& g,
                                const std::string& actor) {
    ASSIGN_OR_RETURN(std::string blob, EncodeCloudBlob(g.cloud));
    ASSIGN_OR_RETURN(
        const int64_t id,
        QueryInt(
            *conn_,
            "INSERT INTO grasp_templates (affordance, cloud, point_count, "
            "table_normal_x, table_normal_y, table_normal_z, x, y, z, qx, qy, "
            "qz, qw, frame, taught_by, taught_at) VALUES ($1, $2, $3, $4, $5, "
            "$6, $7, $8, $9, $10, $11, $12, $13, $14, $15, $16) RETURNING id",
            PgParams()
                .Text(g.affordance)
                .Bytes(std::move(blob))
                .Int(static_cast<int64_t>(g.cloud.size()))
                .Double(g.table_normal.x())
                .Double(g.table_normal.y())
                .Double(g.table_normal.z())
                .Double(g.p_WG.x())
                .Double(g.p_WG.y())
                .Double(g.p_WG.z())
                .Double(g.R_WG.x())
                .Double(g.R_WG.y())
                .Double(g.R_WG.z())
                .Double(g.R_WG.w())
                .Text(g.frame)
                .Text(Who(g.provenance.taught_by, actor))
                .Text(Stamp(g.provenance.taught_at)),
            "insert grasp template"));
    RETURN_IF_ERROR(Change(ChangeKind::kGraspTemplate, id, g.affordance));
    return id;
  }

  // A row of the change log, inside the caller's transaction.
  Status Change(ChangeKind kind, int64_t ref_id, const std::string& name) {
    ASSIGN_OR_RETURN(
        pending_change_,
        QueryInt(*conn_,
                 "INSERT INTO change_log (kind, ref_id, name) "
                 "VALUES ($1, $2, $3) RETURNING id",
                 PgParams().Text(ChangeKindName(kind)).Int(ref_id).Text(name),
                 "insert change"));
    return OkStatus();
  }

  Status Audit(const std::string& actor, const AuditRow& row) {
    return conn_
        ->Exec(
            "INSERT INTO audit_log (at, actor, action, subject, detail) "
            "VALUES ($1, $2, $3, $4, $5)",
            PgParams()
                .Text(options_.clock())
                .Text(actor)
                .Text(row.action)
                .Text(row.subject)
                .Text(row.detail),
            "insert audit entry")
        .status();
  }

  // Records the secret of token `name` as revoked, unless it is `keep` (a
  // token put again with its own secret). Inside the caller's transaction.
  Status Revoke(const std::string& name, const std::string& actor,
                const std::string& keep) {
    return conn_
        ->Exec(
            "INSERT INTO revoked_tokens (token_sha256, name, revoked_at, "
            "revoked_by) SELECT token_sha256, name, $2, $3 FROM tokens "
            "WHERE name = $1 AND token_sha256 <> $4 ON CONFLICT DO NOTHING",
            PgParams().Text(name).Text(options_.clock()).Text(actor).Text(keep),
            "revoke token")
        .status();
  }

  // The write connection; every call but LoadContents uses it, under mu_.
  std::unique_ptr<PgConnection> conn_;
  // What LoadContents and the listener connect with.
  const PgConnectInfo info_;
  // The last change written in the open transaction (0 for none), and the
  // last one committed.
  int64_t pending_change_ = 0;
  std::atomic<int64_t> committed_change_{0};
  // WaitForChanges's connection, which LISTENs; used by its caller only.
  std::unique_ptr<PgConnection> listener_;
  PostgresStoreOptions options_;
  mutable std::mutex mu_;
};

}  // namespace

bool IsPostgresUri(const std::string& db) {
  return db.rfind("postgresql://", 0) == 0 || db.rfind("postgres://", 0) == 0;
}

std::string RedactedPostgresUri(const std::string& uri) {
  return internal::RedactPostgresUri(uri);
}

StatusOr<std::unique_ptr<KnowledgeStore>> OpenPostgresStore(
    const std::string& uri, const PostgresStoreOptions& options) {
  ASSIGN_OR_RETURN(PgConnectInfo info,
                   internal::ParsePostgresUri(uri, options.connect_timeout_s,
                                              options.lock_timeout_ms));
  ASSIGN_OR_RETURN(std::unique_ptr<PgConnection> conn,
                   PgConnection::Connect(info));
  RETURN_IF_ERROR(Migrate(*conn).WithContext(info.redacted));
  return std::unique_ptr<KnowledgeStore>(
      new PostgresStore(std::move(conn), std::move(info), options));
}

}  // namespace engram::storage
