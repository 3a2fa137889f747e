#include "storage/sqlite_store.h"

#include <sqlite3.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <functional>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>
#include <utility>

#include "common/clock.h"
#include "migrations/migrations.h"
#include "storage/cloud_blob.h"
#include "storage/lock_file.h"
#include "storage/sqlite_statement.h"
#include "storage/store_common.h"

namespace engram::storage {
namespace {

using internal::AuditRow;
using internal::DecodeHook;
using internal::Exec;
using internal::LockFile;
using internal::QueryInt;
using internal::SqliteError;
using internal::Statement;
using internal::Transaction;
using internal::Who;

const char* SynchronousPragma(Synchronous s) {
  switch (s) {
    case Synchronous::kFull:
      return "PRAGMA synchronous=FULL";
    case Synchronous::kNormal:
      return "PRAGMA synchronous=NORMAL";
    case Synchronous::kOff:
      return "PRAGMA synchronous=OFF";
  }
  return "PRAGMA synchronous=FULL";
}

// The columns ReadViews reads, followed by `rest` (WHERE, ORDER BY).
std::string SelectViews(const char* rest) {
  return std::string("SELECT ") + internal::kViewColumns +
         " FROM views v JOIN categories c ON c.id = v.category_id " + rest;
}

// Every row of `st`, a SelectViews query.
StatusOr<std::vector<ViewRecord>> ReadViews(Statement& st, bool with_clouds,
                                            const DecodeHook& hook) {
  std::vector<ViewRecord> out;
  while (true) {
    ASSIGN_OR_RETURN(const bool row, st.Step("load views"));
    if (!row) break;
    ASSIGN_OR_RETURN(ViewRecord r,
                     internal::ViewFromRow(st, with_clouds, hook));
    out.push_back(std::move(r));
  }
  return out;
}

// The instances `rest` (WHERE, ORDER BY) selects, binding ?1 and ?2 to
// `p1` and `p2` when it has them.
StatusOr<std::vector<AffordanceRecord>> ReadAffordances(
    sqlite3* db, bool with_clouds, const DecodeHook& hook,
    const std::string& rest = "ORDER BY id", int64_t p1 = 0, int64_t p2 = 0) {
  Statement st(db, (std::string("SELECT ") + internal::kAffordanceColumns +
                    " FROM affordance_instances " + rest)
                       .c_str());
  if (p2 != 0) {
    st.Bind(1, p1);
    st.Bind(2, p2);
  }
  std::vector<AffordanceRecord> out;
  while (true) {
    ASSIGN_OR_RETURN(const bool row, st.Step("load affordance instances"));
    if (!row) break;
    ASSIGN_OR_RETURN(AffordanceRecord r,
                     internal::AffordanceFromRow(st, with_clouds, hook));
    out.push_back(std::move(r));
  }
  return out;
}

// As ReadAffordances.
StatusOr<std::vector<GraspRecord>> ReadGrasps(
    sqlite3* db, bool with_clouds, const DecodeHook& hook,
    const std::string& rest = "ORDER BY id", int64_t p1 = 0, int64_t p2 = 0) {
  Statement st(db, (std::string("SELECT ") + internal::kGraspColumns +
                    " FROM grasp_templates " + rest)
                       .c_str());
  if (p2 != 0) {
    st.Bind(1, p1);
    st.Bind(2, p2);
  }
  std::vector<GraspRecord> out;
  while (true) {
    ASSIGN_OR_RETURN(const bool row, st.Step("load grasp templates"));
    if (!row) break;
    ASSIGN_OR_RETURN(GraspRecord r,
                     internal::GraspFromRow(st, with_clouds, hook));
    out.push_back(std::move(r));
  }
  return out;
}

// Every row of `st`, a query of kAuditColumns.
StatusOr<std::vector<AuditEntry>> ReadAudit(Statement& st) {
  std::vector<AuditEntry> out;
  while (true) {
    ASSIGN_OR_RETURN(const bool row, st.Step("load audit"));
    if (!row) break;
    out.push_back(internal::AuditFromRow(st));
  }
  return out;
}

StatusOr<int64_t> LastChangeOf(sqlite3* db) {
  return QueryInt(db, "SELECT coalesce(max(id), 0) FROM change_log",
                  "read the last change");
}

// Views, instances and templates, in one read transaction on `db`: one
// point in time.
StatusOr<KnowledgeContents> ReadContents(sqlite3* db,
                                         const ContentsOptions& options,
                                         const DecodeHook& hook) {
  Transaction tx(db);
  RETURN_IF_ERROR(tx.BeginRead());
  KnowledgeContents out;
  {
    Statement st(db, SelectViews("ORDER BY v.id").c_str());
    ASSIGN_OR_RETURN(out.views, ReadViews(st, options.view_clouds, hook));
  }
  ASSIGN_OR_RETURN(out.affordance_instances,
                   ReadAffordances(db, options.affordance_clouds, hook));
  ASSIGN_OR_RETURN(out.grasp_templates,
                   ReadGrasps(db, options.grasp_clouds, hook));
  ASSIGN_OR_RETURN(out.last_change, LastChangeOf(db));
  RETURN_IF_ERROR(tx.Commit());
  return out;
}

class SqliteStore final : public KnowledgeStore {
 public:
  SqliteStore(sqlite3* db, std::string path, SqliteStoreOptions options,
              std::unique_ptr<LockFile> lock)
      : lock_(std::move(lock)),
        db_(db),
        path_(std::move(path)),
        options_(std::move(options)) {
    if (!options_.clock) options_.clock = UtcNowIso8601;
  }
  ~SqliteStore() override { sqlite3_close_v2(db_); }

