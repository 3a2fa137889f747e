#include "storage/copy_knowledge.h"

#include <utility>
#include <vector>

namespace engram::storage {
namespace {

// "3 views, 1 setting": the non-zero counts of what a store holds.
std::string Held(const KnowledgeCounts& counts, size_t settings,
                 size_t revoked) {
  std::string out;
  const auto add = [&](size_t n, const char* what) {
    if (n == 0) return;
    if (!out.empty()) out += ", ";
    out += std::to_string(n) + " " + what;
  };
  add(counts.categories, "categories");
  add(counts.views, "views");
  add(counts.affordance_instances, "affordance instances");
  add(counts.grasp_templates, "grasp templates");
  add(counts.tokens, "tokens");
  add(revoked, "revoked secrets");
  add(settings, "settings");
  return out;
}

ImportBatch AsBatch(KnowledgeContents contents) {
  ImportBatch batch;
  for (ViewRecord& v : contents.views) {
    NewView n;
    n.category = std::move(v.category);
    n.cloud = std::move(v.cloud);
    n.descriptor = std::move(v.descriptor);
    n.points_used = v.points_used;
    n.frame = std::move(v.frame);
    n.correction = v.correction;
    n.provenance = std::move(v.provenance);
    batch.views.push_back(std::move(n));
  }
  for (AffordanceRecord& a : contents.affordance_instances) {
    NewAffordanceInstance n;
    n.affordance = std::move(a.affordance);
    n.cloud = std::move(a.cloud);
    n.table_normal = a.table_normal;
    n.descriptor = std::move(a.descriptor);
    n.frame = std::move(a.frame);
    n.provenance = std::move(a.provenance);
    batch.affordance_instances.push_back(std::move(n));
  }
  for (GraspRecord& g : contents.grasp_templates) {
    NewGraspTemplate n;
    n.affordance = std::move(g.affordance);
    n.cloud = std::move(g.cloud);
    n.table_normal = g.table_normal;
    n.p_WG = g.p_WG;
    n.R_WG = g.R_WG;
    n.frame = std::move(g.frame);
    n.provenance = std::move(g.provenance);
    batch.grasp_templates.push_back(std::move(n));
  }
  return batch;
}

}  // namespace

StatusOr<CopyCounts> CopyKnowledge(const KnowledgeStore& from,
                                   KnowledgeStore& to,
                                   const std::string& actor) {
  ASSIGN_OR_RETURN(const KnowledgeCounts held, to.Counts());
  ASSIGN_OR_RETURN(const std::vector<Setting> held_settings, to.LoadSettings());
  ASSIGN_OR_RETURN(const std::vector<RevokedToken> held_revoked,
                   to.LoadRevokedTokens());
  const std::string what =
      Held(held, held_settings.size(), held_revoked.size());
  if (!what.empty()) {
    return FailedPreconditionError(
        "the destination is not empty (" + what +
        "): copy into a new knowledge base, or an empty database");
  }

  ASSIGN_OR_RETURN(KnowledgeContents contents, from.LoadContents());
  ASSIGN_OR_RETURN(const std::vector<Setting> settings, from.LoadSettings());
  ASSIGN_OR_RETURN(const std::vector<TokenRecord> tokens, from.LoadTokens());
  ASSIGN_OR_RETURN(const std::vector<RevokedToken> revoked,
                   from.LoadRevokedTokens());

  CopyCounts counts;
  for (const Setting& s : settings) {
    RETURN_IF_ERROR(to.PutSetting(s.key, s.value, actor));
  }
  counts.settings = settings.size();

  counts.views = contents.views.size();
  counts.affordance_instances = contents.affordance_instances.size();
  counts.grasp_templates = contents.grasp_templates.size();
  if (counts.views + counts.affordance_instances + counts.grasp_templates > 0) {
    std::vector<int64_t> view_ids, instance_ids, grasp_ids;
    for (const ViewRecord& v : contents.views) view_ids.push_back(v.id);
    for (const AffordanceRecord& a : contents.affordance_instances) {
      instance_ids.push_back(a.id);
    }
    for (const GraspRecord& g : contents.grasp_templates) {
      grasp_ids.push_back(g.id);
    }
    ASSIGN_OR_RETURN(const ImportIds ids,
                     to.Import(AsBatch(std::move(contents)), actor));
    counts.ids_kept = view_ids == ids.view_ids &&
                      instance_ids == ids.affordance_instance_ids &&
                      grasp_ids == ids.grasp_template_ids;
  }

  // A revoked secret is refused as a token by both stores for good: put as
  // a token and deleted, it is revoked in `to` too. Before the live tokens,
  // which may have the names the revoked ones had.
  for (const RevokedToken& r : revoked) {
    RETURN_IF_ERROR(
        to.PutToken({r.name, "reader", r.token_sha256, "", actor, {}}, actor));
    RETURN_IF_ERROR(to.DeleteToken(r.name, actor));
  }
  counts.revoked_tokens = revoked.size();
  for (const TokenRecord& t : tokens) RETURN_IF_ERROR(to.PutToken(t, actor));
  counts.tokens = tokens.size();
  return counts;
}

}  // namespace engram::storage
