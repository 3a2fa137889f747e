#include "server/wire_admin.h"

#include <utility>

#include "server/wire_knowledge.h"

#ifndef ENGRAM_VERSION
#define ENGRAM_VERSION "0.0.0"
#endif

namespace engram::server::wire {

using api::Json;

Json HealthJson() { return {{"status", "ok"}}; }

Json ReadyJson(const ReplicationState& state) {
  return {{"status", state.ready ? "ready" : "catching_up"},
          {"applied_change", state.applied_change},
          {"seen_change", state.seen_change},
          {"database", state.database_reachable ? "reachable" : "unreachable"}};
}

Json InfoJson(const ServerInfo& info, const Principal& who) {
  const HttpOptions& http = *info.http;
  const KnowledgeSummary& k = info.counts;
  return {{"name", "engramd"},
          {"version", ENGRAM_VERSION},
          {"schema_version", info.schema_version},
          {"database", http.db_path},
          {"auth", http.no_auth ? "none" : "bearer"},
          {"robots_may_teach", http.robots_may_teach},
          {"principal", {{"name", who.name}, {"role", RoleName(who.role)}}},
          {"parameters", ParametersJson(*info.service)},
          {"limits",
           {{"max_body_bytes", http.max_body_bytes},
            {"max_points", info.service->limits.max_points},
            {"min_points", info.service->limits.min_points}}},
          {"counts",
           {{"categories", k.categories},
            {"views", k.views},
            {"corrections", k.corrections},
            {"affordance_instances", k.affordance_instances},
            {"grasp_templates", k.grasp_templates}}}};
}

Json WhoAmIJson(const Principal& who, bool robots) {
  return {{"name", who.name},
          {"role", RoleName(who.role)},
          {"may",
           {{"ask", Allows(who.role, Permission::kAsk, robots)},
            {"plan", Allows(who.role, Permission::kPlan, robots)},
            {"teach", Allows(who.role, Permission::kTeach, robots)},
            {"transfer", Allows(who.role, Permission::kTransfer, robots)},
            {"admin", Allows(who.role, Permission::kAdmin, robots)}}}};
}

Json TokenListJson(const std::vector<TokenRegistry::Listed>& tokens) {
  Json list = Json::array();
  for (const TokenRegistry::Listed& t : tokens) {
    Json entry = {{"name", t.name},
                  {"role", RoleName(t.role)},
                  {"created_at", t.created_at},
                  {"created_by", t.created_by}};
    if (!t.robots.empty()) entry["robots"] = t.robots;
    list.push_back(std::move(entry));
  }
  return {{"tokens", std::move(list)}};
}

Json CreatedTokenJson(const api::CreateTokenRequest& request,
                      const std::string& secret) {
  Json out = {
      {"name", request.name}, {"role", request.role}, {"token", secret}};
  if (!request.robots.empty()) out["robots"] = request.robots;
  return out;
}

Json DeletedTokenJson(const std::string& name) { return {{"deleted", name}}; }

}  // namespace engram::server::wire