  StatusOr<AddViewResult> AddView(const NewView& view,
                                  const std::string& actor) override {
    std::lock_guard<std::mutex> lock(mu_);
    Transaction tx(db_);
    RETURN_IF_ERROR(tx.Begin());
    ASSIGN_OR_RETURN(AddViewResult result, InsertView(view, actor));
    RETURN_IF_ERROR(Audit(actor, internal::TeachViewAudit(view, result)));
    RETURN_IF_ERROR(Commit(tx));
    return result;
  }

  StatusOr<size_t> DeleteCategory(const std::string& name,
                                  const std::string& actor) override {
    std::lock_guard<std::mutex> lock(mu_);
    Transaction tx(db_);
    RETURN_IF_ERROR(tx.Begin());
    Statement find(db_, "SELECT id FROM categories WHERE name = ?1");
    find.Bind(1, name);
    ASSIGN_OR_RETURN(const bool found, find.Step("find category"));
    if (!found) return internal::NoSuchCategory(name);
    const int64_t id = find.Int(0);
    Statement count(db_, "SELECT count(*) FROM views WHERE category_id = ?1");
    count.Bind(1, id);
    ASSIGN_OR_RETURN(const bool counted, count.Step("count views"));
    const size_t views = counted ? static_cast<size_t>(count.Int(0)) : 0;
    Statement del(db_, "DELETE FROM categories WHERE id = ?1");
    del.Bind(1, id);
    RETURN_IF_ERROR(del.Run("delete category"));
    RETURN_IF_ERROR(Change(ChangeKind::kDeleteCategory, 0, name));
    RETURN_IF_ERROR(Audit(actor, internal::DeleteCategoryAudit(name, views)));
    RETURN_IF_ERROR(Commit(tx));
    return views;
  }

  StatusOr<int64_t> AddAffordanceInstance(const NewAffordanceInstance& instance,
                                          const std::string& actor) override {
    std::lock_guard<std::mutex> lock(mu_);
    Transaction tx(db_);
    RETURN_IF_ERROR(tx.Begin());
    ASSIGN_OR_RETURN(const int64_t id, InsertAffordance(instance, actor));
    RETURN_IF_ERROR(Audit(actor, internal::TeachAffordanceAudit(instance, id)));
    RETURN_IF_ERROR(Commit(tx));
    return id;
  }

  StatusOr<int64_t> AddGraspTemplate(const NewGraspTemplate& grasp,
                                     const std::string& actor) override {
    std::lock_guard<std::mutex> lock(mu_);
    Transaction tx(db_);
    RETURN_IF_ERROR(tx.Begin());
    ASSIGN_OR_RETURN(const int64_t id, InsertGrasp(grasp, actor));
    RETURN_IF_ERROR(Audit(actor, internal::TeachGraspAudit(grasp, id)));
    RETURN_IF_ERROR(Commit(tx));
    return id;
  }

  StatusOr<ImportIds> Import(const ImportBatch& batch,
                             const std::string& actor) override {
    std::lock_guard<std::mutex> lock(mu_);
    Transaction tx(db_);
    RETURN_IF_ERROR(tx.Begin());
    size_t new_categories = 0;
    ASSIGN_OR_RETURN(
        ImportIds ids,
        internal::InsertBatch(
            batch,
            {[&](const NewView& v) { return InsertView(v, actor); },
             [&](const NewAffordanceInstance& a) {
               return InsertAffordance(a, actor);
             },
             [&](const NewGraspTemplate& g) { return InsertGrasp(g, actor); }},
            &new_categories));
    RETURN_IF_ERROR(Audit(actor, internal::ImportAudit(batch, new_categories)));
    RETURN_IF_ERROR(Commit(tx));
    return ids;
  }

