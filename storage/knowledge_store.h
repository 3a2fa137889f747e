// KnowledgeStore: the persistent memory of the knowledge server.
//
// Holds what engram has been taught (docs/design.md section 8): categories
// and their views (raw cloud, descriptor, who taught it, when, whether it
// corrected an answer), affordance instances, grasp templates (as taught:
// cloud, table normal, end-effector pose), bearer tokens (hashed), settings,
// and an audit log with one row per change. The in-memory learners are rebuilt
// from it at start; it is the source of truth.
//
// Every mutating call is one transaction that also writes its audit row, and
// is durable when it returns OK (the SQLite store commits with
// synchronous=FULL by default, the PostgreSQL store with synchronous_commit
// on). A failed call changes nothing.
//
// Thread-safety: implementations are thread-safe (calls are serialised
// inside); the server still serialises its writes so that the database and
// the learners change in the same order.
#ifndef ENGRAM_STORAGE_KNOWLEDGE_STORE_H_
#define ENGRAM_STORAGE_KNOWLEDGE_STORE_H_

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "common/status.h"
#include "perception/point_cloud.h"

namespace engram::storage {

/// Who taught something and when. Empty fields are filled by the store with
/// the acting principal and the current UTC time (ISO 8601); an import keeps
/// the originals.
struct Provenance {
  std::string taught_by;
  std::string taught_at;
};

struct NewView {
  std::string category;
  /// The raw object view (finite points), kept compressed.
  perception::PointCloud cloud;
  /// GOOD of `cloud` with the knowledge base's GoodParams.
  std::vector<float> descriptor;
  size_t points_used = 0;
  /// The frame the cloud was expressed in, as the request named it.
  std::string frame;
  /// True when the view corrected a wrong answer (correct-category).
  bool correction = false;
  Provenance provenance;
};

struct ViewRecord {
  int64_t id = 0;
  std::string category;
  /// Empty unless loaded with clouds.
  perception::PointCloud cloud;
  size_t point_count = 0;
  std::vector<float> descriptor;
  size_t points_used = 0;
  std::string frame;
  bool correction = false;
  Provenance provenance;
};

struct NewAffordanceInstance {
  std::string affordance;
  perception::PointCloud cloud;
  /// Unit table normal in the cloud's frame, pointing up.
  Eigen::Vector3d table_normal = Eigen::Vector3d::UnitZ();
  /// Table-frame GOOD of `cloud`.
  std::vector<float> descriptor;
  std::string frame;
  Provenance provenance;
};

struct AffordanceRecord {
  int64_t id = 0;
  std::string affordance;
  perception::PointCloud cloud;
  size_t point_count = 0;
  Eigen::Vector3d table_normal = Eigen::Vector3d::UnitZ();
  std::vector<float> descriptor;
  std::string frame;
  Provenance provenance;
};

struct NewGraspTemplate {
  std::string affordance;
  perception::PointCloud cloud;
  Eigen::Vector3d table_normal = Eigen::Vector3d::UnitZ();
  /// X_WG: the end-effector pose the teacher showed, in the cloud's frame W.
  Eigen::Vector3d p_WG = Eigen::Vector3d::Zero();
  Eigen::Quaterniond R_WG = Eigen::Quaterniond::Identity();
  std::string frame;
  Provenance provenance;
};

struct GraspRecord {
  int64_t id = 0;
  std::string affordance;
  perception::PointCloud cloud;
  size_t point_count = 0;
  Eigen::Vector3d table_normal = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d p_WG = Eigen::Vector3d::Zero();
  Eigen::Quaterniond R_WG = Eigen::Quaterniond::Identity();
  std::string frame;
  Provenance provenance;
};

struct TokenRecord {
  std::string name;
  /// "admin", "teacher", "robot" or "reader".
  std::string role;
  /// Lower-case hex SHA-256 of the secret; the secret itself is never kept.
  std::string token_sha256;
  std::string created_at;
  std::string created_by;
  /// The robots the token may act as; empty for any robot.
  std::vector<std::string> robots;
};

/// A secret revoked for good (KnowledgeStore::DeleteToken, or a token
/// replaced): never a token again.
struct RevokedToken {
  /// Lower-case hex SHA-256 of the secret.
  std::string token_sha256;
  /// The token that had it.
  std::string name;
  std::string revoked_at;
  std::string revoked_by;
};

/// One row of the settings (KnowledgeStore::LoadSettings).
struct Setting {
  std::string key;
  std::string value;
};

struct AuditEntry {
  int64_t id = 0;
  std::string at;
  std::string actor;
  /// "teach_view", "delete_category", "teach_affordance", "teach_grasp",
  /// "import", "put_token", "delete_token", "put_setting".
  std::string action;
  std::string subject;
  /// A JSON object with the particulars.
  std::string detail;
};

struct KnowledgeCounts {
  size_t categories = 0;
  size_t views = 0;
  size_t corrections = 0;
  size_t affordance_instances = 0;
  size_t grasp_templates = 0;
  size_t tokens = 0;
  size_t audit_entries = 0;
};

/// Everything an import adds, in one transaction.
struct ImportBatch {
  std::vector<NewView> views;
  std::vector<NewAffordanceInstance> affordance_instances;
  std::vector<NewGraspTemplate> grasp_templates;
};

struct ImportIds {
  std::vector<int64_t> view_ids;
  std::vector<int64_t> affordance_instance_ids;
  std::vector<int64_t> grasp_template_ids;
};

/// A page of one category's views (KnowledgeStore::LoadNewestViews).
struct NewestViews {
  /// How many views the category has; 0 when there is no such category.
  size_t total = 0;
  /// The newest views, newest first, with their clouds.
  std::vector<ViewRecord> views;
};

/// Everything taught, as of one point in time (KnowledgeStore::LoadContents).
struct KnowledgeContents {
  std::vector<ViewRecord> views;
  std::vector<AffordanceRecord> affordance_instances;
  std::vector<GraspRecord> grasp_templates;
  /// The id of the last change of the change log in that point in time
  /// (0 for none): what a replica rebuilt from these contents has applied.
  int64_t last_change = 0;
};

/// Which clouds KnowledgeStore::LoadContents decodes: an export wants
/// them all; rebuilding the learners only the grasp templates'.
struct ContentsOptions {
  bool view_clouds = true;
  bool affordance_clouds = true;
  bool grasp_clouds = true;
};

/// What one change of the change log did. Every change that alters what
/// the learners answer, or who may ask, is one row, written in the
/// transaction of the change itself, with an id that increases in the
/// order the changes were committed (docs/fleet.md "Replication").
enum class ChangeKind {
  /// A view added to `name` (its category); `ref_id` is the view's id.
  kView,
  /// Category `name` deleted with its views.
  kDeleteCategory,
  /// An affordance instance of `name`; `ref_id` is its id.
  kAffordanceInstance,
  /// A grasp template of `name`; `ref_id` is its id.
  kGraspTemplate,
  /// Token `name` created, replaced or deleted.
  kToken,
  /// Setting `name` put.
  kSetting,
};

/// The stored name of `kind` ("view", "delete_category",
/// "affordance_instance", "grasp_template", "token", "setting"), and back
/// (DataLoss for another name).
const char* ChangeKindName(ChangeKind kind);
StatusOr<ChangeKind> ParseChangeKind(const std::string& name);

struct ChangeRecord {
  int64_t id = 0;
  ChangeKind kind = ChangeKind::kView;
  /// The row the change added (kView, kAffordanceInstance, kGraspTemplate),
  /// otherwise 0.
  int64_t ref_id = 0;
  std::string name;
};

/// Changes after some id, with the rows they added that are still stored
/// (a later change may have deleted one: a view of a category deleted
/// since is not among them). KnowledgeStore::LoadChanges.
struct ChangeBatch {
  /// By increasing id.
  std::vector<ChangeRecord> changes;
  /// Without their clouds.
  std::vector<ViewRecord> views;
  /// Without their clouds.
  std::vector<AffordanceRecord> affordance_instances;
  /// With their clouds (a template is made from its cloud).
  std::vector<GraspRecord> grasp_templates;
};

struct AddViewResult {
  int64_t view_id = 0;
  /// True if the view's category did not exist before.
  bool created_category = false;
};

class KnowledgeStore {
 public:
  virtual ~KnowledgeStore() = default;

