// The server's own routes: health, metrics, info, who the caller is, the
// audit log, and tokens (docs/api.md).
#include "migrations/migrations.h"
#include "server/http_server.h"
#include "server/routes.h"
#include "server/wire.h"
#include "server/wire_knowledge.h"

#ifndef ENGRAM_VERSION
#define ENGRAM_VERSION "0.0.0"
#endif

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
        return JsonReply(SuccessStatus(RouteId::kHealth), {{"status", "ok"}});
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
        const KnowledgeSummary k = knowledge->Summary();
        Json info = {
            {"name", "engramd"},
            {"version", ENGRAM_VERSION},
            {"schema_version", migrations::LatestVersion()},
            {"database", options->db_path},
            {"auth", options->no_auth ? "none" : "bearer"},
            {"robots_may_teach", options->robots_may_teach},
            {"principal", {{"name", who.name}, {"role", RoleName(who.role)}}},
            {"parameters", wire::ParametersJson(knowledge->options())},
            {"limits",
             {{"max_body_bytes", options->max_body_bytes},
              {"max_points", knowledge->limits().max_points},
              {"min_points", knowledge->limits().min_points}}},
            {"counts",
             {{"categories", k.categories},
              {"views", k.views},
              {"corrections", k.corrections},
              {"affordance_instances", k.affordance_instances},
              {"grasp_templates", k.grasp_templates}}}};
        return JsonReply(SuccessStatus(RouteId::kInfo), info);
      });
  add(RouteId::kListTokens,
      [tokens](const HttpRequest&, const Principal&) -> StatusOr<Reply> {
        Json list = Json::array();
        for (const TokenRegistry::Listed& t : tokens->List()) {
          list.push_back({{"name", t.name},
                          {"role", RoleName(t.role)},
                          {"created_at", t.created_at},
                          {"created_by", t.created_by}});
        }
        return JsonReply(SuccessStatus(RouteId::kListTokens),
                         {{"tokens", std::move(list)}});
      });
  add(RouteId::kCreateToken,
      [tokens](const HttpRequest& req,
               const Principal& who) -> StatusOr<Reply> {
        ASSIGN_OR_RETURN(Json body, wire::JsonBody(req));
        ASSIGN_OR_RETURN(api::CreateTokenRequest r,
                         api::ParseCreateTokenRequest(body));
        ASSIGN_OR_RETURN(const Role role, ParseRole(r.role));
        ASSIGN_OR_RETURN(std::string secret,
                         tokens->Issue(r.name, role, who.name));
        return JsonReply(
            SuccessStatus(RouteId::kCreateToken),
            {{"name", r.name}, {"role", r.role}, {"token", secret}});
      });
  add(RouteId::kDeleteToken,
      [tokens](const HttpRequest& req,
               const Principal& who) -> StatusOr<Reply> {
        const std::string& name = req.param(0);
        RETURN_IF_ERROR(api::ValidateName(name, "/name"));
        RETURN_IF_ERROR(tokens->Remove(name, who.name));
        return JsonReply(SuccessStatus(RouteId::kDeleteToken),
                         {{"deleted", name}});
      });
  add(RouteId::kWhoAmI,
      [options](const HttpRequest&, const Principal& who) -> StatusOr<Reply> {
        const bool robots = options->robots_may_teach;
        return JsonReply(
            SuccessStatus(RouteId::kWhoAmI),
            {{"name", who.name},
             {"role", RoleName(who.role)},
             {"may",
              {{"ask", Allows(who.role, Permission::kAsk, robots)},
               {"plan", Allows(who.role, Permission::kPlan, robots)},
               {"teach", Allows(who.role, Permission::kTeach, robots)},
               {"transfer", Allows(who.role, Permission::kTransfer, robots)},
               {"admin", Allows(who.role, Permission::kAdmin, robots)}}}});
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