  StatusOr<std::vector<ViewRecord>> LoadViews(
      bool with_clouds,
      const std::optional<std::string>& category) const override {
    std::lock_guard<std::mutex> lock(mu_);
    Statement st(db_, SelectViews("WHERE ?1 IS NULL OR c.name = ?1 "
                                  "ORDER BY v.id")
                          .c_str());
    if (category) st.Bind(1, *category);
    return ReadViews(st, with_clouds, options_.on_cloud_decode);
  }

  StatusOr<NewestViews> LoadNewestViews(const std::string& category,
                                        size_t limit) const override {
    std::lock_guard<std::mutex> lock(mu_);
    // One read transaction: the count and the page agree.
    Transaction tx(db_);
    RETURN_IF_ERROR(tx.BeginRead());
    NewestViews page;
    {
      Statement count(db_,
                      "SELECT count(*) FROM views v JOIN categories c ON "
                      "c.id = v.category_id WHERE c.name = ?1");
      count.Bind(1, category);
      ASSIGN_OR_RETURN(const bool row, count.Step("count views"));
      page.total = row ? static_cast<size_t>(count.Int(0)) : 0;
    }
    // The newest first by the primary key, reading only `limit` rows.
    Statement st(
        db_,
        SelectViews("WHERE c.name = ?1 ORDER BY v.id DESC LIMIT ?2").c_str());
    st.Bind(1, category);
    st.Bind(2, static_cast<int64_t>(limit));
    ASSIGN_OR_RETURN(page.views, ReadViews(st, /*with_clouds=*/true,
                                           options_.on_cloud_decode));
    RETURN_IF_ERROR(tx.Commit());
    return page;
  }

  StatusOr<std::vector<AffordanceRecord>> LoadAffordanceInstances(
      bool with_clouds) const override {
    std::lock_guard<std::mutex> lock(mu_);
    return ReadAffordances(db_, with_clouds, options_.on_cloud_decode);
  }

  StatusOr<std::vector<GraspRecord>> LoadGraspTemplates(
      bool with_clouds) const override {
    std::lock_guard<std::mutex> lock(mu_);
    return ReadGrasps(db_, with_clouds, options_.on_cloud_decode);
  }

  StatusOr<KnowledgeContents> LoadContents(
      const ContentsOptions& options) const override {
    if (path_ == ":memory:") {
      // No other connection sees this database: read it on this one.
      std::lock_guard<std::mutex> lock(mu_);
      return ReadContents(db_, options, options_.on_cloud_decode);
    }
    // A connection of its own, so that neither mu_ nor the write lock is
    // held while the contents are read and decoded; its read transaction
    // sees the database as of its first read (WAL keeps that snapshot
    // while the other connection commits).
    sqlite3* reader = nullptr;
    const int rc =
        sqlite3_open_v2(path_.c_str(), &reader,
                        SQLITE_OPEN_READONLY | SQLITE_OPEN_NOMUTEX, nullptr);
    const std::unique_ptr<sqlite3, int (*)(sqlite3*)> close(reader,
                                                            sqlite3_close_v2);
    if (rc != SQLITE_OK) return SqliteError(rc, reader, "open reader");
    sqlite3_busy_timeout(reader, options_.busy_timeout_ms);
    sqlite3_extended_result_codes(reader, 1);
    return ReadContents(reader, options, options_.on_cloud_decode);
  }

