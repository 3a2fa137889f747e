#include "server/config.h"

#include <arpa/inet.h>

#include <algorithm>
#include <chrono>

#include "common/flags.h"
#include "perception/good.h"

#ifndef ENGRAM_WEB_ROOT
#define ENGRAM_WEB_ROOT "web/dist"
#endif

namespace engram::server {

std::string ServerUsage() {
  return "usage: engramd [--db PATH|URI] [--listen HOST:PORT] [--tokens FILE]\n"
         "               [--port-file FILE] [--no-auth] [--robots-may-teach]\n"
         "               [--threads N] [--max-body-bytes N] [--max-points N]\n"
         "               [--synchronous full|normal|off] [--bins N]\n"
         "               [--count-mode point_counts|scaled_mass|normalized]\n"
         "               [--scaled-mass X] [--unknown-threshold X | "
         "--relative-threshold X]\n"
         "               [--keep-alive-max N] [--forget-robots-after S] "
         "[--quiet]\n"
         "               [--web-root DIR] [--header-timeout S] "
         "[--request-timeout S]\n"
         "               [--max-connections-per-client N] [--max-waiting N]\n"
         "               [--trusted-proxy ADDR[,ADDR...]] "
         "[--after-change-timeout-ms N]\n"
         "--db: a SQLite file, or a PostgreSQL database as a libpq URI\n"
         "      (postgresql://USER[:PASSWORD]@HOST[:PORT]/DATABASE)\n"
         "defaults: --db var/engram.db --listen 127.0.0.1:8080 --threads 64\n"
         "          --max-body-bytes 33554432 --max-points 500000\n"
         "          --synchronous full --bins 15 --keep-alive-max 10000\n"
         "          --forget-robots-after 3600 --header-timeout 10\n"
         "          --request-timeout 60 --max-connections-per-client 32\n"
         "          --max-waiting 64 --after-change-timeout-ms 1000\n"
         "          --count-mode scaled_mass --scaled-mass 3000\n"
         "          --web-root " ENGRAM_WEB_ROOT
         "\n"
         "see docs/api.md\n";
}

bool IsLoopback(const std::string& host) {
  if (host == "localhost") return true;
  in_addr v4;
  if (inet_pton(AF_INET, host.c_str(), &v4) == 1) {
    return (ntohl(v4.s_addr) >> 24) == 127;
  }
  in6_addr v6;
  if (inet_pton(AF_INET6, host.c_str(), &v6) == 1) {
    return IN6_IS_ADDR_LOOPBACK(&v6);
  }
  return false;
}

Status ApplyLearnerFlags(const Flags& flags, ServiceOptions* options) {
  for (const char* flag : {"bins", "count-mode", "scaled-mass",
                           "unknown-threshold", "relative-threshold"}) {
    if (flags.Has(flag)) options->chosen.insert(flag);
  }
  ASSIGN_OR_RETURN(const long long bins,
                   flags.GetInt("bins", options->good.bins));
  if (bins < 1 || bins > perception::kMaxGoodBins) {
    return InvalidArgumentError("--bins: 1.." +
                                std::to_string(perception::kMaxGoodBins));
  }
  options->good.bins = static_cast<int>(bins);
  if (auto mode = flags.Get("count-mode")) {
    StatusOr<models::CountMode> m = models::ParseCountMode(*mode);
    if (!m.ok()) return m.status().WithContext("--count-mode");
    options->category.count_mode = *m;
  }
  ASSIGN_OR_RETURN(
      options->category.scaled_mass,
      flags.GetDouble("scaled-mass", options->category.scaled_mass));
  if (Status valid = models::ValidateParams(options->category); !valid.ok()) {
    return valid.WithContext("--scaled-mass");
  }
  // The affordance memory's default rule is relative to the spread of what
  // was taught; a fixed --unknown-threshold switches to the absolute rule.
  models::AffordanceParams& aff = options->affordance;
  if (flags.Has("unknown-threshold") && flags.Has("relative-threshold")) {
    return InvalidArgumentError(
        "--unknown-threshold and --relative-threshold: give one of them");
  }
  if (flags.Has("unknown-threshold")) {
    aff.unknown_rule = models::UnknownRule::kAbsolute;
  }
  ASSIGN_OR_RETURN(aff.unknown_threshold,
                   flags.GetDouble("unknown-threshold", aff.unknown_threshold));
  if (!(aff.unknown_threshold > 0)) {
    return InvalidArgumentError("--unknown-threshold: must be positive");
  }
  ASSIGN_OR_RETURN(
      aff.relative_threshold,
      flags.GetDouble("relative-threshold", aff.relative_threshold));
  if (!(aff.relative_threshold > 0)) {
    return InvalidArgumentError("--relative-threshold: must be positive");
  }
  return OkStatus();
}

namespace {

// The flags of ConnectionLimits.
Status ApplyConnectionFlags(const Flags& flags, ConnectionLimits* limits) {
  const auto seconds = [&](const char* name,
                           std::chrono::milliseconds* out) -> Status {
    ASSIGN_OR_RETURN(
        const long long s,
        flags.GetInt(
            name,
            std::chrono::duration_cast<std::chrono::seconds>(*out).count()));
    if (s < 1 || s > 3600) {
      return InvalidArgumentError(std::string("--") + name +
                                  ": seconds in 1..3600");
    }
    *out = std::chrono::seconds(s);
    return OkStatus();
  };
  RETURN_IF_ERROR(seconds("header-timeout", &limits->header_timeout));
  RETURN_IF_ERROR(seconds("request-timeout", &limits->request_timeout));
  ASSIGN_OR_RETURN(const long long per_client,
                   flags.GetInt("max-connections-per-client",
                                limits->max_connections_per_client));
  if (per_client < 1 || per_client > 65536) {
    return InvalidArgumentError(
        "--max-connections-per-client: must be in 1..65536");
  }
  limits->max_connections_per_client = static_cast<int>(per_client);
  ASSIGN_OR_RETURN(const long long waiting,
                   flags.GetInt("max-waiting", limits->pool.max_waiting));
  if (waiting < 0 || waiting > 65536) {
    return InvalidArgumentError("--max-waiting: must be in 0..65536");
  }
  limits->pool.max_waiting = static_cast<int>(waiting);
  if (auto proxies = flags.Get("trusted-proxy")) {
    limits->trusted_proxies.clear();
    size_t start = 0;
    while (start <= proxies->size()) {
      const size_t comma = std::min(proxies->find(',', start), proxies->size());
      const std::string one = proxies->substr(start, comma - start);
      if (one.empty()) {
        return InvalidArgumentError(
            "--trusted-proxy: expected ADDRESS[,ADDRESS...], got '" + *proxies +
            "'");
      }
      limits->trusted_proxies.push_back(one);
      start = comma + 1;
    }
  }
  return OkStatus();
}

}  // namespace

StatusOr<ServerConfig> ParseServerFlags(const std::vector<std::string>& args) {
  ASSIGN_OR_RETURN(Flags flags,
                   Flags::Parse(args,
                                {"db",
                                 "listen",
                                 "port-file",
                                 "tokens",
                                 "threads",
                                 "max-body-bytes",
                                 "max-points",
                                 "synchronous",
                                 "bins",
                                 "count-mode",
                                 "scaled-mass",
                                 "unknown-threshold",
                                 "relative-threshold",
                                 "keep-alive-max",
                                 "web-root",
                                 "forget-robots-after",
                                 "header-timeout",
                                 "request-timeout",
                                 "max-connections-per-client",
                                 "max-waiting",
                                 "trusted-proxy",
                                 "after-change-timeout-ms"},
                                {"no-auth", "robots-may-teach", "quiet"}));
  if (!flags.positional().empty()) {
    return InvalidArgumentError("unexpected argument '" +
                                flags.positional()[0] + "'");
  }
  ServerConfig c;
  c.db_path = flags.GetOr("db", c.db_path);
  if (c.db_path.empty()) return InvalidArgumentError("--db: empty path");
  const bool postgres = storage::IsPostgresUri(c.db_path);
  if (auto listen = flags.Get("listen")) {
    const size_t colon = listen->rfind(':');
    if (colon == std::string::npos || colon == 0) {
      return InvalidArgumentError("--listen: expected HOST:PORT, got '" +
                                  *listen + "'");
    }
    c.host = listen->substr(0, colon);
    if (c.host.size() > 2 && c.host.front() == '[' && c.host.back() == ']') {
      c.host = c.host.substr(1, c.host.size() - 2);
    }
    StatusOr<long long> port = ParseInt(listen->substr(colon + 1));
    if (!port.ok() || *port < 0 || *port > 65535) {
      return InvalidArgumentError("--listen: bad port in '" + *listen + "'");
    }
    c.port = static_cast<int>(*port);
  }
  c.port_file = flags.GetOr("port-file", "");
  c.tokens_file = flags.GetOr("tokens", "");
  c.no_auth = flags.Has("no-auth");
  c.robots_may_teach = flags.Has("robots-may-teach");
  c.access_log = !flags.Has("quiet");
  c.web_root = flags.GetOr("web-root", ENGRAM_WEB_ROOT);
  if (c.web_root.empty()) return InvalidArgumentError("--web-root: empty path");
  if (c.no_auth && !IsLoopback(c.host)) {
    return InvalidArgumentError(
        "--no-auth: refused on " + c.host +
        "; without tokens engramd only listens on a loopback address "
        "(127.0.0.1, ::1)");
  }
  if (c.no_auth && !c.tokens_file.empty()) {
    return InvalidArgumentError("--no-auth and --tokens exclude each other");
  }
  ASSIGN_OR_RETURN(const long long threads, flags.GetInt("threads", c.threads));
  if (threads < 1 || threads > 4096) {
    return InvalidArgumentError("--threads: must be in 1..4096");
  }
  c.threads = static_cast<int>(threads);
  ASSIGN_OR_RETURN(
      const long long body,
      flags.GetInt("max-body-bytes", static_cast<long long>(c.max_body_bytes)));
  if (body < 1024)
    return InvalidArgumentError("--max-body-bytes: at least 1024");
  c.max_body_bytes = static_cast<size_t>(body);
  ASSIGN_OR_RETURN(
      const long long points,
      flags.GetInt("max-points",
                   static_cast<long long>(c.service.limits.max_points)));
  if (points < 3) return InvalidArgumentError("--max-points: at least 3");
  c.service.limits.max_points = static_cast<size_t>(points);
  ASSIGN_OR_RETURN(const long long keep,
                   flags.GetInt("keep-alive-max", c.keep_alive_max));
  if (keep < 1) return InvalidArgumentError("--keep-alive-max: at least 1");
  c.keep_alive_max = static_cast<int>(keep);
  ASSIGN_OR_RETURN(
      const long long forget,
      flags.GetInt("forget-robots-after",
                   static_cast<long long>(
                       std::chrono::duration_cast<std::chrono::seconds>(
                           c.scenes.forget_robots_after)
                           .count())));
  if (forget < 0 || forget > 365LL * 24 * 3600) {
    return InvalidArgumentError(
        "--forget-robots-after: seconds in 0..31536000 (0: never)");
  }
  c.scenes.forget_robots_after = std::chrono::seconds(forget);
  RETURN_IF_ERROR(ApplyConnectionFlags(flags, &c.connections));
  if (auto sync = flags.Get("synchronous")) {
    StatusOr<storage::Synchronous> s = storage::ParseSynchronous(*sync);
    if (!s.ok()) return s.status().WithContext("--synchronous");
    if (postgres && *s != storage::Synchronous::kFull) {
      return InvalidArgumentError(
          "--synchronous: a PostgreSQL database always commits with "
          "synchronous_commit on; only 'full' applies");
    }
    c.synchronous = *s;
  }
  ASSIGN_OR_RETURN(
      const long long wait,
      flags.GetInt("after-change-timeout-ms", c.after_change_timeout.count()));
  if (wait < 0 || wait > 10000) {
    return InvalidArgumentError(
        "--after-change-timeout-ms: milliseconds in 0..10000");
  }
  c.after_change_timeout = std::chrono::milliseconds(wait);
  RETURN_IF_ERROR(ApplyLearnerFlags(flags, &c.service));
  return c;
}

}  // namespace engram::server
