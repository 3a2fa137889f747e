// The wire layer of the scene routes (docs/api.md "Scenes and tracked
// objects"): from a scene request's body to a SceneInput, from a teaching
// action's body to its domain input, and from the scene use cases' answers
// (server/scene_results.h) to the api/ wire types. The errors of decoding
// are attached here, in the order the answers have always had: content
// type, body, then the robot's name ("/robot"), except for a scene, whose
// robot is checked before its body. Pure functions: thread-safe.
#ifndef ENGRAM_SERVER_WIRE_SCENE_H_
#define ENGRAM_SERVER_WIRE_SCENE_H_

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "api/cloud.h"
#include "api/json_fields.h"
#include "api/scene_messages.h"
#include "common/status.h"
#include "models/grasp_memory.h"
#include "perception/pose.h"
#include "server/http_request.h"
#include "server/scene_results.h"

namespace engram::server::wire {

/// The {robot} path parameter (the first); InvalidArgument "/robot: ..."
/// for a name api::ValidateName refuses.
StatusOr<std::string> RobotParam(const HttpRequest& request);

/// A scene request decoded, with what decoding cost (the answer reports
/// it): thread CPU and wall milliseconds.
struct DecodedScene {
  SceneInput input;
  double decode_ms = 0;
  double wall_ms = 0;
};
/// The body of POST /v1/robots/{robot}/scenes: api::ParseSceneRequestBody,
/// then the cloud (a PCD parsed with the server's reader, an organized
/// layout checked against it), then the sensor pose. InvalidArgument naming
/// the field, ResourceExhausted beyond limits.max_points.
StatusOr<DecodedScene> DecodeSceneBody(std::string_view body,
                                       const api::CloudLimits& limits);
/// The same for a request: its content type, then RobotParam, then the
/// body.
StatusOr<DecodedScene> DecodeScene(const HttpRequest& request,
                                   const api::CloudLimits& limits);
/// The scene answer, with `decoded`'s cost added to its timings (decode,
/// and total).
api::SceneResponse ToWire(const SceneResult& result,
                          const DecodedScene& decoded);

/// GET .../scene's `after` query parameter, a frame number; nullopt when
/// absent, InvalidArgument "/after: ..." otherwise.
StatusOr<std::optional<int64_t>> AfterParam(const HttpRequest& request);

/// The {track_id} path parameter (the second): the route admits 1 to 18
/// digits only, so it cannot overflow.
int64_t TrackIdParam(const HttpRequest& request);

/// The epoch a by-TrackID request sends back: the query parameter `epoch`,
/// or the body's "epoch" field when `body` is given (a POST); nullopt when
/// neither is there. InvalidArgument "/epoch: ..." for a malformed one or
/// for both given and different.
StatusOr<std::optional<std::string>> EpochParam(const HttpRequest& request,
                                                const api::Json* body);

/// The teaching actions on one tracked object, POST
/// /v1/robots/{robot}/objects/{track_id}/...: the body (content type, JSON,
/// fields; names are validated there), then the robot, then the epoch
/// (EpochParam).
struct TrackCategoryInput {
  std::string robot;
  int64_t track_id = 0;
  std::string category;
  bool correction = false;
  std::optional<std::string> epoch;
};
StatusOr<TrackCategoryInput> DecodeTrackCategory(const HttpRequest& request);
struct TrackRecognizeInput {
  std::string robot;
  int64_t track_id = 0;
  int top = 5;
  std::optional<std::string> epoch;
};
StatusOr<TrackRecognizeInput> DecodeTrackRecognize(const HttpRequest& request);
struct TrackAffordanceInput {
  std::string robot;
  int64_t track_id = 0;
  std::string affordance;
  std::optional<std::string> epoch;
};
StatusOr<TrackAffordanceInput> DecodeTrackAffordance(
    const HttpRequest& request);
struct TrackGraspInput {
  std::string robot;
  int64_t track_id = 0;
  std::string affordance;
  /// In the frame of the robot's scene cloud.
  perception::Pose X_WG;
  std::optional<std::string> epoch;
};
StatusOr<TrackGraspInput> DecodeTrackGrasp(const HttpRequest& request);
struct TrackPlanInput {
  std::string robot;
  int64_t track_id = 0;
  std::optional<std::string> affordance;
  std::optional<models::Workspace> workspace;
  std::optional<std::string> epoch;
};
StatusOr<TrackPlanInput> DecodeTrackPlan(const HttpRequest& request);

api::SceneObjectWire ToWire(const ObjectSnapshot& object);
api::ObjectListResponse ToWire(const ObjectList& list);
api::RobotSummaryWire ToWire(const RobotSummary& robot);
std::vector<api::RobotSummaryWire> ToWire(
    const std::vector<RobotSummary>& robots);
/// GET .../scene: {"frame", "encoding": "xyzrgb32", "count", "data"}, grey
/// (200, 200, 200) where the scene has no colours.
api::Json ToJson(const DisplayScene& scene);

}  // namespace engram::server::wire

#endif  // ENGRAM_SERVER_WIRE_SCENE_H_