  StatusOr<ChangeBatch> LoadChanges(int64_t after_id,
                                    size_t limit) const override {
    std::lock_guard<std::mutex> lock(mu_);
    Transaction tx(db_);
    RETURN_IF_ERROR(tx.BeginRead());
    ChangeBatch batch;
    {
      Statement st(db_, (std::string("SELECT ") + internal::kChangeColumns +
                         " FROM change_log WHERE id > ?1 ORDER BY id LIMIT ?2")
                            .c_str());
      st.Bind(1, after_id);
      st.Bind(2, static_cast<int64_t>(limit));
      while (true) {
        ASSIGN_OR_RETURN(const bool row, st.Step("load changes"));
        if (!row) break;
        ASSIGN_OR_RETURN(ChangeRecord c, internal::ChangeFromRow(st));
        batch.changes.push_back(std::move(c));
      }
    }
    if (batch.changes.empty()) return batch;
    const int64_t last = batch.changes.back().id;
    const DecodeHook& hook = options_.on_cloud_decode;
    // Only the tables the changes added rows to: a teach reads one.
    if (internal::Has(batch, ChangeKind::kView)) {
      Statement st(db_, SelectViews(internal::AddedByChanges(
                                        "v.id", ChangeKind::kView, "?1", "?2")
                                        .c_str())
                            .c_str());
      st.Bind(1, after_id);
      st.Bind(2, last);
      ASSIGN_OR_RETURN(batch.views, ReadViews(st, /*with_clouds=*/false, hook));
    }
    if (internal::Has(batch, ChangeKind::kAffordanceInstance)) {
      ASSIGN_OR_RETURN(
          batch.affordance_instances,
          ReadAffordances(
              db_, /*with_clouds=*/false, hook,
              internal::AddedByChanges("id", ChangeKind::kAffordanceInstance,
                                       "?1", "?2"),
              after_id, last));
    }
    if (internal::Has(batch, ChangeKind::kGraspTemplate)) {
      ASSIGN_OR_RETURN(
          batch.grasp_templates,
          ReadGrasps(db_, /*with_clouds=*/true, hook,
                     internal::AddedByChanges("id", ChangeKind::kGraspTemplate,
                                              "?1", "?2"),
                     after_id, last));
    }
    RETURN_IF_ERROR(tx.Commit());
    return batch;
  }

  StatusOr<int64_t> LastChange() const override {
    std::lock_guard<std::mutex> lock(mu_);
    return LastChangeOf(db_);
  }

  int64_t LastCommittedChange() const override {
    return committed_change_.load();
  }

  Status PutToken(const TokenRecord& token, const std::string& actor) override {
    std::lock_guard<std::mutex> lock(mu_);
    Transaction tx(db_);
    RETURN_IF_ERROR(tx.Begin());
    {
      Statement revoked(db_,
                        "SELECT name FROM revoked_tokens "
                        "WHERE token_sha256 = ?1");
      revoked.Bind(1, token.token_sha256);
      ASSIGN_OR_RETURN(const bool row, revoked.Step("check revoked tokens"));
      if (row) return internal::RevokedSecret(token.name, revoked.Text(0));
    }
    // Replacing a token revokes the secret it had.
    RETURN_IF_ERROR(Revoke(token.name, actor, token.token_sha256));
    Statement st(db_,
                 "INSERT INTO tokens (name, role, token_sha256, created_at, "
                 "created_by, robots) VALUES (?1, ?2, ?3, ?4, ?5, ?6) "
                 "ON CONFLICT(name) DO UPDATE SET role = excluded.role, "
                 "token_sha256 = excluded.token_sha256, "
                 "created_at = excluded.created_at, "
                 "created_by = excluded.created_by, "
                 "robots = excluded.robots");
    st.Bind(1, token.name);
    st.Bind(2, token.role);
    st.Bind(3, token.token_sha256);
    st.Bind(4, Stamp(token.created_at));
    st.Bind(5, Who(token.created_by, actor));
    st.Bind(6, internal::JoinRobots(token.robots));
    RETURN_IF_ERROR(st.Run("put token"));
    RETURN_IF_ERROR(Change(ChangeKind::kToken, 0, token.name));
    RETURN_IF_ERROR(Audit(actor, internal::PutTokenAudit(token)));
    return Commit(tx);
  }

  Status DeleteToken(const std::string& name,
                     const std::string& actor) override {
    std::lock_guard<std::mutex> lock(mu_);
    Transaction tx(db_);
    RETURN_IF_ERROR(tx.Begin());
    RETURN_IF_ERROR(Revoke(name, actor, ""));
    Statement st(db_, "DELETE FROM tokens WHERE name = ?1");
    st.Bind(1, name);
    RETURN_IF_ERROR(st.Run("delete token"));
    if (sqlite3_changes(db_) == 0) return internal::NoSuchToken(name);
    RETURN_IF_ERROR(Change(ChangeKind::kToken, 0, name));
    RETURN_IF_ERROR(Audit(actor, internal::DeleteTokenAudit(name)));
    return Commit(tx);
  }