  /// Adds a view to its category, creating the category if new.
  /// InvalidArgument for a cloud that cannot be stored.
  virtual StatusOr<AddViewResult> AddView(const NewView& view,
                                          const std::string& actor) = 0;
  /// Deletes a category and all its views; returns how many views went.
  /// NotFound if there is no such category.
  virtual StatusOr<size_t> DeleteCategory(const std::string& name,
                                          const std::string& actor) = 0;
  virtual StatusOr<int64_t> AddAffordanceInstance(
      const NewAffordanceInstance& instance, const std::string& actor) = 0;
  virtual StatusOr<int64_t> AddGraspTemplate(const NewGraspTemplate& grasp,
                                             const std::string& actor) = 0;
  /// All of `batch` or nothing, with one audit row.
  virtual StatusOr<ImportIds> Import(const ImportBatch& batch,
                                     const std::string& actor) = 0;

  /// Views by increasing id (the order they were taught), optionally of one
  /// category only and without decoding the clouds. DataLoss for stored
  /// bytes that do not decode.
  virtual StatusOr<std::vector<ViewRecord>> LoadViews(
      bool with_clouds,
      const std::optional<std::string>& category = std::nullopt) const = 0;
  virtual StatusOr<std::vector<AffordanceRecord>> LoadAffordanceInstances(
      bool with_clouds) const = 0;
  virtual StatusOr<std::vector<GraspRecord>> LoadGraspTemplates(
      bool with_clouds) const = 0;

