// The server's own routes: health, metrics, info, who the caller is, the
// audit log, and tokens (docs/api.md).
#include "migrations/migrations.h"
#include "server/http_server.h"
#include "server/routes.h"
#include "server/wire.h"
#include "server/wire_admin.h"
#include "server/wire_knowledge.h"

namespace engram::server {
namespace {

using api::Json;
using api::RouteId;

}  // namespace

void AddAdminHandlers(const RouteContext& c, HandlerMap* handlers) {
  KnowledgeService* knowledge = c.knowledge;
  TokenRegistry* tokens = c.tokens;
  const HttpOptions* options = c.options;
  const Metrics* metrics = c.metrics;
  const std::chrono::steady_clock::time_point started = c.started;
  const HandlerAdder add(handlers);

  add(RouteId::kHealth,
      [](const HttpRequest&, const Principal&) -> StatusOr<Reply> {
        return JsonReply(SuccessStatus(RouteId::kHealth), wire::HealthJson());
      });
  add(RouteId::kReady,
      [options](const HttpRequest&, const Principal&) -> StatusOr<Reply> {
        if (options->replicator == nullptr) {
          ReplicationState always;
          always.ready = true;
          always.database_reachable = true;
          return JsonReply(SuccessStatus(RouteId::kReady),
                           wire::ReadyJson(always));
        }
        const ReplicationState state = options->replicator->state();
        // 503 until caught up: a load balancer's check sends it nothing.
        return JsonReply(state.ready ? SuccessStatus(RouteId::kReady) : 503,
                         wire::ReadyJson(state));
      });
  add(RouteId::kMetrics,
      [knowledge, tokens, options, metrics, started](
          const HttpRequest&, const Principal&) -> StatusOr<Reply> {
        const double uptime = std::chrono::duration<double>(
                                  std::chrono::steady_clock::now() - started)
                                  .count();
        return Reply{
            SuccessStatus(RouteId::kMetrics),
            metrics->Render(knowledge->Summary(),
                            options->no_auth ? 0 : tokens->size(), uptime),
            "text/plain; version=0.0.4"};
      });
  add(RouteId::kInfo,
      [knowledge, options](const HttpRequest&,
                           const Principal& who) -> StatusOr<Reply> {
        const wire::ServerInfo info{options, &knowledge->options(),
                                    knowledge->Summary(),
                                    migrations::LatestVersion()};
        return JsonReply(SuccessStatus(RouteId::kInfo),
                         wire::InfoJson(info, who));
      });
  add(RouteId::kListTokens,
      [tokens](const HttpRequest&, const Principal&) -> StatusOr<Reply> {
        return JsonReply(SuccessStatus(RouteId::kListTokens),
                         wire::TokenListJson(tokens->List()));
      });
  add(RouteId::kCreateToken,
      [tokens](const HttpRequest& req,
               const Principal& who) -> StatusOr<Reply> {
        ASSIGN_OR_RETURN(Json body, wire::JsonBody(req));
        ASSIGN_OR_RETURN(api::CreateTokenRequest r,
                         api::ParseCreateTokenRequest(body));
        ASSIGN_OR_RETURN(const Role role, ParseRole(r.role));
        ASSIGN_OR_RETURN(std::string secret,
                         tokens->Issue(r.name, role, who.name, r.robots));
        return JsonReply(SuccessStatus(RouteId::kCreateToken),
                         wire::CreatedTokenJson(r, secret));
      });
  add(RouteId::kDeleteToken,
      [tokens](const HttpRequest& req,
               const Principal& who) -> StatusOr<Reply> {
        ASSIGN_OR_RETURN(const std::string name, wire::NameParam(req));
        RETURN_IF_ERROR(tokens->Remove(name, who.name));
        return JsonReply(SuccessStatus(RouteId::kDeleteToken),
                         wire::DeletedTokenJson(name));
      });
  add(RouteId::kWhoAmI,
      [options](const HttpRequest&, const Principal& who) -> StatusOr<Reply> {
        return JsonReply(SuccessStatus(RouteId::kWhoAmI),
                         wire::WhoAmIJson(who, options->robots_may_teach));
      });
  add(RouteId::kAudit,
      [knowledge](const HttpRequest& req, const Principal&) -> StatusOr<Reply> {
        ASSIGN_OR_RETURN(const size_t limit,
                         wire::CountParam(req, "limit", 50, 1000));
        std::optional<int64_t> before;
        if (req.query_value("before")) {
          ASSIGN_OR_RETURN(const size_t b,
                           wire::CountParam(req, "before", 0, 999999999));
          before = static_cast<int64_t>(b);
        }
        ASSIGN_OR_RETURN(AuditPage out, knowledge->Audit(before, limit));
        return JsonReply(SuccessStatus(RouteId::kAudit), wire::ToJson(out));
      });
}

}  // namespace engram::server
