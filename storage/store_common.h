// What the knowledge stores (storage/sqlite_store.cc,
// storage/postgres_store.cc) share above their databases, so that both
// answer alike: the columns each record is read from and how a row becomes
// a record, the audit row each change writes with it, the errors the
// contract names, a token's robots as stored, and the provenance a store
// fills in. Private to the storage/ .cc files. Pure functions: thread-safe.
#ifndef ENGRAM_STORAGE_STORE_COMMON_H_
#define ENGRAM_STORAGE_STORE_COMMON_H_

#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "common/status.h"
#include "perception/point_cloud.h"
#include "storage/cloud_blob.h"
#include "storage/knowledge_store.h"

namespace engram::storage::internal {

/// The stores' on_cloud_decode option: called with the table and row id of
/// each stored cloud just before it is decoded.
using DecodeHook = std::function<void(const char* table, int64_t id)>;

/// Calls `hook` (when set), then decodes `blob`. DataLoss for bytes that do
/// not decode.
StatusOr<perception::PointCloud> DecodeStoredCloud(const char* table,
                                                   int64_t id,
                                                   const std::string& blob,
                                                   const DecodeHook& hook);

/// `given`, or the store's clock when the caller left it empty.
inline std::string Stamp(const std::string& given,
                         const std::function<std::string()>& clock) {
  return given.empty() ? clock() : given;
}
/// `given`, or the acting principal when the caller left it empty.
inline std::string Who(const std::string& given, const std::string& actor) {
  return given.empty() ? actor : given;
}

// The columns each record is read from, in the order the *FromRow
// functions read them. A Row has Int(col), Double(col), Text(col) and
// Blob(col); Int of a boolean column is 0 or 1.

/// Of `views v JOIN categories c ON c.id = v.category_id`.
inline constexpr const char* kViewColumns =
    "v.id, c.name, v.cloud, v.point_count, v.descriptor, v.points_used, "
    "v.frame, v.correction, v.taught_by, v.taught_at";
/// Of affordance_instances.
inline constexpr const char* kAffordanceColumns =
    "id, affordance, cloud, point_count, table_normal_x, table_normal_y, "
    "table_normal_z, descriptor, frame, taught_by, taught_at";
/// Of grasp_templates.
inline constexpr const char* kGraspColumns =
    "id, affordance, cloud, point_count, table_normal_x, table_normal_y, "
    "table_normal_z, x, y, z, qx, qy, qz, qw, frame, taught_by, taught_at";
/// Of tokens.
inline constexpr const char* kTokenColumns =
    "name, role, token_sha256, created_at, created_by, robots";
/// Of audit_log.
inline constexpr const char* kAuditColumns =
    "id, at, actor, action, subject, detail";

/// A token's robots as stored: names joined by commas, and back.
std::string JoinRobots(const std::vector<std::string>& robots);
std::vector<std::string> SplitRobots(const std::string& stored);

template <typename Row>
Eigen::Vector3d Vec3FromRow(const Row& row, int col) {
  return Eigen::Vector3d(row.Double(col), row.Double(col + 1),
                         row.Double(col + 2));
}

/// DataLoss for a cloud or descriptor that does not decode.
template <typename Row>
StatusOr<ViewRecord> ViewFromRow(const Row& row, bool with_clouds,
                                 const DecodeHook& hook) {
  ViewRecord r;
  r.id = row.Int(0);
  r.category = row.Text(1);
  if (with_clouds) {
    ASSIGN_OR_RETURN(r.cloud,
                     DecodeStoredCloud("views", r.id, row.Blob(2), hook));
  }
  r.point_count = static_cast<size_t>(row.Int(3));
  ASSIGN_OR_RETURN(r.descriptor, DecodeFloatBlob(row.Blob(4)));
  r.points_used = static_cast<size_t>(row.Int(5));
  r.frame = row.Text(6);
  r.correction = row.Int(7) != 0;
  r.provenance = {row.Text(8), row.Text(9)};
  return r;
}

template <typename Row>
StatusOr<AffordanceRecord> AffordanceFromRow(const Row& row, bool with_clouds,
                                             const DecodeHook& hook) {
  AffordanceRecord r;
  r.id = row.Int(0);
  r.affordance = row.Text(1);
  if (with_clouds) {
    ASSIGN_OR_RETURN(r.cloud, DecodeStoredCloud("affordance_instances", r.id,
                                                row.Blob(2), hook));
  }
  r.point_count = static_cast<size_t>(row.Int(3));
  r.table_normal = Vec3FromRow(row, 4);
  ASSIGN_OR_RETURN(r.descriptor, DecodeFloatBlob(row.Blob(7)));
  r.frame = row.Text(8);
  r.provenance = {row.Text(9), row.Text(10)};
  return r;
}

template <typename Row>
StatusOr<GraspRecord> GraspFromRow(const Row& row, bool with_clouds,
                                   const DecodeHook& hook) {
  GraspRecord r;
  r.id = row.Int(0);
  r.affordance = row.Text(1);
  if (with_clouds) {
    ASSIGN_OR_RETURN(
        r.cloud, DecodeStoredCloud("grasp_templates", r.id, row.Blob(2), hook));
  }
  r.point_count = static_cast<size_t>(row.Int(3));
  r.table_normal = Vec3FromRow(row, 4);
  r.p_WG = Vec3FromRow(row, 7);
  r.R_WG = Eigen::Quaterniond(row.Double(13), row.Double(10), row.Double(11),
                              row.Double(12));
  r.frame = row.Text(14);
  r.provenance = {row.Text(15), row.Text(16)};
  return r;
}

/// Of change_log.
inline constexpr const char* kChangeColumns = "id, kind, ref_id, name";

/// DataLoss for a kind this binary does not know.
template <typename Row>
StatusOr<ChangeRecord> ChangeFromRow(const Row& row) {
  ChangeRecord r;
  r.id = row.Int(0);
  ASSIGN_OR_RETURN(r.kind, ParseChangeKind(row.Text(1)));
  r.ref_id = row.Int(2);
  r.name = row.Text(3);
  return r;
}

/// Whether `batch` has a change of `kind`.
inline bool Has(const ChangeBatch& batch, ChangeKind kind) {
  for (const ChangeRecord& c : batch.changes) {
    if (c.kind == kind) return true;
  }
  return false;
}

/// The WHERE clause of the rows of `table` (views v, affordance_instances,
/// grasp_templates) that the changes with id in (`$1`, `$2`] (`?1`, `?2` in
/// SQLite: `p1`, `p2`) added, by increasing id.
std::string AddedByChanges(const char* id_column, ChangeKind kind,
                           const char* p1, const char* p2);

template <typename Row>
TokenRecord TokenFromRow(const Row& row) {
  return {row.Text(0), row.Text(1), row.Text(2),
          row.Text(3), row.Text(4), SplitRobots(row.Text(5))};
}

template <typename Row>
AuditEntry AuditFromRow(const Row& row) {
  return {row.Int(0),  row.Text(1), row.Text(2),
          row.Text(3), row.Text(4), row.Text(5)};
}

/// The query of Counts: one row of the counts CountsFromRow reads.
/// `is_correction` is the dialect's test of views.correction ("correction = 1"
/// in SQLite).
std::string CountsQuery(const char* is_correction);

template <typename Row>
KnowledgeCounts CountsFromRow(const Row& row) {
  KnowledgeCounts c;
  c.categories = static_cast<size_t>(row.Int(0));
  c.views = static_cast<size_t>(row.Int(1));
  c.corrections = static_cast<size_t>(row.Int(2));
  c.affordance_instances = static_cast<size_t>(row.Int(3));
  c.grasp_templates = static_cast<size_t>(row.Int(4));
  c.tokens = static_cast<size_t>(row.Int(5));
  c.audit_entries = static_cast<size_t>(row.Int(6));
  return c;
}

/// The audit row of one change: AuditEntry less its id, time and actor.
struct AuditRow {
  std::string action;
  std::string subject;
  /// A JSON object.
  std::string detail;
};

AuditRow TeachViewAudit(const NewView& view, const AddViewResult& result);
AuditRow DeleteCategoryAudit(const std::string& name, size_t views_removed);
AuditRow TeachAffordanceAudit(const NewAffordanceInstance& instance,
                              int64_t id);
AuditRow TeachGraspAudit(const NewGraspTemplate& grasp, int64_t id);
AuditRow ImportAudit(const ImportBatch& batch, size_t new_categories);
AuditRow PutTokenAudit(const TokenRecord& token);
AuditRow DeleteTokenAudit(const std::string& name);
AuditRow PutSettingAudit(const std::string& key, const std::string& value);

/// The errors of the contract (storage/knowledge_store.h).
Status NoSuchCategory(const std::string& name);
Status NoSuchToken(const std::string& name);
/// PutToken of `token_name` whose secret token `revoked_name` had.
Status RevokedSecret(const std::string& token_name,
                     const std::string& revoked_name);

/// How a store adds each kind of row of an import, inside its transaction.
struct BatchInserters {
  std::function<StatusOr<AddViewResult>(const NewView&)> view;
  std::function<StatusOr<int64_t>(const NewAffordanceInstance&)> affordance;
  std::function<StatusOr<int64_t>(const NewGraspTemplate&)> grasp;
};

/// Adds every row of `batch` in order; the ids, and in `new_categories` how
/// many views made a new category. The first error stops it (the caller
/// rolls back).
StatusOr<ImportIds> InsertBatch(const ImportBatch& batch,
                                const BatchInserters& insert,
                                size_t* new_categories);

}  // namespace engram::storage::internal

#endif  // ENGRAM_STORAGE_STORE_COMMON_H_