  /// The `limit` newest views of `category` (newest first, with clouds)
  /// and how many it has. A store that can reads and decodes only those
  /// (both stores do); this default loads all the category's views.
  /// DataLoss as LoadViews. @pre limit > 0.
  virtual StatusOr<NewestViews> LoadNewestViews(const std::string& category,
                                                size_t limit) const {
    ASSIGN_OR_RETURN(std::vector<ViewRecord> all,
                     LoadViews(/*with_clouds=*/true, category));
    NewestViews page;
    page.total = all.size();
    for (size_t i = all.size(); i > 0 && page.views.size() < limit; --i) {
      page.views.push_back(std::move(all[i - 1]));
    }
    return page;
  }
  /// Every view, affordance instance and grasp template with its cloud, by
  /// increasing id, all as of one point in time, read without holding up
  /// writes: a change committed while it reads is not in it and is not
  /// delayed by it (the SQLite store reads a file database through a
  /// connection of its own, in one read transaction; an in-memory one,
  /// which has no other connection, holds writes until done; the
  /// PostgreSQL store reads through a connection of its own in one
  /// REPEATABLE READ transaction). Stores that
  /// cannot answer Unimplemented: the caller then reads with the Load
  /// calls above while it keeps writes out itself. DataLoss as LoadViews.
  virtual StatusOr<KnowledgeContents> LoadContents(
      const ContentsOptions& options) const {
    (void)options;
    return UnimplementedError("this store cannot read a point in time");
  }
  StatusOr<KnowledgeContents> LoadContents() const {
    return LoadContents(ContentsOptions());
  }

