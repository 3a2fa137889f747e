// The knowledge use cases over HTTP: teach, ask, grasp, and the transfer of
// the whole knowledge base (docs/api.md "Endpoints").
#include "server/knowledge_bundle.h"
#include "server/routes.h"
#include "server/wire.h"
#include "server/wire_knowledge.h"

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
        ASSIGN_OR_RETURN(Recognition out, wire::NameInput(knowledge->Recognize(
                                              in.view.cloud, in.view.frame,
                                              in.view.table_normal, in.top)));
        return JsonReply(SuccessStatus(RouteId::kRecognize),
                         api::ToJson(wire::ToWire(out)));
      });
  add(RouteId::kListCategories,
      [knowledge](const HttpRequest&, const Principal&) -> StatusOr<Reply> {
        return JsonReply(
            SuccessStatus(RouteId::kListCategories),
            api::ToJson(wire::ToWire(knowledge->ListCategories())));
      });
  add(RouteId::kTeachView,
      [knowledge](const HttpRequest& req,
                  const Principal& who) -> StatusOr<Reply> {
        ASSIGN_OR_RETURN(wire::TeachViewInput in,
                         wire::DecodeTeachView(req, knowledge->limits()));
        ASSIGN_OR_RETURN(TeachViewResult out,
                         wire::NameInput(knowledge->TeachView(
                             in.category, in.view.cloud, in.view.frame,
                             in.correction, who.name)));
        return JsonReply(SuccessStatus(RouteId::kTeachView),
                         api::ToJson(wire::ToWire(out)), out.change);
      });
  add(RouteId::kCategoryViews,
      [knowledge](const HttpRequest& req, const Principal&) -> StatusOr<Reply> {
        ASSIGN_OR_RETURN(const size_t limit,
                         wire::CountParam(req, "limit", 3, 50));
        ASSIGN_OR_RETURN(const size_t points,
                         wire::CountParam(req, "points", 2000, 20000));
        ASSIGN_OR_RETURN(const std::string name, wire::NameParam(req));
        ASSIGN_OR_RETURN(ViewPage out,
                         knowledge->CategoryViews(name, limit, points));
        return JsonReply(SuccessStatus(RouteId::kCategoryViews),
                         wire::ToJson(out));
      });
  add(RouteId::kGetCategory,
      [knowledge](const HttpRequest& req, const Principal&) -> StatusOr<Reply> {
        ASSIGN_OR_RETURN(const std::string name, wire::NameParam(req));
        ASSIGN_OR_RETURN(CategoryDetail out, knowledge->GetCategory(name));
        return JsonReply(SuccessStatus(RouteId::kGetCategory),
                         wire::ToJson(out));
      });
  add(RouteId::kDeleteCategory,
      [knowledge](const HttpRequest& req,
                  const Principal& who) -> StatusOr<Reply> {
        ASSIGN_OR_RETURN(const std::string name, wire::NameParam(req));
        ASSIGN_OR_RETURN(const CategoryDeletion out,
                         knowledge->DeleteCategory(name, who.name));
        return JsonReply(SuccessStatus(RouteId::kDeleteCategory),
                         wire::DeletedCategoryJson(name, out.views_removed),
                         out.change);
      });
  add(RouteId::kTeachAffordance,
      [knowledge](const HttpRequest& req,
                  const Principal& who) -> StatusOr<Reply> {
        ASSIGN_OR_RETURN(wire::TeachAffordanceInput in,
                         wire::DecodeTeachAffordance(req, knowledge->limits()));
        ASSIGN_OR_RETURN(AffordanceTeachResult out,
                         wire::NameInput(knowledge->TeachAffordance(
                             in.affordance, in.view.cloud, in.view.frame,
                             in.view.table_normal, who.name)));
        return JsonReply(SuccessStatus(RouteId::kTeachAffordance),
                         api::ToJson(wire::ToWire(out)), out.change);
      });
  add(RouteId::kListAffordances,
      [knowledge](const HttpRequest&, const Principal&) -> StatusOr<Reply> {
        return JsonReply(SuccessStatus(RouteId::kListAffordances),
                         wire::ToJson(knowledge->ListAffordances()));
      });
  add(RouteId::kPlanGrasp,
      [knowledge](const HttpRequest& req, const Principal&) -> StatusOr<Reply> {
        ASSIGN_OR_RETURN(wire::PlanGraspInput in,
                         wire::DecodePlanGrasp(req, knowledge->limits()));
        ASSIGN_OR_RETURN(GraspPlanResult out,
                         wire::NameInput(knowledge->PlanGrasp(
                             in.view.cloud, in.view.frame, in.view.table_normal,
                             in.affordance, in.workspace)));
        return JsonReply(SuccessStatus(RouteId::kPlanGrasp),
                         api::ToJson(wire::ToWire(out)));
      });
  add(RouteId::kTeachGrasp,
      [knowledge](const HttpRequest& req,
                  const Principal& who) -> StatusOr<Reply> {
        ASSIGN_OR_RETURN(wire::TeachGraspInput in,
                         wire::DecodeTeachGrasp(req, knowledge->limits()));
        ASSIGN_OR_RETURN(GraspTeachResult out,
                         wire::NameInput(knowledge->TeachGrasp(
                             in.affordance, in.view.cloud, in.view.frame,
                             in.view.table_normal, in.X_WG, who.name)));
        return JsonReply(SuccessStatus(RouteId::kTeachGrasp),
                         api::ToJson(wire::ToWire(out)), out.change);
      });
  add(RouteId::kListGrasps,
      [knowledge](const HttpRequest&, const Principal&) -> StatusOr<Reply> {
        ASSIGN_OR_RETURN(std::vector<storage::GraspRecord> out,
                         knowledge->ListGrasps());
        return JsonReply(SuccessStatus(RouteId::kListGrasps),
                         wire::GraspListJson(out));
      });
  add(RouteId::kExport,
      [knowledge](const HttpRequest&, const Principal&) -> StatusOr<Reply> {
        ASSIGN_OR_RETURN(KnowledgeExport out, knowledge->Export());
        return JsonReply(SuccessStatus(RouteId::kExport),
                         wire::EncodeBundle(out));
      });
  add(RouteId::kImport,
      [knowledge](const HttpRequest& req,
                  const Principal& who) -> StatusOr<Reply> {
        ASSIGN_OR_RETURN(api::Json body,
                         wire::BundleBody(req, knowledge->limits()));
        ASSIGN_OR_RETURN(
            PendingImport in,
            wire::DecodeBundle(body, knowledge->limits(), *knowledge));
        ASSIGN_OR_RETURN(ImportCounts out,
                         knowledge->CommitImport(std::move(in), who.name));
        return JsonReply(SuccessStatus(RouteId::kImport), wire::ToJson(out),
                         out.change);
      });
}

}  // namespace engram::server
