// The handlers of the route table (api/routes.h), by family: knowledge
// (teach, ask, grasp, transfer), administration (tokens, audit, info),
// scenes and tracked objects, and the web console's files.
//
// A handler takes an HttpRequest whose route already matched and whose
// caller is already authenticated and allowed (the boundary,
// server/http_server.cc, does both from the row), decodes the request
// through the wire layer (server/wire.h), calls one use case and answers a
// Reply. Each Add*Handlers fills the handlers of its family; HttpServer
// refuses to start unless every row has exactly one handler. Handlers are
// called concurrently: they hold no state beyond the context's pointers.
#ifndef ENGRAM_SERVER_ROUTES_H_
#define ENGRAM_SERVER_ROUTES_H_

#include <chrono>
#include <string>

#include "server/auth.h"
#include "server/http_request.h"
#include "server/knowledge_service.h"
#include "server/metrics.h"
#include "server/scene_service.h"

namespace engram::server {

struct HttpOptions;

/// What the handlers use. @pre every pointer outlives the server.
struct RouteContext {
  KnowledgeService* knowledge = nullptr;
  SceneService* scenes = nullptr;
  TokenRegistry* tokens = nullptr;
  const HttpOptions* options = nullptr;
  const Metrics* metrics = nullptr;
  std::chrono::steady_clock::time_point started;
};

void AddKnowledgeHandlers(const RouteContext& context, HandlerMap* handlers);
void AddAdminHandlers(const RouteContext& context, HandlerMap* handlers);
void AddSceneHandlers(const RouteContext& context, HandlerMap* handlers);
void AddConsoleHandlers(const RouteContext& context, HandlerMap* handlers);

}  // namespace engram::server

#endif  // ENGRAM_SERVER_ROUTES_H_
