#include "storage/store_common.h"

#include <nlohmann/json.hpp>
#include <sstream>

namespace engram::storage {

namespace {
constexpr std::pair<ChangeKind, const char*> kChangeKinds[] = {
    {ChangeKind::kView, "view"},
    {ChangeKind::kDeleteCategory, "delete_category"},
    {ChangeKind::kAffordanceInstance, "affordance_instance"},
    {ChangeKind::kGraspTemplate, "grasp_template"},
    {ChangeKind::kToken, "token"},
    {ChangeKind::kSetting, "setting"},
};
}  // namespace

const char* ChangeKindName(ChangeKind kind) {
  for (const auto& [k, name] : kChangeKinds) {
    if (k == kind) return name;
  }
  return "view";
}

StatusOr<ChangeKind> ParseChangeKind(const std::string& name) {
  for (const auto& [k, n] : kChangeKinds) {
    if (name == n) return k;
  }
  return DataLossError("change_log: unknown kind '" + name + "'");
}

}  // namespace engram::storage

namespace engram::storage::internal {
namespace {

using nlohmann::json;

AuditRow Row(std::string action, std::string subject, const json& detail) {
  return {std::move(action), std::move(subject),
          detail.dump(-1, ' ', false, json::error_handler_t::replace)};
}

}  // namespace

StatusOr<perception::PointCloud> DecodeStoredCloud(const char* table,
                                                   int64_t id,
                                                   const std::string& blob,
                                                   const DecodeHook& hook) {
  if (hook) hook(table, id);
  return DecodeCloudBlob(blob);
}

std::string JoinRobots(const std::vector<std::string>& robots) {
  std::string out;
  for (const std::string& r : robots) out += (out.empty() ? "" : ",") + r;
  return out;
}

std::vector<std::string> SplitRobots(const std::string& stored) {
  std::vector<std::string> out;
  std::stringstream robots(stored);
  for (std::string r; std::getline(robots, r, ',');) {
    if (!r.empty()) out.push_back(r);
  }
  return out;
}

std::string CountsQuery(const char* is_correction) {
  return std::string(
             "SELECT (SELECT count(*) FROM categories), "
             "(SELECT count(*) FROM views), "
             "(SELECT count(*) FROM views WHERE ") +
         is_correction +
         "), (SELECT count(*) FROM affordance_instances), "
         "(SELECT count(*) FROM grasp_templates), "
         "(SELECT count(*) FROM tokens), "
         "(SELECT count(*) FROM audit_log)";
}

AuditRow TeachViewAudit(const NewView& view, const AddViewResult& result) {
  return Row("teach_view", view.category,
             json{{"view_id", result.view_id},
                  {"correction", view.correction},
                  {"points", view.cloud.size()},
                  {"frame", view.frame},
                  {"created_category", result.created_category}});
}

AuditRow DeleteCategoryAudit(const std::string& name, size_t views_removed) {
  return Row("delete_category", name, json{{"views_removed", views_removed}});
}

AuditRow TeachAffordanceAudit(const NewAffordanceInstance& instance,
                              int64_t id) {
  return Row("teach_affordance", instance.affordance,
             json{{"instance_id", id},
                  {"points", instance.cloud.size()},
                  {"frame", instance.frame}});
}

AuditRow TeachGraspAudit(const NewGraspTemplate& grasp, int64_t id) {
  return Row("teach_grasp", grasp.affordance,
             json{{"template_id", id},
                  {"points", grasp.cloud.size()},
                  {"frame", grasp.frame},
                  {"p_WG", {grasp.p_WG.x(), grasp.p_WG.y(), grasp.p_WG.z()}}});
}

AuditRow ImportAudit(const ImportBatch& batch, size_t new_categories) {
  return Row("import", "knowledge",
             json{{"views", batch.views.size()},
                  {"new_categories", new_categories},
                  {"affordance_instances", batch.affordance_instances.size()},
                  {"grasp_templates", batch.grasp_templates.size()}});
}

AuditRow PutTokenAudit(const TokenRecord& token) {
  return Row("put_token", token.name, json{{"role", token.role}});
}

AuditRow DeleteTokenAudit(const std::string& name) {
  return Row("delete_token", name, json::object());
}

AuditRow PutSettingAudit(const std::string& key, const std::string& value) {
  return Row("put_setting", key, json{{"value", value}});
}

std::string AddedByChanges(const char* id_column, ChangeKind kind,
                           const char* p1, const char* p2) {
  return std::string("WHERE ") + id_column +
         " IN (SELECT ref_id FROM change_log WHERE id > " + p1 +
         " AND id <= " + p2 + " AND kind = '" + ChangeKindName(kind) +
         "') ORDER BY " + id_column;
}

Status NoSuchCategory(const std::string& name) {
  return NotFoundError("no category named '" + name + "'");
}

Status NoSuchToken(const std::string& name) {
  return NotFoundError("no token named '" + name + "'");
}

Status RevokedSecret(const std::string& token_name,
                     const std::string& revoked_name) {
  return FailedPreconditionError("token '" + token_name +
                                 "': its secret was revoked (token '" +
                                 revoked_name + "')");
}

StatusOr<ImportIds> InsertBatch(const ImportBatch& batch,
                                const BatchInserters& insert,
                                size_t* new_categories) {
  ImportIds ids;
  *new_categories = 0;
  for (const NewView& v : batch.views) {
    ASSIGN_OR_RETURN(const AddViewResult r, insert.view(v));
    ids.view_ids.push_back(r.view_id);
    if (r.created_category) ++*new_categories;
  }
  for (const NewAffordanceInstance& a : batch.affordance_instances) {
    ASSIGN_OR_RETURN(const int64_t id, insert.affordance(a));
    ids.affordance_instance_ids.push_back(id);
  }
  for (const NewGraspTemplate& g : batch.grasp_templates) {
    ASSIGN_OR_RETURN(const int64_t id, insert.grasp(g));
    ids.grasp_template_ids.push_back(id);
  }
  return ids;
}

}  // namespace engram::storage::internal
