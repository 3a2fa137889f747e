// The request and answer bodies of engram's HTTP API (docs/api.md), as plain
// structs with JSON codecs shared by the server and the C++ client.
//
// Parse* functions read what a client sent or a server answered and return
// InvalidArgument naming the field (a JSON pointer) for anything malformed;
// ToJson functions write the canonical form. Poses are
// {"position": [x, y, z], "orientation": [qx, qy, qz, qw]} (ROS order), in
// the frame of the request's cloud. Names of categories and affordances are
// identifiers (ValidateName). Pure functions: thread-safe.
#ifndef ENGRAM_API_MESSAGES_H_
#define ENGRAM_API_MESSAGES_H_

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "api/cloud.h"
#include "api/json_fields.h"
#include "common/status.h"

namespace engram::api {

/// Category, affordance, robot and token names by the rule of
/// common/names.h (IsValidName): InvalidArgument "<pointer>: ..." saying
/// what is wrong (which character) otherwise.
Status ValidateName(std::string_view name, const std::string& pointer);

/// "Unknown" is the affordance memory's answer, never a taught label.
inline constexpr const char* kUnknown = "Unknown";

using Vec3 = std::array<double, 3>;

struct WirePose {
  Vec3 position{0, 0, 0};
  /// Unit quaternion in ROS order (x, y, z, w).
  std::array<double, 4> orientation{0, 0, 0, 1};
};
/// InvalidArgument for non-finite values or a quaternion whose norm is off
/// by more than 1e-3 (then it is normalised).
StatusOr<WirePose> ParsePose(const Json& v, const std::string& pointer);
Json ToJson(const WirePose& pose);

/// A unit-length up direction; InvalidArgument if zero or non-finite.
StatusOr<std::optional<Vec3>> ParseOptionalNormal(const Json& obj,
                                                  std::string_view key,
                                                  const std::string& pointer);

// ---- requests ----

/// POST /v1/categories/{name}/views (teach-category, correct-category).
struct TeachViewRequest {
  WireCloud cloud;
  /// The view corrects a wrong answer of ask-category.
  bool correction = false;
};
StatusOr<TeachViewRequest> ParseTeachViewRequest(const Json& body,
                                                 const CloudLimits& limits);
Json ToJson(const TeachViewRequest& r, CloudEncoding encoding);

/// POST /v1/recognize (ask-category).
struct RecognizeRequest {
  WireCloud cloud;
  /// Up direction of the table in the cloud's frame (affordance path);
  /// +z when absent.
  std::optional<Vec3> table_normal;
  /// How many categories to list in `scores` (1..100, default 5).
  int top = 5;
};
StatusOr<RecognizeRequest> ParseRecognizeRequest(const Json& body,
                                                 const CloudLimits& limits);
Json ToJson(const RecognizeRequest& r, CloudEncoding encoding);

/// POST /v1/affordances/{name}/views (teach-affordance).
struct TeachAffordanceRequest {
  WireCloud cloud;
  std::optional<Vec3> table_normal;
};
StatusOr<TeachAffordanceRequest> ParseTeachAffordanceRequest(
    const Json& body, const CloudLimits& limits);
Json ToJson(const TeachAffordanceRequest& r, CloudEncoding encoding);

/// POST /v1/grasps (teach-grasp).
struct TeachGraspRequest {
  WireCloud cloud;
  std::string affordance;
  /// X_WG: the end-effector pose that grasps the object, in the cloud's
  /// frame.
  WirePose pose;
  std::optional<Vec3> table_normal;
};
StatusOr<TeachGraspRequest> ParseTeachGraspRequest(const Json& body,
                                                   const CloudLimits& limits);
Json ToJson(const TeachGraspRequest& r, CloudEncoding encoding);

struct WireWorkspace {
  std::optional<Vec3> base;
  double max_reach = 0.0;
  std::optional<Vec3> box_min;
  std::optional<Vec3> box_max;
};

/// POST /v1/grasps/plan (grasp).
struct PlanGraspRequest {
  WireCloud cloud;
  std::optional<Vec3> table_normal;
  /// Use these templates instead of recognising the affordance.
  std::optional<std::string> affordance;
  std::optional<WireWorkspace> workspace;
};
StatusOr<PlanGraspRequest> ParsePlanGraspRequest(const Json& body,
                                                 const CloudLimits& limits);
Json ToJson(const PlanGraspRequest& r, CloudEncoding encoding);

/// POST /v1/tokens (admin).
struct CreateTokenRequest {
  std::string name;
  std::string role;
  /// The robots the token may act as ("robots", optional); empty: any.
  std::vector<std::string> robots;
};
StatusOr<CreateTokenRequest> ParseCreateTokenRequest(const Json& body);

// ---- answers ----

struct TeachViewResponse {
  int64_t view_id = 0;
  std::string category;
  bool correction = false;
  bool created_category = false;
  /// The category's views after this one.
  uint64_t category_views = 0;
};
Json ToJson(const TeachViewResponse& r);
StatusOr<TeachViewResponse> ParseTeachViewResponse(const Json& v);

struct ScoreWire {
  std::string category;
  double posterior = 0;
  double log_likelihood = 0;
};

struct AffordanceWire {
  /// The affordance, or "Unknown".
  std::string name = kUnknown;
  bool known = false;
  /// Distance to the nearest stored instance (absent when there is none).
  std::optional<double> distance;
  std::optional<int64_t> nearest_instance;
};

struct ObjectWire {
  /// Box centre and dimensions in the cloud's frame, metres.
  Vec3 box_center{0, 0, 0};
  Vec3 box_dimensions{0, 0, 0};
  uint64_t points = 0;
};

struct RecognizeResponse {
  /// The recognised category, or "Unknown" for none of the taught ones;
  /// absent when nothing has been taught yet.
  std::optional<std::string> category;
  /// Why there is no category (empty otherwise).
  std::string reason;
  /// Whether `category` is a taught one (false for Unknown and before
  /// anything is taught).
  bool known = false;
  /// The best category, also when Unknown.
  std::optional<std::string> nearest;
  /// The probability that `category` is right.
  std::optional<double> confidence;
  /// The open-set rule's score (Unknown above its threshold).
  std::optional<double> novelty;
  /// The top categories, posterior descending.
  std::vector<ScoreWire> scores;
  AffordanceWire affordance;
  ObjectWire object;
  std::string frame;
};
Json ToJson(const RecognizeResponse& r);
StatusOr<RecognizeResponse> ParseRecognizeResponse(const Json& v);

struct TeachAffordanceResponse {
  int64_t instance_id = 0;
  std::string affordance;
  uint64_t affordance_instances = 0;
};
Json ToJson(const TeachAffordanceResponse& r);
StatusOr<TeachAffordanceResponse> ParseTeachAffordanceResponse(const Json& v);

struct TeachGraspResponse {
  int64_t template_id = 0;
  std::string affordance;
  /// The key point found on the object, in the cloud's frame.
  Vec3 key_point{0, 0, 0};
  double radius = 0;
};
Json ToJson(const TeachGraspResponse& r);
StatusOr<TeachGraspResponse> ParseTeachGraspResponse(const Json& v);

struct GraspCandidateWire {
  WirePose pose;
  Vec3 key_point{0, 0, 0};
  int64_t template_id = 0;
  /// Mahalanobis distance: lower is better.
  double score = 0;
};

struct PlanGraspResponse {
  bool found = false;
  /// Why there is no grasp ("no grasp template for affordance 'x'; teach
  /// one"), empty when found.
  std::string reason;
  /// The affordance whose templates were used.
  AffordanceWire affordance;
  std::optional<GraspCandidateWire> grasp;
  std::vector<GraspCandidateWire> alternatives;
  std::string frame;
};
Json ToJson(const PlanGraspResponse& r);
StatusOr<PlanGraspResponse> ParsePlanGraspResponse(const Json& v);

struct CategorySummary {
  std::string name;
  uint64_t views = 0;
  uint64_t corrections = 0;
};
struct CategoryList {
  std::vector<CategorySummary> categories;
  uint64_t total_views = 0;
};
Json ToJson(const CategoryList& r);
StatusOr<CategoryList> ParseCategoryList(const Json& v);

}  // namespace engram::api

#endif  // ENGRAM_API_MESSAGES_H_
