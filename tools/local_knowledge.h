// The knowledge server's use cases in this process, for the commands of
// `engram` on a local knowledge base (`--knowledge k.db`, or a PostgreSQL
// database as `--knowledge postgresql://...`; tools/knowledge_command.cc):
// server::KnowledgeService on the same database engramd serves, opened and
// migrated the same way (storage::OpenStore).
//
// A request goes the way it goes to engramd, less the socket: the command
// builds the api/ request the C++ client would send (clouds as the client
// encodes them), the server's wire layer (server/wire.h) decodes it, the
// use case runs, and the answer is the body the server would send
// (server/wire_knowledge.h, server/knowledge_bundle.h). A command therefore
// validates, answers and fails as `engram --server URL --json` does.
//
// A running engramd keeps its learners in memory: a database it serves is
// to be changed through it, not here (it would not see what is taught); a
// SQLite file it has open is refused (storage/sqlite_store.h).
// Not thread-safe: one command owns it while it runs.
#ifndef ENGRAM_TOOLS_LOCAL_KNOWLEDGE_H_
#define ENGRAM_TOOLS_LOCAL_KNOWLEDGE_H_

#include <memory>
#include <string>

#include "api/json_fields.h"
#include "api/messages.h"
#include "common/status.h"
#include "server/knowledge_service.h"
#include "storage/knowledge_store.h"

namespace engram::tools {

class LocalKnowledge {
 public:
  /// Opens (creating and migrating as engramd does) the knowledge base at
  /// `path` (a SQLite file or a PostgreSQL URI) and rebuilds the learners
  /// with `options` (whose GOOD counts only for a new knowledge base).
  /// `must_exist`: NotFound when there is no file, for the commands that
  /// only look or take away, so that a mistyped path does not create an
  /// empty knowledge base. DataLoss for a database that is not an engram
  /// knowledge base (left untouched); otherwise the errors of
  /// storage::OpenStore and server::KnowledgeService::Open.
  static StatusOr<std::unique_ptr<LocalKnowledge>> Open(
      const std::string& path, bool must_exist,
      const server::ServiceOptions& options);

  // The use cases, each as its route of docs/api.md: the request as the C++
  // client sends it, the answer's body as engramd writes it; the errors the
  // server would answer with (InvalidArgument naming the field, NotFound,
  // FailedPrecondition, ...). Changes are durable when they return.

  /// POST /v1/categories/{name}/views.
  StatusOr<api::Json> TeachView(const std::string& category,
                                const api::TeachViewRequest& request);
  /// POST /v1/recognize.
  StatusOr<api::Json> Recognize(const api::RecognizeRequest& request) const;
  /// POST /v1/affordances/{name}/views.
  StatusOr<api::Json> TeachAffordance(
      const std::string& affordance,
      const api::TeachAffordanceRequest& request);
  /// POST /v1/grasps.
  StatusOr<api::Json> TeachGrasp(const api::TeachGraspRequest& request);
  /// POST /v1/grasps/plan.
  StatusOr<api::Json> PlanGrasp(const api::PlanGraspRequest& request) const;
  /// DELETE /v1/categories/{name}.
  StatusOr<api::Json> DeleteCategory(const std::string& name);
  /// GET /v1/export: the bundle (server/knowledge_bundle.h).
  StatusOr<api::Json> Export() const;
  /// POST /v1/import of a bundle (server/knowledge_bundle.h).
  StatusOr<api::Json> Import(const api::Json& bundle);

  /// The use cases themselves, for what has no route of its own here (the
  /// listing of `engram knowledge`).
  const server::KnowledgeService& service() const { return *service_; }

 private:
  LocalKnowledge(std::unique_ptr<storage::KnowledgeStore> store,
                 std::unique_ptr<server::KnowledgeService> service)
      : store_(std::move(store)), service_(std::move(service)) {}

  // The service holds a pointer to the store: declared first, destroyed
  // last.
  std::unique_ptr<storage::KnowledgeStore> store_;
  std::unique_ptr<server::KnowledgeService> service_;
};

}  // namespace engram::tools

#endif  // ENGRAM_TOOLS_LOCAL_KNOWLEDGE_H_
