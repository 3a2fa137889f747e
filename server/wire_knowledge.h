// The wire layer's answers of the knowledge use cases: from the domain
// results of server/knowledge_results.h to the answer bodies of docs/api.md
// (through the api/ wire types where they exist, so that the C++ client
// parses what the server writes with the same codecs).
// Pure functions: thread-safe.
#ifndef ENGRAM_SERVER_WIRE_KNOWLEDGE_H_
#define ENGRAM_SERVER_WIRE_KNOWLEDGE_H_

#include <string>
#include <vector>

#include "api/json_fields.h"
#include "api/messages.h"
#include "perception/pose.h"
#include "server/knowledge_results.h"
#include "server/knowledge_service.h"
#include "storage/knowledge_store.h"

namespace engram::server::wire {

api::Vec3 ToVec3(const Eigen::Vector3d& v);
api::WirePose ToWire(const perception::Pose& X_WG);
api::GraspCandidateWire ToWire(const models::GraspCandidate& candidate);
api::AffordanceWire ToWire(const AffordanceResult& affordance);
/// The top scores of a recognition, posterior descending.
std::vector<api::ScoreWire> ToWire(
    const std::vector<models::CategoryScore>& scores);

api::RecognizeResponse ToWire(const Recognition& r);
api::TeachViewResponse ToWire(const TeachViewResult& r);
api::TeachAffordanceResponse ToWire(const AffordanceTeachResult& r);
api::TeachGraspResponse ToWire(const GraspTeachResult& r);
api::PlanGraspResponse ToWire(const GraspPlanResult& r);
api::CategoryList ToWire(const CategoryCounts& r);

/// GET /v1/categories/{name}: {"name", "views", "corrections",
/// "view_list"}.
api::Json ToJson(const CategoryDetail& r);
/// GET /v1/categories/{name}/views: each view's cloud as xyz32 base64.
api::Json ToJson(const ViewPage& r);
/// DELETE /v1/categories/{name}: {"deleted", "views_removed"}.
api::Json DeletedCategoryJson(const std::string& name, size_t views_removed);
/// GET /v1/audit: {"entries", "next_before"}; an entry's detail as the JSON
/// it holds (as a string when it is not JSON).
api::Json ToJson(const AuditPage& r);
/// GET /v1/affordances.
api::Json ToJson(const AffordanceCounts& r);
/// GET /v1/grasps: {"grasps": [...]}.
api::Json GraspListJson(const std::vector<storage::GraspRecord>& grasps);
/// POST /v1/import: what was added.
api::Json ToJson(const ImportCounts& r);
/// /v1/info's "parameters": descriptor and learner parameters, limits.
api::Json ParametersJson(const ServiceOptions& options);

}  // namespace engram::server::wire

#endif  // ENGRAM_SERVER_WIRE_KNOWLEDGE_H_
