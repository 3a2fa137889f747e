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
// (descriptors, templates) it computes in KnowledgeService::PrepareImport,
// which DecodeBundle calls in bundle order. Thread-safe.
#ifndef ENGRAM_SERVER_KNOWLEDGE_BUNDLE_H_
#define ENGRAM_SERVER_KNOWLEDGE_BUNDLE_H_

#include <string>
#include <vector>

#include "api/cloud.h"
#include "api/json_fields.h"
#include "common/status.h"
#include "perception/good.h"
#include "perception/pose.h"
#include "server/knowledge_results.h"
#include "server/knowledge_service.h"
#include "storage/knowledge_store.h"

namespace engram::server::wire {

inline constexpr const char* kBundleFormat = "engram-knowledge";
inline constexpr int kBundleVersion = 1;

/// The bundle of an export; its GOOD is written for information only.
api::Json EncodeBundle(const KnowledgeExport& knowledge);

/// Decodes `bundle` entry by entry, each cloud within `limits`, and hands
/// each entry to `knowledge.PrepareImport` as soon as it is decoded, so
/// that the bundle is refused at its first bad entry whatever is wrong
/// with it. InvalidArgument naming the field for a malformed bundle
/// (another format or version, an unknown field, a bad name, "Unknown" as
/// an affordance, provenance over 256 bytes, a bad cloud or pose), or
/// PrepareImport's error named by the entry's cloud ("/views/3/cloud: ...")
/// or, for a grasp, the entry ("/grasp_templates/0: ...").
StatusOr<PendingImport> DecodeBundle(const api::Json& bundle,
                                     const api::CloudLimits& limits,
                                     const KnowledgeService& knowledge);

}  // namespace engram::server::wire

#endif  // ENGRAM_SERVER_KNOWLEDGE_BUNDLE_H_
