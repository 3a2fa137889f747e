// The knowledge bundle: a whole knowledge base as one JSON document
// ("engram-knowledge", version 1; docs/api.md "Export"), the wire form of
// GET /v1/export and POST /v1/import and of `engram knowledge export`.
//
// A bundle carries the raw clouds of every taught view, affordance instance
// and grasp template with their provenance; descriptors and templates are
// never carried, because the importing knowledge base recomputes them with
// its own parameters. This file is the codec only: encoding stored records,
// and decoding a bundle into records to store, naming any bad field by its
// JSON pointer. What the knowledge base computes from each decoded entry
// (descriptors, templates) it does in the hooks, which DecodeBundle calls
// in bundle order with the entry's pointer, so that a bundle is refused at
// its first bad entry whatever is wrong with it. Pure: thread-safe.
#ifndef ENGRAM_SERVER_KNOWLEDGE_BUNDLE_H_
#define ENGRAM_SERVER_KNOWLEDGE_BUNDLE_H_

#include <functional>
#include <string>
#include <vector>

#include "api/cloud.h"
#include "api/json_fields.h"
#include "common/status.h"
#include "perception/good.h"
#include "perception/pose.h"
#include "server/knowledge_results.h"
#include "storage/knowledge_store.h"

namespace engram::server::wire {

inline constexpr const char* kBundleFormat = "engram-knowledge";
inline constexpr int kBundleVersion = 1;

/// The bundle of an export; its GOOD is written for information only.
api::Json EncodeBundle(const KnowledgeExport& knowledge);

/// Called once per decoded entry, with the entry's JSON pointer
/// ("/views/3"); a non-OK Status refuses the bundle as it is.
struct BundleHooks {
  std::function<Status(storage::NewView&, const std::string& pointer)> view;
  std::function<Status(storage::NewAffordanceInstance&,
                       const std::string& pointer)>
      instance;
  std::function<Status(storage::NewGraspTemplate&, const perception::Pose& X_WG,
                       const std::string& pointer)>
      grasp;
};

/// The records of `bundle`, each cloud within `limits`. InvalidArgument
/// naming the field for a malformed bundle (another format or version, an
/// unknown field, a bad name, "Unknown" as an affordance, provenance over
/// 256 bytes, a bad cloud or pose), or the first error of a hook.
StatusOr<storage::ImportBatch> DecodeBundle(const api::Json& bundle,
                                            const api::CloudLimits& limits,
                                            const BundleHooks& hooks);

}  // namespace engram::server::wire

#endif  // ENGRAM_SERVER_KNOWLEDGE_BUNDLE_H_
