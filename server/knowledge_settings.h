// The settings of a knowledge base that shape its answers, stored in it
// (the settings table, through the change log) when it is created, so that
// a restart or another replica of the same database answers alike:
//
//   good.bins, good.sign_rule        the GOOD descriptor (its stored
//                                    descriptors were computed with them)
//   category.count_mode, category.scaled_mass
//                                    the category model's counts
//   affordance.unknown_rule, affordance.unknown_threshold,
//   affordance.relative_threshold    the affordance memory's Unknown rule
//
// An existing knowledge base keeps its own: a setting the caller did not
// choose (ServiceOptions::chosen) takes the stored value; one it chose
// that differs from the stored value is refused, naming the setting and
// both values. A setting the knowledge base lacks (one made before it was
// stored) is stored with the configured value.
#ifndef ENGRAM_SERVER_KNOWLEDGE_SETTINGS_H_
#define ENGRAM_SERVER_KNOWLEDGE_SETTINGS_H_

#include "common/status.h"
#include "server/knowledge_service.h"
#include "storage/knowledge_store.h"

namespace engram::server {

/// `options` with the knowledge base's stored settings, storing those it
/// lacks. FailedPrecondition for a chosen setting that disagrees with the
/// stored one; DataLoss for a stored value that does not parse; the
/// store's errors.
StatusOr<ServiceOptions> SettingsOfKnowledgeBase(storage::KnowledgeStore* store,
                                                 const ServiceOptions& options);

}  // namespace engram::server

#endif  // ENGRAM_SERVER_KNOWLEDGE_SETTINGS_H_
