// The scene API's bodies (docs/api.md "Scenes and tracked objects"): a
// robot posts what its camera sees, engram answers the objects on the table
// with their TrackIDs, and every teaching action can then name an object by
// its TrackID.
//
// A scene cloud is a cloud of api/cloud.h plus, for organized clouds from
// an RGB-D camera, "width" and "height" (width * height points, row-major);
// the binary encodings (xyz32, xyzrgb32) and PCD files of an organized
// cloud keep their NaN points (no return) so that point indices are pixel
// indices. JSON points must be finite (JSON has no NaN).
// Pure functions: thread-safe. No PCL, no Eigen (shared with clients).
#ifndef ENGRAM_API_SCENE_MESSAGES_H_
#define ENGRAM_API_SCENE_MESSAGES_H_

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "api/cloud.h"
#include "api/json_fields.h"
#include "api/messages.h"
#include "common/status.h"

namespace engram::api {

struct SceneCloudWire {
  /// The cloud as api::DecodeCloud reads it, except that binary encodings
  /// may hold non-finite points.
  WireCloud cloud;
  /// Organized layout: width * height == points (0 and 1: unorganized).
  uint32_t width = 0;
  uint32_t height = 1;
  /// Only from ParseSceneRequestBody, for xyz32 and xyzrgb32: the decoded
  /// and checked bytes (float32 x y z, then r g b with floats_rgb, per
  /// point), and cloud.points and cloud.colors stay empty: a 640x480 scene
  /// skips a 7 MB copy.
  std::string floats;
  bool floats_rgb = false;

