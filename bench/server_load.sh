#!/usr/bin/env bash
# The HTTP load benchmark of engramd (docs/performance.md, "Server (HTTP)").
#
#   bench/server_load.sh [BUILD_DIR] [SECONDS]
#
# Starts engramd on a fresh database in a temporary directory, imports 100
# learned categories (3 seeded synthetic views each), then drives it with
# wrk (Debian's, with bench/wrk/post.lua) over keep-alive connections:
#   recognize, a 2,000-point object as xyz32, at 1, 8 and 32 connections;
#   recognize with the same object as JSON points at 8 connections;
#   teach (durable: synchronous=FULL) at 1 and 8 connections.
# Prints one table row per run. Client and server share the machine's cores.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${1:-build}
SECONDS_PER_RUN=${2:-10}
ENGRAMD="$BUILD/server/engramd"
command -v wrk > /dev/null || { echo "wrk is missing: apt-get install wrk" >&2; exit 2; }
[[ -x "$ENGRAMD" ]] || { echo "build engramd first: cmake --build $BUILD --target engramd" >&2; exit 2; }

work=$(mktemp -d)
server_pid=""
cleanup() {
  if [[ -n "$server_pid" ]]; then kill -TERM "$server_pid" 2> /dev/null || true; wait "$server_pid" 2> /dev/null || true; fi
  rm -rf "$work"
}
trap cleanup EXIT

TOKEN=bench-teacher-$(date +%s%N)
echo "bench teacher $TOKEN" > "$work/tokens"
"$ENGRAMD" --db "$work/engram.db" --listen 127.0.0.1:0 --port-file "$work/port" \
  --tokens "$work/tokens" 2> "$work/engramd.log" &
server_pid=$!
for _ in $(seq 100); do [[ -s "$work/port" ]] && break; sleep 0.1; done
PORT=$(cat "$work/port")
URL="http://127.0.0.1:$PORT"

python3 bench/load_bodies.py "$work"
curl -fsS -H "Authorization: Bearer $TOKEN" -H "Content-Type: application/json" \
  --data @"$work/bundle.json" "$URL/v1/import" > /dev/null
categories=$(curl -fsS -H "Authorization: Bearer $TOKEN" "$URL/v1/info" |
  python3 -c 'import json,sys; print(json.load(sys.stdin)["counts"]["categories"])')

echo "engramd on $URL, $categories categories; ${SECONDS_PER_RUN} s per run; $(nproc) cores"
echo "body sizes: xyz32 $(stat -c %s "$work/recognize_xyz32.json") B, points $(stat -c %s "$work/recognize_points.json") B"
printf '| %-34s | %5s | %9s | %8s | %8s | %6s |\n' "run" "conns" "req/s" "p50 ms" "p99 ms" "errors"
printf '|%s|%s|%s|%s|%s|%s|\n' "------------------------------------" "-------" "-----------" "----------" "----------" "--------"
run() {  # name path body connections
  local threads=$(( $4 < 2 ? 1 : 2 ))
  local line
  line=$(ENGRAM_BODY="$3" ENGRAM_TOKEN="$TOKEN" wrk -t "$threads" -c "$4" -d "${SECONDS_PER_RUN}s" \
    --timeout 10s -s bench/wrk/post.lua "$URL$2" | grep '^RESULT')
  eval "$(echo "$line" | sed 's/^RESULT //')"
  printf '| %-34s | %5d | %9.0f | %8.2f | %8.2f | %6d |\n' "$1" "$4" "$rps" "$p50_ms" "$p99_ms" $((non2xx + socket_errors))
}
run "recognize, 2,000 points, xyz32" /v1/recognize "$work/recognize_xyz32.json" 1
run "recognize, 2,000 points, xyz32" /v1/recognize "$work/recognize_xyz32.json" 8
run "recognize, 2,000 points, xyz32" /v1/recognize "$work/recognize_xyz32.json" 32
run "recognize, 2,000 points, JSON" /v1/recognize "$work/recognize_points.json" 8
run "teach (durable), 2,000 points" /v1/categories/bench_teach/views "$work/teach.json" 1
run "teach (durable), 2,000 points" /v1/categories/bench_teach/views "$work/teach.json" 8
