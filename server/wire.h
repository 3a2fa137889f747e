// The wire layer: from a request to the domain values a use case takes,
// and from its domain answer to the answer's body.
//
// api/ decodes JSON into wire types (api/messages.h, api/scene_messages.h)
// and names a bad field by its JSON pointer; this layer then turns wire
// types into domain types (perception::PointCloud, Eigen vectors,
// perception::Pose, models::Workspace), so the services know nothing of
// JSON or HTTP. Every name a request carries is validated once, here or in
// the api/ decoders; the use cases take valid names as a precondition. The
// errors of decoding are attached here or in api/, in one order per
// request: path parameters, content type, body, cloud; when a use case
// rejects the cloud or pose it was given, NameInput puts the request's field
// in place of the input's name.
// This file decodes the knowledge requests; server/wire_knowledge.h
// encodes their answers, server/knowledge_bundle.h is the bundle's codec,
// server/wire_scene.h the scene routes' wire layer and server/wire_admin.h
// encodes the server's own answers (info, tokens).
// Pure functions: thread-safe.
#ifndef ENGRAM_SERVER_WIRE_H_
#define ENGRAM_SERVER_WIRE_H_

#include <Eigen/Core>
#include <optional>
#include <string>

#include "api/cloud.h"
#include "api/json_fields.h"
#include "api/messages.h"
#include "api/scene_messages.h"
#include "common/status.h"
#include "models/grasp_memory.h"
#include "perception/point_cloud.h"
#include "perception/pose.h"
#include "server/http_request.h"

namespace engram::server::wire {

/// The body parsed as JSON, with at most `max_values` values (the default
/// fits every request without a cloud). InvalidArgument when the
/// Content-Type is not application/json (naming the type sent) or the body
/// is not JSON; ResourceExhausted "body: more than N JSON values" (413), the
/// parse stopped there.
StatusOr<api::Json> JsonBody(const HttpRequest& request,
                             size_t max_values = api::kJsonValuesBesideClouds);
/// An import's bundle (server/knowledge_bundle.h), as JsonBody with room for
/// api::JsonValueBudget(limits) and one value every 8 bytes of the body: an
/// exported bundle (xyz32 clouds) has fewer, and a bundle of JSON points
/// may hold a cloud of max_points rows beyond that.
StatusOr<api::Json> BundleBody(const HttpRequest& request,
                               const api::CloudLimits& limits);
/// Whether the Content-Type is application/json (parameters allowed).
bool HasJsonContentType(std::string_view content_type);

/// A use case's error about one of its inputs ("cloud: ...", "pose: ...";
/// server/knowledge_results.h) as the field of the request that carried it
/// ("/cloud: ...", "/pose: ..."); any other status unchanged.
Status NameInput(const Status& status);
template <typename T>
StatusOr<T> NameInput(StatusOr<T> value) {
  if (!value.ok()) return NameInput(value.status());
  return value;
}

/// The {name} path parameter (the first); InvalidArgument "/name: ..." for a
/// name api::ValidateName refuses.
StatusOr<std::string> NameParam(const HttpRequest& request);

/// A `name` query parameter in 1..max, or `fallback` when absent;
/// InvalidArgument "/<name>: expected a number in 1..max" otherwise.
StatusOr<size_t> CountParam(const HttpRequest& request, const char* name,
                            size_t fallback, size_t max);

Eigen::Vector3d ToVector(const api::Vec3& v);
/// The table's up direction, +z when the request gives none.
Eigen::Vector3d TableNormal(const std::optional<api::Vec3>& normal);
/// X_WG of a wire pose; InvalidArgument "/pose/orientation: ..." for a
/// quaternion that is not unit.
StatusOr<perception::Pose> ToPose(const api::WirePose& pose);
/// InvalidArgument "/workspace...: ..." for a workspace ValidateWorkspace
/// refuses.
StatusOr<models::Workspace> ToWorkspace(const api::WireWorkspace& workspace);

/// A view of an object as the use cases take it.
struct ObjectView {
  perception::PointCloud cloud;
  std::string frame;
  Eigen::Vector3d table_normal = Eigen::Vector3d::UnitZ();
};

struct RecognizeInput {
  ObjectView view;
  int top = 5;
};
struct TeachViewInput {
  std::string category;
  ObjectView view;
  bool correction = false;
};
struct TeachAffordanceInput {
  std::string affordance;
  ObjectView view;
};
struct TeachGraspInput {
  std::string affordance;
  ObjectView view;
  perception::Pose X_WG;
};
struct PlanGraspInput {
  ObjectView view;
  std::optional<std::string> affordance;
  std::optional<models::Workspace> workspace;
};

// The cloud-carrying use cases. The name, when the path carries one, is
// `request.param(0)` and validated first ("/name"); names in the body are
// validated by the api/ decoders; a taught affordance named "Unknown" is
// refused after the body ("/name").
StatusOr<RecognizeInput> DecodeRecognize(const HttpRequest& request,
                                         const api::CloudLimits& limits);
StatusOr<TeachViewInput> DecodeTeachView(const HttpRequest& request,
                                         const api::CloudLimits& limits);
StatusOr<TeachAffordanceInput> DecodeTeachAffordance(
    const HttpRequest& request, const api::CloudLimits& limits);
StatusOr<TeachGraspInput> DecodeTeachGrasp(const HttpRequest& request,
                                           const api::CloudLimits& limits);
StatusOr<PlanGraspInput> DecodePlanGrasp(const HttpRequest& request,
                                         const api::CloudLimits& limits);

}  // namespace engram::server::wire

#endif  // ENGRAM_SERVER_WIRE_H_