  /// Points in `floats` if any, else in `cloud`.
  size_t point_count() const;
  /// Whether point i (< point_count()) has finite coordinates.
  bool PointIsFinite(size_t i) const;
};

/// POST /v1/robots/{robot}/scenes.
struct SceneRequest {
  SceneCloudWire cloud;
  /// X_WS: the sensor in the world, when known (gives the up direction).
  std::optional<WirePose> sensor_pose;
  /// The table's up direction in the cloud's frame, when known.
  std::optional<Vec3> table_normal;
  /// Where the sensor was, in the cloud's frame, for a cloud that is not in
  /// the sensor's own frame (a robot's base frame); unset: the origin.
  std::optional<Vec3> viewpoint;
  /// Answer each object's point indices into the request's cloud.
  bool include_indices = false;
};
/// InvalidArgument naming the field for anything malformed: the cloud's
/// errors as api::DecodeCloud; "/cloud/width" when width * height is not
/// the point count or only one of them is given; a PCD's own layout is
/// used when the request gives none. ResourceExhausted beyond max_points.
StatusOr<SceneRequest> ParseSceneRequest(const Json& body,
                                         const CloudLimits& limits);
/// ParseJson(body, JsonValueBudget(limits)) then ParseSceneRequest, with the
/// same errors, faster on big binary clouds: long base64 strings are set
/// aside while the rest of the body is parsed, and binary points are kept
/// as `floats` (see SceneCloudWire).
StatusOr<SceneRequest> ParseSceneRequestBody(std::string_view body,
                                             const CloudLimits& limits);
/// The request body with the cloud in `encoding` (kPoints needs finite
/// points).
Json ToJson(const SceneRequest& r, CloudEncoding encoding);

struct BoxWire {
  Vec3 center{0, 0, 0};
  Vec3 dimensions{0, 0, 0};
  /// R_SB in ROS order (x, y, z, w): the box axes in the cloud's frame.
  std::array<double, 4> orientation{0, 0, 0, 1};
};

/// One tracked object of a robot's working memory.
struct SceneObjectWire {
  int64_t track_id = 0;
  BoxWire box;
  uint64_t points = 0;
  /// Latest recognition ("Unknown" for none of the taught categories);
  /// absent before anything is taught.
  std::optional<std::string> category;
  std::optional<bool> known;
  std::optional<std::string> nearest;
  /// The probability that `category` is right.
  std::optional<double> confidence;
  /// The naive Bayes posterior of `nearest` (not a calibrated probability).
  std::optional<double> posterior;
  std::vector<ScoreWire> scores;
  /// The affordance, "Unknown", or absent when not recognised.
  std::optional<std::string> affordance;
  int64_t first_frame = 0;
  int64_t last_frame = 0;
  int missed = 0;
  /// Indices into the request's cloud (only with include_indices).
  std::optional<std::vector<int64_t>> indices;
  /// The epoch of the robot's working memory (docs/fleet.md): only in the
  /// answer for one object, GET .../objects/{track_id}; optional on parse.
  std::optional<std::string> epoch;
};
Json ToJson(const SceneObjectWire& o);
StatusOr<SceneObjectWire> ParseSceneObject(const Json& v,
                                           const std::string& pointer);

struct TableWire {
  Vec3 normal{0, 0, 1};
  Vec3 point{0, 0, 0};
};

/// Server-side milliseconds per stage of one scene request.
struct SceneTimingWire {
  double decode = 0, filter = 0, plane = 0, clusters = 0, descriptors = 0,
         recognition = 0, total = 0;
};

struct SceneResponse {
  std::string robot;
  /// The epoch of the robot's working memory, whose TrackIDs these are; a
  /// by-TrackID request may send it back (ParseTrackEpoch). Optional on
  /// parse (empty when absent).
  std::string epoch;
  int64_t frame = 0;
  std::optional<TableWire> table;
  std::vector<SceneObjectWire> objects;
  SceneTimingWire timing_ms;
};
Json ToJson(const SceneResponse& r);
StatusOr<SceneResponse> ParseSceneResponse(const Json& v);

/// GET /v1/robots/{robot}/objects.
struct ObjectListResponse {
  std::string robot;
  /// As SceneResponse::epoch.
  std::string epoch;
  int64_t frame = 0;
  std::vector<SceneObjectWire> objects;
};
Json ToJson(const ObjectListResponse& r);
StatusOr<ObjectListResponse> ParseObjectListResponse(const Json& v);

/// One entry of GET /v1/robots.
struct RobotSummaryWire {
  std::string robot;
  int64_t frames = 0;
  uint64_t objects = 0;
  /// RFC 3339 UTC time of the latest scene.
  std::string updated;
};
/// GET /v1/robots/{robot}.
Json ToJson(const RobotSummaryWire& robot);
/// GET /v1/robots: {"robots": [...]}.
Json ToJson(const std::vector<RobotSummaryWire>& robots);
/// The client's side of GET /v1/robots/{robot}; InvalidArgument naming the
/// field.
StatusOr<RobotSummaryWire> ParseRobotSummary(const Json& body);

/// The epoch a by-TrackID request sends back (body field "epoch", or the
/// query parameter of the same name): nullopt when absent; InvalidArgument
/// "/epoch: ..." unless it is a string of 1 to 64 letters, digits, '.' and
/// '-'. Every Parse*Track*Request below accepts the field beside its own.
StatusOr<std::optional<std::string>> ParseTrackEpoch(const Json& body);
/// The same check for the value of the query parameter.
Status ValidateTrackEpoch(std::string_view epoch);

/// POST .../objects/{track_id}/category.
struct TrackCategoryRequest {
  std::string category;
  bool correction = false;
};
StatusOr<TrackCategoryRequest> ParseTrackCategoryRequest(const Json& body);

/// POST .../objects/{track_id}/affordance.
StatusOr<std::string> ParseTrackAffordanceRequest(const Json& body);

/// POST .../objects/{track_id}/grasps (teach-grasp).
struct TrackGraspRequest {
  WirePose pose;
  std::string affordance;
};
StatusOr<TrackGraspRequest> ParseTrackGraspRequest(const Json& body);

/// POST .../objects/{track_id}/grasps/plan.
struct TrackPlanRequest {
  std::optional<std::string> affordance;
  std::optional<WireWorkspace> workspace;
};
StatusOr<TrackPlanRequest> ParseTrackPlanRequest(const Json& body);

/// POST .../objects/{track_id}/recognize: an empty object (or "top").
StatusOr<int> ParseTrackRecognizeRequest(const Json& body);

}  // namespace engram::api

#endif  // ENGRAM_API_SCENE_MESSAGES_H_
