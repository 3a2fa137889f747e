// Scenes and tracked objects over HTTP (docs/api.md "Scenes"): posting a
// scene is a robot's act, reading the world model anyone's, teaching by
// TrackID follows the teach endpoints, planning is a robot's. Posting and
// acting by TrackID is acting as the robot: a token bound to robots
// (MayActAs) may do it only as those.
#include <type_traits>

#include "server/routes.h"
#include "server/wire.h"
#include "server/wire_knowledge.h"
#include "server/wire_scene.h"

namespace engram::server {
namespace {

using api::RouteId;

// The change-log id of a teach's answer (X-Engram-Change); 0 for answers
// that change nothing.
template <typename T, typename = void>
struct ChangeOf {
  static int64_t Get(const T&) { return 0; }
};
template <typename T>
struct ChangeOf<T, std::void_t<decltype(T::change)>> {
  static int64_t Get(const T& t) { return t.change; }
};

// An action on one tracked object, POST
// /v1/robots/{robot}/objects/{track_id}/ACTION: the request is decoded by
// `decode`, then `act(input, principal)` gives a StatusOr of a domain
// answer, answered with the row's status and its wire form.
template <typename Input, typename Act>
Handler TrackAction(RouteId id, StatusOr<Input> (*decode)(const HttpRequest&),
                    Act act) {
  return [id, decode, act](const HttpRequest& req,
                           const Principal& who) -> StatusOr<Reply> {
    ASSIGN_OR_RETURN(Input in, decode(req));
    RETURN_IF_ERROR(MayActAs(who, in.robot));
    ASSIGN_OR_RETURN(auto out, wire::NameInput(act(in, who)));
    return JsonReply(SuccessStatus(id), api::ToJson(wire::ToWire(out)),
                     ChangeOf<decltype(out)>::Get(out));
  };
}

}  // namespace

void AddSceneHandlers(const RouteContext& c, HandlerMap* handlers) {
  SceneService* scenes = c.scenes;
  const api::CloudLimits limits = c.knowledge->limits();
  const HandlerAdder add(handlers);

  add(RouteId::kPostScene,
      [scenes, limits](const HttpRequest& req,
                       const Principal& who) -> StatusOr<Reply> {
        // Before the scene is decoded: a token bound to other robots costs
        // nothing.
        RETURN_IF_ERROR(MayActAs(who, req.param(0)));
        ASSIGN_OR_RETURN(wire::DecodedScene in, wire::DecodeScene(req, limits));
        ASSIGN_OR_RETURN(SceneResult out,
                         wire::NameInput(scenes->PostScene(
                             req.param(0), std::move(in.input))));
        return JsonReply(SuccessStatus(RouteId::kPostScene),
                         api::ToJson(wire::ToWire(out, in)));
      });
  add(RouteId::kListRobots,
      [scenes](const HttpRequest&, const Principal&) -> StatusOr<Reply> {
        return JsonReply(SuccessStatus(RouteId::kListRobots),
                         api::ToJson(wire::ToWire(scenes->ListRobots())));
      });
  add(RouteId::kGetRobot,
      [scenes](const HttpRequest& req, const Principal&) -> StatusOr<Reply> {
        ASSIGN_OR_RETURN(const std::string robot, wire::RobotParam(req));
        ASSIGN_OR_RETURN(RobotSummary out, scenes->GetRobot(robot));
        return JsonReply(SuccessStatus(RouteId::kGetRobot),
                         api::ToJson(wire::ToWire(out)));
      });
  add(RouteId::kListObjects,
      [scenes](const HttpRequest& req, const Principal&) -> StatusOr<Reply> {
        ASSIGN_OR_RETURN(const std::string robot, wire::RobotParam(req));
        ASSIGN_OR_RETURN(ObjectList out, scenes->ListObjects(robot));
        return JsonReply(SuccessStatus(RouteId::kListObjects),
                         api::ToJson(wire::ToWire(out)));
      });
  add(RouteId::kGetObject,
      [scenes](const HttpRequest& req, const Principal&) -> StatusOr<Reply> {
        ASSIGN_OR_RETURN(const std::string robot, wire::RobotParam(req));
        ASSIGN_OR_RETURN(const std::optional<std::string> epoch,
                         wire::EpochParam(req, nullptr));
        ASSIGN_OR_RETURN(
            ObjectSnapshot out,
            scenes->GetObject(robot, wire::TrackIdParam(req), epoch));
        return JsonReply(SuccessStatus(RouteId::kGetObject),
                         api::ToJson(wire::ToWire(out)));
      });
  add(RouteId::kLatestScene,
      [scenes](const HttpRequest& req, const Principal&) -> StatusOr<Reply> {
        ASSIGN_OR_RETURN(const std::optional<int64_t> after,
                         wire::AfterParam(req));
        ASSIGN_OR_RETURN(const std::string robot, wire::RobotParam(req));
        ASSIGN_OR_RETURN(std::shared_ptr<const DisplayScene> out,
                         scenes->LatestScene(robot, after));
        // 204: the caller has the latest frame already.
        if (!out) return Reply{204, "", kJsonContentType};
        return JsonReply(SuccessStatus(RouteId::kLatestScene),
                         wire::ToJson(*out));
      });
  add(RouteId::kTrackCategory,
      TrackAction(
          RouteId::kTrackCategory, wire::DecodeTrackCategory,
          [scenes](const wire::TrackCategoryInput& in, const Principal& who) {
            return scenes->TeachCategory(in.robot, in.track_id, in.category,
                                         in.correction, who.name, in.epoch);
          }));
  add(RouteId::kTrackRecognize,
      TrackAction(
          RouteId::kTrackRecognize, wire::DecodeTrackRecognize,
          [scenes](const wire::TrackRecognizeInput& in, const Principal&) {
            return scenes->Recognize(in.robot, in.track_id, in.top, in.epoch);
          }));
  add(RouteId::kTrackAffordance,
      TrackAction(
          RouteId::kTrackAffordance, wire::DecodeTrackAffordance,
          [scenes](const wire::TrackAffordanceInput& in, const Principal& who) {
            return scenes->TeachAffordance(in.robot, in.track_id, in.affordance,
                                           who.name, in.epoch);
          }));
  add(RouteId::kTrackPlanGrasp,
      TrackAction(RouteId::kTrackPlanGrasp, wire::DecodeTrackPlan,
                  [scenes](const wire::TrackPlanInput& in, const Principal&) {
                    return scenes->PlanGrasp(in.robot, in.track_id,
                                             in.affordance, in.workspace,
                                             in.epoch);
                  }));
  add(RouteId::kTrackGrasp,
      TrackAction(
          RouteId::kTrackGrasp, wire::DecodeTrackGrasp,
          [scenes](const wire::TrackGraspInput& in, const Principal& who) {
            return scenes->TeachGrasp(in.robot, in.track_id, in.affordance,
                                      in.X_WG, who.name, in.epoch);
          }));
}

}  // namespace engram::server
