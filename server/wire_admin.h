// The wire layer's answers of the server's own routes (docs/api.md):
// health, info, who the caller is, and tokens. The audit log's answer is
// with the knowledge answers (server/wire_knowledge.h). Pure functions:
// thread-safe.
#ifndef ENGRAM_SERVER_WIRE_ADMIN_H_
#define ENGRAM_SERVER_WIRE_ADMIN_H_

#include <string>
#include <vector>

#include "api/json_fields.h"
#include "api/messages.h"
#include "server/auth.h"
#include "server/http_server.h"
#include "server/knowledge_service.h"
#include "server/knowledge_summary.h"

namespace engram::server::wire {

/// GET /healthz: {"status": "ok"}.
api::Json HealthJson();
/// GET /readyz: {"status": "ready" or "catching_up", "applied_change",
/// "seen_change", "database": "reachable" or "unreachable"}.
api::Json ReadyJson(const ReplicationState& state);

/// What GET /v1/info reports of the server, beside its build's version.
struct ServerInfo {
  const HttpOptions* http = nullptr;
  const ServiceOptions* service = nullptr;
  KnowledgeSummary counts;
  int schema_version = 0;
};
/// GET /v1/info, as `who` sees it. @pre info's pointers are set.
api::Json InfoJson(const ServerInfo& info, const Principal& who);

/// GET /v1/whoami: the caller and what its role may do.
api::Json WhoAmIJson(const Principal& who, bool robots_may_teach);

/// GET /v1/tokens: {"tokens": [...]}, without secrets; "robots" for a
/// token bound to robots.
api::Json TokenListJson(const std::vector<TokenRegistry::Listed>& tokens);
/// POST /v1/tokens: the new token's secret, shown this once.
api::Json CreatedTokenJson(const api::CreateTokenRequest& request,
                           const std::string& secret);
/// DELETE /v1/tokens/{name}.
api::Json DeletedTokenJson(const std::string& name);

}  // namespace engram::server::wire

#endif  // ENGRAM_SERVER_WIRE_ADMIN_H_
