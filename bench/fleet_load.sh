#!/usr/bin/env bash
# The fleet benchmark (docs/performance.md "Fleet"): SQLite and PostgreSQL
# side by side, in the same run, on the same machine.
#
#   bench/fleet_load.sh [BUILD_DIR] [SECONDS]
#
# Starts a private PostgreSQL server (scripts/lib.sh; a Unix socket in a
# temporary directory), one engramd on a new SQLite file and two engramd
# replicas on one new PostgreSQL database, imports the same 100 categories
# into both knowledge bases (bench/load_bodies.py), then with wrk
# (bench/wrk/post.lua) over keep-alive connections:
#   durable teaches per second at 1 and 8 connections, on SQLite and on
#   one PostgreSQL replica;
#   recognize requests per second at 8 connections, on SQLite and on one
#   replica;
# and the replication lag: the time from a teach acknowledged by one
# replica to the other answering with it (bench/replication_lag.py).
# Client, servers and PostgreSQL share the machine's cores.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/lib.sh
BUILD=${1:-build}
SECONDS_PER_RUN=${2:-10}
ENGRAMD="$BUILD/server/engramd"
command -v wrk > /dev/null || { echo "wrk is missing: apt-get install wrk" >&2; exit 2; }
[[ -x "$ENGRAMD" ]] || { echo "build engramd first: cmake --build $BUILD --target engramd" >&2; exit 2; }

work=$(mktemp -d)
chmod 755 "$work"
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill -TERM "$p" 2> /dev/null || true; done
  wait 2> /dev/null || true
  stop_private_postgres "$work/pg"
  rm -rf "$work"
}
trap cleanup EXIT

TOKEN=bench-teacher-$(date +%s%N)
echo "bench teacher $TOKEN" > "$work/tokens"
echo "== starting PostgreSQL and three engramd" >&2
start_private_postgres "$work/pg" 5432
db=$(private_postgres_database "$work/pg" 5432 engram)
serve() {  # name db: starts engramd and sets URL_<name>
  start_engramd "$work/port_$1" "$ENGRAMD" --db "$2" --tokens "$work/tokens" \
    --quiet 2> "$work/engramd_$1.log"
  pids+=($!)
  printf -v "URL_$1" 'http://127.0.0.1:%s' "$(cat "$work/port_$1")"
}
serve sqlite "$work/engram.db"
serve pg_a "$db"
serve pg_b "$db"

python3 bench/load_bodies.py "$work"
for url in "$URL_sqlite" "$URL_pg_a"; do
  curl -fsS -H "Authorization: Bearer $TOKEN" -H "Content-Type: application/json" \
    --data @"$work/bundle.json" "$url/v1/import" > /dev/null
done

echo "SQLite: $URL_sqlite; PostgreSQL replicas: $URL_pg_a, $URL_pg_b; ${SECONDS_PER_RUN} s per run; $(nproc) cores"
printf '| %-40s | %5s | %9s | %8s | %8s | %6s |\n' "run" "conns" "req/s" "p50 ms" "p99 ms" "errors"
printf '|%s|%s|%s|%s|%s|%s|\n' "------------------------------------------" "-------" "-----------" "----------" "----------" "--------"
run() {  # name url path body connections
  local threads=$(( $5 < 2 ? 1 : 2 ))
  local line
  echo "== $1, $5 connections" >&2
  line=$(ENGRAM_BODY="$4" ENGRAM_TOKEN="$TOKEN" wrk -t "$threads" -c "$5" -d "${SECONDS_PER_RUN}s" \
    --timeout 10s -s bench/wrk/post.lua "$2$3" | grep '^RESULT')
  eval "$(echo "$line" | sed 's/^RESULT //')"
  printf '| %-40s | %5d | %9.0f | %8.2f | %8.2f | %6d |\n' "$1" "$5" "$rps" "$p50_ms" "$p99_ms" $((non2xx + socket_errors))
}
for c in 1 8; do
  run "teach (durable), SQLite" "$URL_sqlite" /v1/categories/bench_teach/views "$work/teach.json" $c
  run "teach (durable), PostgreSQL replica" "$URL_pg_a" /v1/categories/bench_teach/views "$work/teach.json" $c
done
run "recognize, SQLite" "$URL_sqlite" /v1/recognize "$work/recognize_xyz32.json" 8
run "recognize, PostgreSQL replica" "$URL_pg_b" /v1/recognize "$work/recognize_xyz32.json" 8
echo "== replication lag" >&2
echo "replication lag, teach acknowledged by one replica to the same answer on the other: $(
  python3 bench/replication_lag.py "$URL_pg_a" "$URL_pg_b" "$TOKEN" "$work/teach.json" 200)"
