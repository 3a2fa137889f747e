// Scenes and tracked objects over HTTP (docs/api.md "Scenes"): posting a
// scene is a robot's act, reading the world model anyone's, teaching by
// TrackID follows the teach endpoints, planning is a robot's.
#include "api/scene_messages.h"
#include "server/routes.h"
#include "server/wire.h"
#include "server/wire_knowledge.h"

namespace engram::server {
namespace {

using api::RouteId;

// The {track_id} parameter: the route admits 1 to 18 digits only, so it
// cannot overflow.
int64_t TrackId(const HttpRequest& req) { return std::stoll(req.param(1)); }

// An action on one tracked object, POST
// /v1/robots/{robot}/objects/{track_id}/ACTION: the JSON body is parsed by
// `parse`, then `act(robot, track_id, request, principal)` gives a StatusOr
// of a response, answered with the row's status and its api::ToJson.
template <typename Request, typename Act>
Handler TrackAction(RouteId id, StatusOr<Request> (*parse)(const api::Json&),
                    Act act) {
  return [id, parse, act](const HttpRequest& req,
                          const Principal& who) -> StatusOr<Reply> {
    ASSIGN_OR_RETURN(api::Json body, wire::JsonBody(req));
    ASSIGN_OR_RETURN(Request r, parse(body));
    ASSIGN_OR_RETURN(auto out, act(req.param(0), TrackId(req), r, who));
    return JsonReply(SuccessStatus(id), api::ToJson(wire::ToWire(out)));
  };
}

}  // namespace

void AddSceneHandlers(const RouteContext& c, HandlerMap* handlers) {
  SceneService* scenes = c.scenes;
  const HandlerAdder add(handlers);

  add(RouteId::kPostScene,
      [scenes](const HttpRequest& req, const Principal&) -> StatusOr<Reply> {
        if (!wire::HasJsonContentType(req.content_type)) {
          RETURN_IF_ERROR(wire::JsonBody(req).status());
        }
        ASSIGN_OR_RETURN(api::SceneResponse out,
                         scenes->PostScene(req.param(0), req.body));
        return JsonReply(SuccessStatus(RouteId::kPostScene), api::ToJson(out));
      });
  add(RouteId::kListRobots,
      [scenes](const HttpRequest&, const Principal&) -> StatusOr<Reply> {
        return JsonReply(SuccessStatus(RouteId::kListRobots),
                         api::ToJson(scenes->ListRobots()));
      });
  add(RouteId::kGetRobot,
      [scenes](const HttpRequest& req, const Principal&) -> StatusOr<Reply> {
        ASSIGN_OR_RETURN(api::RobotSummaryWire out,
                         scenes->GetRobot(req.param(0)));
        return JsonReply(SuccessStatus(RouteId::kGetRobot), api::ToJson(out));
      });
  add(RouteId::kListObjects,
      [scenes](const HttpRequest& req, const Principal&) -> StatusOr<Reply> {
        ASSIGN_OR_RETURN(api::ObjectListResponse out,
                         scenes->ListObjects(req.param(0)));
        return JsonReply(SuccessStatus(RouteId::kListObjects),
                         api::ToJson(out));
      });
  add(RouteId::kGetObject,
      [scenes](const HttpRequest& req, const Principal&) -> StatusOr<Reply> {
        ASSIGN_OR_RETURN(api::SceneObjectWire out,
                         scenes->GetObject(req.param(0), TrackId(req)));
        return JsonReply(SuccessStatus(RouteId::kGetObject), api::ToJson(out));
      });
  add(RouteId::kLatestScene,
      [scenes](const HttpRequest& req, const Principal&) -> StatusOr<Reply> {
        std::optional<int64_t> after;
        if (std::optional<std::string> a = req.query_value("after")) {
          if (a->empty() || a->size() > 18 ||
              a->find_first_not_of("0123456789") != std::string::npos) {
            return InvalidArgumentError(
                "/after: expected a frame number, got '" + *a + "'");
          }
          after = std::stoll(*a);
        }
        ASSIGN_OR_RETURN(std::optional<api::Json> out,
                         scenes->LatestScene(req.param(0), after));
        // 204: the caller has the latest frame already.
        if (!out) return Reply{204, "", kJsonContentType};
        return JsonReply(SuccessStatus(RouteId::kLatestScene), *out);
      });
  add(RouteId::kTrackCategory,
      TrackAction(
          RouteId::kTrackCategory, api::ParseTrackCategoryRequest,
          [scenes](const std::string& robot, int64_t track_id,
                   const api::TrackCategoryRequest& r, const Principal& who) {
            return scenes->TeachCategory(robot, track_id, r.category,
                                         r.correction, who.name);
          }));
  add(RouteId::kTrackRecognize,
      TrackAction(RouteId::kTrackRecognize, api::ParseTrackRecognizeRequest,
                  [scenes](const std::string& robot, int64_t track_id,
                           const int& top, const Principal&) {
                    return scenes->Recognize(robot, track_id, top);
                  }));
  add(RouteId::kTrackAffordance,
      TrackAction(
          RouteId::kTrackAffordance, api::ParseTrackAffordanceRequest,
          [scenes](const std::string& robot, int64_t track_id,
                   const std::string& affordance, const Principal& who) {
            return scenes->TeachAffordance(robot, track_id, affordance,
                                           who.name);
          }));
  add(RouteId::kTrackPlanGrasp,
      TrackAction(
          RouteId::kTrackPlanGrasp, api::ParseTrackPlanRequest,
          [scenes](const std::string& robot, int64_t track_id,
                   const api::TrackPlanRequest& r,
                   const Principal&) -> StatusOr<GraspPlanResult> {
            std::optional<models::Workspace> workspace;
            if (r.workspace) {
              ASSIGN_OR_RETURN(workspace, wire::ToWorkspace(*r.workspace));
            }
            return scenes->PlanGrasp(robot, track_id, r.affordance, workspace);
          }));
  add(RouteId::kTrackGrasp,
      TrackAction(RouteId::kTrackGrasp, api::ParseTrackGraspRequest,
                  [scenes](const std::string& robot, int64_t track_id,
                           const api::TrackGraspRequest& r,
                           const Principal& who) -> StatusOr<GraspTeachResult> {
                    ASSIGN_OR_RETURN(const perception::Pose X_WG,
                                     wire::ToPose(r.pose));
                    return scenes->TeachGrasp(robot, track_id, r.affordance,
                                              X_WG, who.name);
                  }));
}

}  // namespace engram::server