  /// The changes with id > after_id, oldest first, at most `limit`, with
  /// the rows they added, all as of one point in time. A process that
  /// applies them in id order to learners rebuilt from LoadContents (from
  /// its last_change on) has the learners of every other process that did
  /// the same: the replicas of one database (server/replication.h).
  /// DataLoss for rows that do not decode. @pre limit > 0.
  virtual StatusOr<ChangeBatch> LoadChanges(int64_t after_id,
                                            size_t limit) const = 0;
  /// The id of the newest change (0 for none).
  virtual StatusOr<int64_t> LastChange() const = 0;
  /// The id of the last change committed through this object (0 before the
  /// first): a caller that serialises its own writes reads it after each.
  virtual int64_t LastCommittedChange() const = 0;
  /// Blocks until a change may have been committed by another process
  /// since the last call, or `timeout_ms` passed: the PostgreSQL store
  /// listens for the notification every change sends at commit (on a
  /// connection of its own, opened at the first call and again after it is
  /// lost). OK in both cases (a caller then reads LoadChanges);
  /// Unavailable while the database cannot be reached (after waiting up to
  /// `timeout_ms`, so that a caller may loop); Unimplemented for a store
  /// only one process serves (SQLite, whose file is locked).
  virtual Status WaitForChanges(int timeout_ms) {
    (void)timeout_ms;
    return UnimplementedError("this store serves one process");
  }

  /// Inserts or replaces the token of that name; replacing revokes the
  /// secret it had. FailedPrecondition (nothing changes) if
  /// `token.token_sha256` is a revoked secret: a revoked secret is never a
  /// token again.
  virtual Status PutToken(const TokenRecord& token,
                          const std::string& actor) = 0;
  /// Deletes the token and revokes its secret. NotFound if there is no
  /// token of that name.
  virtual Status DeleteToken(const std::string& name,
                             const std::string& actor) = 0;
  virtual StatusOr<std::vector<TokenRecord>> LoadTokens() const = 0;
  /// A number that changes, in the same transaction, with every change of
  /// the tokens, whichever process makes it: a process that serves the
  /// database beside others reads it to learn when to LoadTokens again.
  /// Stores that cannot tell answer Unimplemented (they serve one process).
  virtual StatusOr<int64_t> TokensGeneration() const {
    return UnimplementedError("this store does not count token changes");
  }

  /// The revoked secrets, by name, then by when they were revoked. Stores
  /// that cannot list them answer Unimplemented.
  virtual StatusOr<std::vector<RevokedToken>> LoadRevokedTokens() const {
    return UnimplementedError("this store cannot list its revoked secrets");
  }

  virtual StatusOr<std::optional<std::string>> GetSetting(
      const std::string& key) const = 0;
  virtual Status PutSetting(const std::string& key, const std::string& value,
                            const std::string& actor) = 0;
  /// Every setting, by key: what a copy of the knowledge base takes along
  /// (storage/copy_knowledge.h). Stores that cannot list them answer
  /// Unimplemented.
  virtual StatusOr<std::vector<Setting>> LoadSettings() const {
    return UnimplementedError("this store cannot list its settings");
  }

  /// Audit rows with id > after_id, oldest first, at most `limit`.
  virtual StatusOr<std::vector<AuditEntry>> LoadAudit(int64_t after_id,
                                                      size_t limit) const = 0;
  /// Audit rows with id < before_id (all when nullopt), newest first, at
  /// most `limit`: pages of the log backwards (the web console). Stores that
  /// do not support it answer Unimplemented.
  virtual StatusOr<std::vector<AuditEntry>> LoadAuditNewest(
      std::optional<int64_t> before_id, size_t limit) const {
    (void)before_id;
    (void)limit;
    return UnimplementedError("this store cannot page the audit log");
  }
  virtual StatusOr<KnowledgeCounts> Counts() const = 0;
  /// "ok", or what the check found: SQLite's PRAGMA integrity_check; for
  /// PostgreSQL, the schema version and a read of every table
  /// (storage/postgres_store.h).
  virtual StatusOr<std::string> IntegrityCheck() const = 0;
};

}  // namespace engram::storage

#endif  // ENGRAM_STORAGE_KNOWLEDGE_STORE_H_
