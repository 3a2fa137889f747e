// The knowledge use cases over HTTP: teach, ask, grasp, and the transfer of
// the whole knowledge base (docs/api.md "Endpoints").
#include "api/messages.h"
#include "server/routes.h"
#include "server/wire.h"

namespace engram::server {
namespace {

using api::RouteId;

}  // namespace

void AddKnowledgeHandlers(const RouteContext& c, HandlerMap* handlers) {
  KnowledgeService* knowledge = c.knowledge;
  const HandlerAdder add(handlers);

  add(RouteId::kRecognize,
      [knowledge](const HttpRequest& req, const Principal&) -> StatusOr<Reply> {
        ASSIGN_OR_RETURN(wire::RecognizeInput in,
                         wire::DecodeRecognize(req, knowledge->limits()));
        ASSIGN_OR_RETURN(api::RecognizeResponse out,
                         knowledge->Recognize(in.view.cloud, in.view.frame,
                                              in.view.table_normal, in.top));
        return JsonReply(SuccessStatus(RouteId::kRecognize), api::ToJson(out));
      });
  add(RouteId::kListCategories,
      [knowledge](const HttpRequest&, const Principal&) -> StatusOr<Reply> {
        return JsonReply(SuccessStatus(RouteId::kListCategories),
                         api::ToJson(knowledge->ListCategories()));
      });
  add(RouteId::kTeachView,
      [knowledge](const HttpRequest& req,
                  const Principal& who) -> StatusOr<Reply> {
        ASSIGN_OR_RETURN(wire::TeachViewInput in,
                         wire::DecodeTeachView(req, knowledge->limits()));
        ASSIGN_OR_RETURN(
            api::TeachViewResponse out,
            knowledge->TeachView(in.category, in.view.cloud, in.view.frame,
                                 in.correction, who.name));
        return JsonReply(SuccessStatus(RouteId::kTeachView), api::ToJson(out));
      });
  add(RouteId::kCategoryViews,
      [knowledge](const HttpRequest& req, const Principal&) -> StatusOr<Reply> {
        ASSIGN_OR_RETURN(const size_t limit,
                         wire::CountParam(req, "limit", 3, 50));
        ASSIGN_OR_RETURN(const size_t points,
                         wire::CountParam(req, "points", 2000, 20000));
        ASSIGN_OR_RETURN(api::Json out,
                         knowledge->CategoryViews(req.param(0), limit, points));
        return JsonReply(SuccessStatus(RouteId::kCategoryViews), out);
      });
  add(RouteId::kGetCategory,
      [knowledge](const HttpRequest& req, const Principal&) -> StatusOr<Reply> {
        ASSIGN_OR_RETURN(api::Json out, knowledge->GetCategory(req.param(0)));
        return JsonReply(SuccessStatus(RouteId::kGetCategory), out);
      });
  add(RouteId::kDeleteCategory,
      [knowledge](const HttpRequest& req,
                  const Principal& who) -> StatusOr<Reply> {
        const std::string& name = req.param(0);
        ASSIGN_OR_RETURN(const size_t removed,
                         knowledge->DeleteCategory(name, who.name));
        return JsonReply(SuccessStatus(RouteId::kDeleteCategory),
                         {{"deleted", name}, {"views_removed", removed}});
      });
  add(RouteId::kTeachAffordance,
      [knowledge](const HttpRequest& req,
                  const Principal& who) -> StatusOr<Reply> {
        ASSIGN_OR_RETURN(wire::TeachAffordanceInput in,
                         wire::DecodeTeachAffordance(req, knowledge->limits()));
        ASSIGN_OR_RETURN(api::TeachAffordanceResponse out,
                         knowledge->TeachAffordance(
                             in.affordance, in.view.cloud, in.view.frame,
                             in.view.table_normal, who.name));
        return JsonReply(SuccessStatus(RouteId::kTeachAffordance),
                         api::ToJson(out));
      });
  add(RouteId::kListAffordances,
      [knowledge](const HttpRequest&, const Principal&) -> StatusOr<Reply> {
        return JsonReply(SuccessStatus(RouteId::kListAffordances),
                         knowledge->ListAffordances());
      });
  add(RouteId::kPlanGrasp,
      [knowledge](const HttpRequest& req, const Principal&) -> StatusOr<Reply> {
        ASSIGN_OR_RETURN(wire::PlanGraspInput in,
                         wire::DecodePlanGrasp(req, knowledge->limits()));
        ASSIGN_OR_RETURN(api::PlanGraspResponse out,
                         knowledge->PlanGrasp(in.view.cloud, in.view.frame,
                                              in.view.table_normal,
                                              in.affordance, in.workspace));
        return JsonReply(SuccessStatus(RouteId::kPlanGrasp), api::ToJson(out));
      });
  add(RouteId::kTeachGrasp,
      [knowledge](const HttpRequest& req,
                  const Principal& who) -> StatusOr<Reply> {
        ASSIGN_OR_RETURN(wire::TeachGraspInput in,
                         wire::DecodeTeachGrasp(req, knowledge->limits()));
        ASSIGN_OR_RETURN(
            api::TeachGraspResponse out,
            knowledge->TeachGrasp(in.affordance, in.view.cloud, in.view.frame,
                                  in.view.table_normal, in.X_WG, who.name));
        return JsonReply(SuccessStatus(RouteId::kTeachGrasp), api::ToJson(out));
      });
  add(RouteId::kListGrasps,
      [knowledge](const HttpRequest&, const Principal&) -> StatusOr<Reply> {
        ASSIGN_OR_RETURN(api::Json out, knowledge->ListGrasps());
        return JsonReply(SuccessStatus(RouteId::kListGrasps), out);
      });
  add(RouteId::kExport,
      [knowledge](const HttpRequest&, const Principal&) -> StatusOr<Reply> {
        ASSIGN_OR_RETURN(api::Json out, knowledge->Export());
        return JsonReply(SuccessStatus(RouteId::kExport), out);
      });
  add(RouteId::kImport,
      [knowledge](const HttpRequest& req,
                  const Principal& who) -> StatusOr<Reply> {
        ASSIGN_OR_RETURN(api::Json body, wire::JsonBody(req));
        ASSIGN_OR_RETURN(api::Json out, knowledge->Import(body, who.name));
        return JsonReply(SuccessStatus(RouteId::kImport), out);
      });
}

}  // namespace engram::server