  StatusOr<std::vector<TokenRecord>> LoadTokens() const override {
    std::lock_guard<std::mutex> lock(mu_);
    Statement st(db_, (std::string("SELECT ") + internal::kTokenColumns +
                       " FROM tokens ORDER BY name")
                          .c_str());
    std::vector<TokenRecord> out;
    while (true) {
      ASSIGN_OR_RETURN(const bool row, st.Step("load tokens"));
      if (!row) break;
      out.push_back(internal::TokenFromRow(st));
    }
    return out;
  }

  StatusOr<int64_t> TokensGeneration() const override {
    std::lock_guard<std::mutex> lock(mu_);
    Statement st(db_, "SELECT generation FROM tokens_generation WHERE id = 1");
    ASSIGN_OR_RETURN(const bool row, st.Step("read the tokens generation"));
    if (!row) return DataLossError("tokens_generation has no row");
    return st.Int(0);
  }

  StatusOr<std::vector<RevokedToken>> LoadRevokedTokens() const override {
    std::lock_guard<std::mutex> lock(mu_);
    Statement st(db_,
                 "SELECT token_sha256, name, revoked_at, revoked_by FROM "
                 "revoked_tokens ORDER BY name, revoked_at, token_sha256");
    std::vector<RevokedToken> out;
    while (true) {
      ASSIGN_OR_RETURN(const bool row, st.Step("load revoked tokens"));
      if (!row) break;
      out.push_back({st.Text(0), st.Text(1), st.Text(2), st.Text(3)});
    }
    return out;
  }

  StatusOr<std::vector<Setting>> LoadSettings() const override {
    std::lock_guard<std::mutex> lock(mu_);
    Statement st(db_, "SELECT key, value FROM settings ORDER BY key");
    std::vector<Setting> out;
    while (true) {
      ASSIGN_OR_RETURN(const bool row, st.Step("load settings"));
      if (!row) break;
      out.push_back({st.Text(0), st.Text(1)});
    }
    return out;
  }

  StatusOr<std::optional<std::string>> GetSetting(
      const std::string& key) const override {
    std::lock_guard<std::mutex> lock(mu_);
    Statement st(db_, "SELECT value FROM settings WHERE key = ?1");
    st.Bind(1, key);
    ASSIGN_OR_RETURN(const bool row, st.Step("get setting"));
    if (!row) return std::optional<std::string>();
    return std::optional<std::string>(st.Text(0));
  }

  Status PutSetting(const std::string& key, const std::string& value,
                    const std::string& actor) override {
    std::lock_guard<std::mutex> lock(mu_);
    Transaction tx(db_);
    RETURN_IF_ERROR(tx.Begin());
    Statement st(db_,
                 "INSERT INTO settings (key, value) VALUES (?1, ?2) "
                 "ON CONFLICT(key) DO UPDATE SET value = excluded.value");
    st.Bind(1, key);
    st.Bind(2, value);
    RETURN_IF_ERROR(st.Run("put setting"));
    RETURN_IF_ERROR(Change(ChangeKind::kSetting, 0, key));
    RETURN_IF_ERROR(Audit(actor, internal::PutSettingAudit(key, value)));
    return Commit(tx);
  }

  StatusOr<std::vector<AuditEntry>> LoadAudit(int64_t after_id,
                                              size_t limit) const override {
    std::lock_guard<std::mutex> lock(mu_);
    Statement st(db_, (std::string("SELECT ") + internal::kAuditColumns +
                       " FROM audit_log WHERE id > ?1 ORDER BY id LIMIT ?2")
                          .c_str());
    st.Bind(1, after_id);
    st.Bind(2, static_cast<int64_t>(limit));
    return ReadAudit(st);
  }

  StatusOr<std::vector<AuditEntry>> LoadAuditNewest(
      std::optional<int64_t> before_id, size_t limit) const override {
    std::lock_guard<std::mutex> lock(mu_);
    Statement st(db_,
                 (std::string("SELECT ") + internal::kAuditColumns +
                  " FROM audit_log WHERE id < ?1 ORDER BY id DESC LIMIT ?2")
                     .c_str());
    st.Bind(1, before_id ? *before_id : std::numeric_limits<int64_t>::max());
    st.Bind(2, static_cast<int64_t>(limit));
    return ReadAudit(st);
  }

  StatusOr<KnowledgeCounts> Counts() const override {
    std::lock_guard<std::mutex> lock(mu_);
    Statement st(db_, internal::CountsQuery("correction = 1").c_str());
    ASSIGN_OR_RETURN(const bool row, st.Step("counts"));
    if (!row) return InternalError("sqlite: counts: no row");
    return internal::CountsFromRow(st);
  }

