#include "tools/local_knowledge.h"

#include <sys/stat.h>

#include <utility>
#include <vector>

#include "server/http_request.h"
#include "server/knowledge_bundle.h"
#include "server/wire.h"
#include "server/wire_knowledge.h"
#include "storage/open_store.h"

namespace engram::tools {
namespace {

// Who the audit log and the provenance of what is taught here name.
constexpr const char* kLocalActor = "engram-cli";

// The encoding the C++ client gives a cloud (tools/remote_command.cc's
// client options): float32, with colours when it has them.
api::CloudEncoding ClientEncoding(const api::WireCloud& cloud) {
  return cloud.colors.empty() ? api::CloudEncoding::kXyz32
                              : api::CloudEncoding::kXyzRgb32;
}

// A request of one route as the boundary hands it to a handler: `body` (as
// the client encodes it) and the route's path parameters. `text` keeps the
// body the request views.
server::HttpRequest Request(const api::Json& body,
                            std::vector<std::string> params,
                            std::string* text) {
  *text = body.dump();
  server::HttpRequest request;
  request.method = "POST";
  request.params = std::move(params);
  request.content_type = server::kJsonContentType;
  request.body = *text;
  return request;
}

}  // namespace

StatusOr<std::unique_ptr<LocalKnowledge>> LocalKnowledge::Open(
    const std::string& path, bool must_exist,
    const server::ServiceOptions& options) {
  // A PostgreSQL database exists or the connection fails: only a file can
  // be made by mistake.
  const bool postgres = storage::IsPostgresUri(path);
  struct stat st;
  if (must_exist && !postgres && ::stat(path.c_str(), &st) != 0) {
    return NotFoundError(path + ": no knowledge base (teach something first)");
  }
  StatusOr<std::unique_ptr<storage::KnowledgeStore>> store =
      storage::OpenStore(path);
  if (!store.ok()) {
    if (store.status().code() == StatusCode::kDataLoss && !postgres) {
      return DataLossError(store.status().message() +
                           " (--knowledge names an engram knowledge base, "
                           "a SQLite database such as k.db; the file is "
                           "left as it is)");
    }
    return store.status();
  }
  StatusOr<std::unique_ptr<server::KnowledgeService>> service =
      server::KnowledgeService::Open(store->get(), options);
  if (!service.ok()) {
    return service.status().WithContext(storage::DisplayedDb(path));
  }
  return std::unique_ptr<LocalKnowledge>(
      new LocalKnowledge(*std::move(store), *std::move(service)));
}

StatusOr<api::Json> LocalKnowledge::TeachView(
    const std::string& category, const api::TeachViewRequest& request) {
  std::string text;
  ASSIGN_OR_RETURN(
      server::wire::TeachViewInput in,
      server::wire::DecodeTeachView(
          Request(api::ToJson(request, ClientEncoding(request.cloud)),
                  {category}, &text),
          service_->limits()));
  ASSIGN_OR_RETURN(server::TeachViewResult out,
                   server::wire::NameInput(service_->TeachView(
                       in.category, in.view.cloud, in.view.frame, in.correction,
                       kLocalActor)));
  return api::ToJson(server::wire::ToWire(out));
}

StatusOr<api::Json> LocalKnowledge::Recognize(
    const api::RecognizeRequest& request) const {
  std::string text;
  ASSIGN_OR_RETURN(
      server::wire::RecognizeInput in,
      server::wire::DecodeRecognize(
          Request(api::ToJson(request, ClientEncoding(request.cloud)), {},
                  &text),
          service_->limits()));
  ASSIGN_OR_RETURN(
      server::Recognition out,
      server::wire::NameInput(service_->Recognize(
          in.view.cloud, in.view.frame, in.view.table_normal, in.top)));
  return api::ToJson(server::wire::ToWire(out));
}

StatusOr<api::Json> LocalKnowledge::TeachAffordance(
    const std::string& affordance, const api::TeachAffordanceRequest& request) {
  std::string text;
  ASSIGN_OR_RETURN(
      server::wire::TeachAffordanceInput in,
      server::wire::DecodeTeachAffordance(
          Request(api::ToJson(request, ClientEncoding(request.cloud)),
                  {affordance}, &text),
          service_->limits()));
  ASSIGN_OR_RETURN(server::AffordanceTeachResult out,
                   server::wire::NameInput(service_->TeachAffordance(
                       in.affordance, in.view.cloud, in.view.frame,
                       in.view.table_normal, kLocalActor)));
  return api::ToJson(server::wire::ToWire(out));
}

StatusOr<api::Json> LocalKnowledge::TeachGrasp(
    const api::TeachGraspRequest& request) {
  std::string text;
  ASSIGN_OR_RETURN(
      server::wire::TeachGraspInput in,
      server::wire::DecodeTeachGrasp(
          Request(api::ToJson(request, ClientEncoding(request.cloud)), {},
                  &text),
          service_->limits()));
  ASSIGN_OR_RETURN(server::GraspTeachResult out,
                   server::wire::NameInput(service_->TeachGrasp(
                       in.affordance, in.view.cloud, in.view.frame,
                       in.view.table_normal, in.X_WG, kLocalActor)));
  return api::ToJson(server::wire::ToWire(out));
}

StatusOr<api::Json> LocalKnowledge::PlanGrasp(
    const api::PlanGraspRequest& request) const {
  std::string text;
  ASSIGN_OR_RETURN(
      server::wire::PlanGraspInput in,
      server::wire::DecodePlanGrasp(
          Request(api::ToJson(request, ClientEncoding(request.cloud)), {},
                  &text),
          service_->limits()));
  ASSIGN_OR_RETURN(server::GraspPlanResult out,
                   server::wire::NameInput(service_->PlanGrasp(
                       in.view.cloud, in.view.frame, in.view.table_normal,
                       in.affordance, in.workspace)));
  return api::ToJson(server::wire::ToWire(out));
}

StatusOr<api::Json> LocalKnowledge::DeleteCategory(const std::string& name) {
  std::string text;
  ASSIGN_OR_RETURN(
      const std::string valid,
      server::wire::NameParam(Request(api::Json::object(), {name}, &text)));
  ASSIGN_OR_RETURN(const server::CategoryDeletion removed,
                   service_->DeleteCategory(valid, kLocalActor));
  return server::wire::DeletedCategoryJson(valid, removed.views_removed);
}

StatusOr<api::Json> LocalKnowledge::Export() const {
  ASSIGN_OR_RETURN(server::KnowledgeExport out, service_->Export());
  return server::wire::EncodeBundle(out);
}

StatusOr<api::Json> LocalKnowledge::Import(const api::Json& bundle) {
  ASSIGN_OR_RETURN(
      server::PendingImport in,
      server::wire::DecodeBundle(bundle, service_->limits(), *service_));
  ASSIGN_OR_RETURN(server::ImportCounts out,
                   service_->CommitImport(std::move(in), kLocalActor));
  return server::wire::ToJson(out);
}

}  // namespace engram::tools
