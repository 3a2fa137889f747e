#!/usr/bin/env bash
# scripts/fleet.sh: a fleet on one machine (docs/fleet.md): a private
# PostgreSQL server in var/fleet/pg (a Unix socket there, no TCP), the
# database "engram" on it, two engramd replicas on it (on free loopback
# ports, behind the proxy) and haproxy in front of them
# (deploy/haproxy/fleet.cfg) on http://127.0.0.1:8090 (ENGRAM_FLEET_LISTEN
# overrides). Prints the URLs and the tokens file (var/tokens.txt, shared
# with scripts/run.sh); Ctrl-C or SIGTERM stops everything, PostgreSQL
# last. The knowledge base stays in var/fleet/pg for the next run.
# Usage: scripts/fleet.sh [ENGRAMD_FLAGS...] (given to both replicas).
# Environment: ENGRAMD (an engramd binary: skips installing and building),
# ENGRAM_BUILD_DIR (build).
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
source scripts/lib.sh
if [[ -z "${ENGRAMD:-}" ]]; then
  scripts/install_deps.sh
  build=${ENGRAM_BUILD_DIR:-build}
  scripts/build.sh "$build" Release -DENGRAM_WERROR=OFF -- engramd
  ENGRAMD=$build/server/engramd
fi
command -v haproxy >/dev/null || {
  echo "haproxy is not installed (scripts/install_deps.sh installs it)" >&2
  exit 1
}
listen=${ENGRAM_FLEET_LISTEN:-127.0.0.1:8090}
fleet=$root/var/fleet
pg=$fleet/pg
pgport=5432  # names the socket file only: the server has no TCP listener
ensure_tokens var/tokens.txt

stop() {
  trap - EXIT INT TERM
  kill -TERM $(jobs -p) 2>/dev/null || true
  wait || true
  stop_private_postgres "$pg"
}
trap stop EXIT
trap 'exit 143' INT TERM
start_private_postgres "$pg" "$pgport"
db=$(private_postgres_database "$pg" "$pgport" engram)

# One replica after the other: the first brings the schema up to date.
# Each one's log (a line per request, health checks included) goes to
# var/fleet/replicaN.log; extra arguments are engramd flags for both.
ports=()
for i in 1 2; do
  start_engramd "$fleet/port$i" "$ENGRAMD" --db "$db" \
    --tokens var/tokens.txt --trusted-proxy 127.0.0.1 "$@" \
    >"$fleet/replica$i.log" 2>&1 ||
    { tail -20 "$fleet/replica$i.log" >&2; exit 1; }
  ports+=("$(cat "$fleet/port$i")")
done
export ENGRAM_PUBLIC=$listen
export ENGRAM_REPLICA1=127.0.0.1:${ports[0]}
export ENGRAM_REPLICA2=127.0.0.1:${ports[1]}
export ENGRAM_ERRORS=$root/deploy/haproxy/errors
haproxy -db -f deploy/haproxy/fleet.cfg >"$fleet/haproxy.log" 2>&1 &
haproxy_pid=$!
for _ in $(seq 100); do
  (exec 3<>"/dev/tcp/${listen%:*}/${listen##*:}") 2>/dev/null && break
  kill -0 "$haproxy_pid" 2>/dev/null ||
    { tail -20 "$fleet/haproxy.log" >&2; exit 1; }
  sleep 0.1
done
url=http://$listen
token() { token_of var/tokens.txt "$1"; }
cat <<MSG

engram fleet: PostgreSQL in var/fleet/pg ($db)
  haproxy:   $url   (robots and clients go here; hashed on the robot's name)
  replica 1: http://$ENGRAM_REPLICA1
  replica 2: http://$ENGRAM_REPLICA2
  tokens:    var/tokens.txt (admin, teacher, robot, reader)
  logs:      var/fleet/replica1.log, replica2.log, haproxy.log (failovers)
  try:       curl $url/healthz
             curl -H "Authorization: Bearer $(token reader)" $url/v1/info
  failover:  kill -9 the replica a robot's scenes go to (docs/fleet.md)
  stop:      Ctrl-C
MSG
# haproxy ending (or failing to start) ends the fleet; a replica may die
# (that is what the fleet is for).
wait "$haproxy_pid" || { tail -20 "$fleet/haproxy.log" >&2; exit 1; }