  StatusOr<std::string> IntegrityCheck() const override {
    std::lock_guard<std::mutex> lock(mu_);
    Statement st(db_, "PRAGMA integrity_check");
    std::string result;
    while (true) {
      ASSIGN_OR_RETURN(const bool row, st.Step("integrity check"));
      if (!row) break;
      if (!result.empty()) result += "\n";
      result += st.Text(0);
    }
    return result;
  }

 private:
  std::string Stamp(const std::string& given) const {
    return internal::Stamp(given, options_.clock);
  }

  // Inside a transaction.
  StatusOr<AddViewResult> InsertView(const NewView& view,
                                     const std::string& actor) {
    ASSIGN_OR_RETURN(const std::string blob, EncodeCloudBlob(view.cloud));
    AddViewResult result;
    Statement find(db_, "SELECT id FROM categories WHERE name = ?1");
    find.Bind(1, view.category);
    ASSIGN_OR_RETURN(const bool found, find.Step("find category"));
    int64_t category_id = 0;
    if (found) {
      category_id = find.Int(0);
    } else {
      Statement ins(db_,
                    "INSERT INTO categories (name, created_at, created_by) "
                    "VALUES (?1, ?2, ?3)");
      ins.Bind(1, view.category);
      ins.Bind(2, Stamp(view.provenance.taught_at));
      ins.Bind(3, Who(view.provenance.taught_by, actor));
      RETURN_IF_ERROR(ins.Run("insert category"));
      category_id = sqlite3_last_insert_rowid(db_);
      result.created_category = true;
    }
    Statement st(db_,
                 "INSERT INTO views (category_id, cloud, point_count, "
                 "descriptor, points_used, frame, correction, taught_by, "
                 "taught_at) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9)");
    st.Bind(1, category_id);
    st.BindBlob(2, blob);
    st.Bind(3, static_cast<int64_t>(view.cloud.size()));
    st.BindBlob(4, EncodeFloatBlob(view.descriptor));
    st.Bind(5, static_cast<int64_t>(view.points_used));
    st.Bind(6, view.frame);
    st.Bind(7, int64_t{view.correction ? 1 : 0});
    st.Bind(8, Who(view.provenance.taught_by, actor));
    st.Bind(9, Stamp(view.provenance.taught_at));
    RETURN_IF_ERROR(st.Run("insert view"));
    result.view_id = sqlite3_last_insert_rowid(db_);
    RETURN_IF_ERROR(Change(ChangeKind::kView, result.view_id, view.category));
    return result;
  }

  StatusOr<int64_t> InsertAffordance(const NewAffordanceInstance& a,
                                     const std::string& actor) {
    ASSIGN_OR_RETURN(const std::string blob, EncodeCloudBlob(a.cloud));
    Statement st(db_,
                 "INSERT INTO affordance_instances (affordance, cloud, "
                 "point_count, table_normal_x, table_normal_y, "
                 "table_normal_z, descriptor, frame, taught_by, taught_at) "
                 "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10)");
    st.Bind(1, a.affordance);
    st.BindBlob(2, blob);
    st.Bind(3, static_cast<int64_t>(a.cloud.size()));
    st.Bind(4, a.table_normal.x());
    st.Bind(5, a.table_normal.y());
    st.Bind(6, a.table_normal.z());
    st.BindBlob(7, EncodeFloatBlob(a.descriptor));
    st.Bind(8, a.frame);
    st.Bind(9, Who(a.provenance.taught_by, actor));
    st.Bind(10, Stamp(a.provenance.taught_at));
    RETURN_IF_ERROR(st.Run("insert affordance instance"));
    const int64_t id = sqlite3_last_insert_rowid(db_);
    RETURN_IF_ERROR(Change(ChangeKind::kAffordanceInstance, id, a.affordance));
    return id;
  }

