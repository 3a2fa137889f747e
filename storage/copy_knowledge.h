// Copying a knowledge base from one store to another, through the
// KnowledgeStore interface (`engram knowledge copy`): from a SQLite file to
// a PostgreSQL database when one knowledge base is to be served by several
// engramd, or back.
//
// What engramd rebuilds its answers from is copied as stored: each view
// with its cloud, descriptor, points used, frame, correction flag and
// provenance, each affordance instance and grasp template with its cloud,
// table normal, pose, frame and provenance, the settings (GOOD's
// parameters among them), the tokens (hashed secrets, roles, robots) and
// the revoked secrets, so that engramd started on the copy answers as it
// answered on the original. The audit log is not copied: the copy's begins
// with the copy.
#ifndef ENGRAM_STORAGE_COPY_KNOWLEDGE_H_
#define ENGRAM_STORAGE_COPY_KNOWLEDGE_H_

#include <cstddef>
#include <string>

#include "common/status.h"
#include "storage/knowledge_store.h"

namespace engram::storage {

/// What CopyKnowledge copied.
struct CopyCounts {
  size_t views = 0;
  size_t affordance_instances = 0;
  size_t grasp_templates = 0;
  size_t tokens = 0;
  size_t revoked_tokens = 0;
  size_t settings = 0;
  /// True when every view, affordance instance and grasp template has the
  /// id it had in the source. The destination numbers them in the source's
  /// order; a source with gaps in its ids (a category deleted, a write
  /// that failed on PostgreSQL) gets other ids, and the answers that name
  /// one (a grasp plan's template_id) name the new one.
  bool ids_kept = true;
};

/// Copies everything `from` holds (above) into `to`, which must hold
/// nothing: no category, view, affordance instance, grasp template, token,
/// revoked secret or setting (a database that engramd served has its
/// settings). FailedPrecondition naming what `to` holds otherwise, with
/// nothing written. The views, instances and templates go in one
/// transaction (KnowledgeStore::Import), the settings before them and the
/// tokens after; when a write fails, the error is returned and `to` may
/// hold part of the copy (copy into a new one again). A revoked secret is
/// written as a token put and deleted (its revocation gets the copy's time
/// and `actor`). The errors of both stores' calls otherwise.
StatusOr<CopyCounts> CopyKnowledge(const KnowledgeStore& from,
                                   KnowledgeStore& to,
                                   const std::string& actor);

}  // namespace engram::storage

#endif  // ENGRAM_STORAGE_COPY_KNOWLEDGE_H_