  StatusOr<int64_t> InsertGrasp(const NewGraspTemplate& g,
                                const std::string& actor) {
    ASSIGN_OR_RETURN(const std::string blob, EncodeCloudBlob(g.cloud));
    Statement st(db_,
                 "INSERT INTO grasp_templates (affordance, cloud, "
                 "point_count, table_normal_x, table_normal_y, "
                 "table_normal_z, x, y, z, qx, qy, qz, qw, frame, taught_by, "
                 "taught_at) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, "
                 "?10, ?11, ?12, ?13, ?14, ?15, ?16)");
    st.Bind(1, g.affordance);
    st.BindBlob(2, blob);
    st.Bind(3, static_cast<int64_t>(g.cloud.size()));
    st.Bind(4, g.table_normal.x());
    st.Bind(5, g.table_normal.y());
    st.Bind(6, g.table_normal.z());
    st.Bind(7, g.p_WG.x());
    st.Bind(8, g.p_WG.y());
    st.Bind(9, g.p_WG.z());
    st.Bind(10, g.R_WG.x());
    st.Bind(11, g.R_WG.y());
    st.Bind(12, g.R_WG.z());
    st.Bind(13, g.R_WG.w());
    st.Bind(14, g.frame);
    st.Bind(15, Who(g.provenance.taught_by, actor));
    st.Bind(16, Stamp(g.provenance.taught_at));
    RETURN_IF_ERROR(st.Run("insert grasp template"));
    const int64_t id = sqlite3_last_insert_rowid(db_);
    RETURN_IF_ERROR(Change(ChangeKind::kGraspTemplate, id, g.affordance));
    return id;
  }

  // A row of the change log, inside the caller's transaction; Commit
  // publishes it.
  Status Change(ChangeKind kind, int64_t ref_id, const std::string& name) {
    Statement st(db_,
                 "INSERT INTO change_log (kind, ref_id, name) "
                 "VALUES (?1, ?2, ?3)");
    st.Bind(1, std::string(ChangeKindName(kind)));
    st.Bind(2, ref_id);
    st.Bind(3, name);
    RETURN_IF_ERROR(st.Run("insert change"));
    pending_change_ = sqlite3_last_insert_rowid(db_);
    return OkStatus();
  }

  // Commits `tx` and, when it wrote changes, makes the last one
  // LastCommittedChange.
  Status Commit(Transaction& tx) {
    const int64_t pending = pending_change_;
    pending_change_ = 0;
    RETURN_IF_ERROR(tx.Commit());
    if (pending != 0) committed_change_.store(pending);
    return OkStatus();
  }

  Status Audit(const std::string& actor, const AuditRow& row) {
    Statement st(db_,
                 "INSERT INTO audit_log (at, actor, action, subject, detail) "
                 "VALUES (?1, ?2, ?3, ?4, ?5)");
    st.Bind(1, options_.clock());
    st.Bind(2, actor);
    st.Bind(3, row.action);
    st.Bind(4, row.subject);
    st.Bind(5, row.detail);
    return st.Run("insert audit entry");
  }

  // Records the secret of token `name` as revoked, unless it is `keep` (a
  // token put again with its own secret). Inside the caller's transaction.
  Status Revoke(const std::string& name, const std::string& actor,
                const std::string& keep) {
    Statement st(db_,
                 "INSERT OR IGNORE INTO revoked_tokens (token_sha256, name, "
                 "revoked_at, revoked_by) SELECT token_sha256, name, ?2, ?3 "
                 "FROM tokens WHERE name = ?1 AND token_sha256 <> ?4");
    st.Bind(1, name);
    st.Bind(2, options_.clock());
    st.Bind(3, actor);
    st.Bind(4, keep);
    return st.Run("revoke token");
  }

  // The last change written in the open transaction (0 for none), and the
  // last one committed.
  int64_t pending_change_ = 0;
  std::atomic<int64_t> committed_change_{0};
  // The file's lock (null for ":memory:"), released after db_ is closed.
  const std::unique_ptr<LockFile> lock_;
  sqlite3* db_;
  // As opened: ":memory:" for a private in-memory database.
  const std::string path_;
  SqliteStoreOptions options_;
  mutable std::mutex mu_;
};

Status Migrate(sqlite3* db) {
  ASSIGN_OR_RETURN(const int64_t version,
                   QueryInt(db, "PRAGMA user_version", "read schema version"));
  const int latest = LatestSchemaVersion();
  if (version > latest) {
    return FailedPreconditionError(
        "the database has schema version " + std::to_string(version) +
        ", newer than this engramd's " + std::to_string(latest) +
        "; run a newer engramd (the database is left untouched)");
  }
  for (const migrations::Migration& m : migrations::All()) {
    if (m.version <= version) continue;
    Transaction tx(db);
    RETURN_IF_ERROR(tx.Begin());
    const std::string sql(m.sql);
    RETURN_IF_ERROR(Exec(db, sql.c_str(), "migration " + std::string(m.name)));
    const std::string pragma =
        "PRAGMA user_version = " + std::to_string(m.version);
    RETURN_IF_ERROR(Exec(db, pragma.c_str(), "set schema version"));
    RETURN_IF_ERROR(tx.Commit());
  }
  return OkStatus();
}

}  // namespace

StatusOr<Synchronous> ParseSynchronous(const std::string& text) {
  if (text == "full") return Synchronous::kFull;
  if (text == "normal") return Synchronous::kNormal;
  if (text == "off") return Synchronous::kOff;
  return InvalidArgumentError("synchronous: '" + text +
                              "' is not one of full, normal, off");
}

int LatestSchemaVersion() { return migrations::LatestVersion(); }

StatusOr<int> ReadSchemaVersion(const std::string& path) {
  struct stat st;
  if (stat(path.c_str(), &st) != 0) {
    return NotFoundError("no database at " + path);
  }
  sqlite3* db = nullptr;
  const int rc =
      sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr);
  if (rc != SQLITE_OK) {
    Status s = SqliteError(rc, db, "open " + path);
    sqlite3_close_v2(db);
    return s;
  }
  StatusOr<int64_t> v = QueryInt(db, "PRAGMA user_version", "schema version");
  sqlite3_close_v2(db);
  if (!v.ok()) return v.status();
  return static_cast<int>(*v);
}

std::string SqliteLockPath(const std::string& path) { return path + ".lock"; }

StatusOr<std::unique_ptr<KnowledgeStore>> OpenSqliteStore(
    const std::string& path, const SqliteStoreOptions& options) {
  // Each process keeps its learners in memory: a second one on the file
  // would silently disagree with the first. The lock is taken before the
  // file is opened, so that the one refused writes nothing.
  std::unique_ptr<LockFile> lock;
  if (path != ":memory:" && !path.empty()) {
    std::optional<pid_t> holder;
    StatusOr<std::unique_ptr<LockFile>> taken =
        LockFile::Acquire(SqliteLockPath(path), &holder);
    if (!taken.ok()) {
      if (taken.status().code() != StatusCode::kFailedPrecondition) {
        return taken.status();
      }
      std::string who = "another engram process";
      if (holder) {
        who += " (pid " + std::to_string(*holder) +
               (*holder == getpid() ? ", this one" : "") + ")";
      }
      return FailedPreconditionError(
          path + " is in use by " + who +
          ": one engramd per SQLite file; to serve one knowledge base from "
          "several engramd, use PostgreSQL (--db postgresql://...; "
          "docs/deployment.md)");
    }
    lock = *std::move(taken);
  }
  sqlite3* db = nullptr;
  const int rc = sqlite3_open_v2(
      path.c_str(), &db,
      SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_NOMUTEX,
      nullptr);
  if (rc != SQLITE_OK) {
    Status s = SqliteError(rc, db, "open " + path);
    sqlite3_close_v2(db);
    return s;
  }
  auto fail = [&](const Status& s) {
    sqlite3_close_v2(db);
    return s.WithContext(path);
  };
  sqlite3_busy_timeout(db, options.busy_timeout_ms);
  sqlite3_extended_result_codes(db, 1);
  // Reading the schema first tells a non-database file (DataLoss) apart
  // before WAL mode tries to write to it.
  StatusOr<int64_t> probe =
      QueryInt(db, "SELECT count(*) FROM sqlite_master", "read schema");
  if (!probe.ok()) return fail(probe.status());
  // A database with tables but no schema version is another program's:
  // refused before anything (WAL mode, the migrations) writes to it.
  if (*probe > 0) {
    StatusOr<int64_t> version =
        QueryInt(db, "PRAGMA user_version", "read schema version");
    if (!version.ok()) return fail(version.status());
    if (*version == 0) {
      return fail(DataLossError(
          "a SQLite database, but not an engram knowledge base (it has "
          "tables and no engram schema version)"));
    }
  }
  if (path != ":memory:") {
    Statement wal(db, "PRAGMA journal_mode=WAL");
    StatusOr<bool> row = wal.Step("enable WAL");
    if (!row.ok()) return fail(row.status());
    if (!*row || wal.Text(0) != "wal") {
      return fail(FailedPreconditionError("could not enable WAL mode"));
    }
  }
  Status s = Exec(db, SynchronousPragma(options.synchronous), "synchronous");
  if (s.ok()) s = Exec(db, "PRAGMA foreign_keys=ON", "foreign keys");
  if (s.ok()) s = Migrate(db);
  if (!s.ok()) return fail(s);
  return std::unique_ptr<KnowledgeStore>(
      new SqliteStore(db, path, options, std::move(lock)));
}

}  // namespace engram::storage
