#!/usr/bin/env bash
# scripts/serve_proxied.sh ENGRAMD PUBLIC_HOST:PORT [ENGRAMD_FLAGS...]
# Serves engramd behind haproxy (deploy/haproxy/engram.cfg), the deployment
# for untrusted networks (docs/deployment.md): engramd listens on a free
# loopback port and trusts the proxy's X-Forwarded-For; haproxy listens on
# PUBLIC_HOST:PORT. SIGTERM or Ctrl-C stops both. Environment (defaults):
#   ENGRAM_HEADER_TIMEOUT (5s)   a request's head must arrive within it
#   ENGRAM_PER_SOURCE (64)       connections one source address may hold
#   ENGRAM_BACKEND_MAXCONN (48)  requests engramd gets at once (< --threads)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
if (($# < 2)); then
  echo "usage: $0 ENGRAMD PUBLIC_HOST:PORT [ENGRAMD_FLAGS...]" >&2
  exit 2
fi
engramd=$1 public=$2
shift 2
command -v haproxy >/dev/null || {
  echo "haproxy is not installed (scripts/install_deps.sh installs it)" >&2
  exit 1
}
case "${public%:*}" in
  127.0.0.1 | localhost | "[::1]") ;;
  *)
    for a in "$@"; do
      if [[ "$a" == --no-auth ]]; then
        echo "--no-auth: refused on $public; every client could act as admin" >&2
        exit 2
      fi
    done
    ;;
esac
run=$(mktemp -d)
stop() {
  trap - EXIT INT TERM
  kill -TERM $(jobs -p) 2>/dev/null || true
  wait || true
  rm -rf "$run"
}
trap stop EXIT
trap 'exit 143' INT TERM
source "$root/scripts/lib.sh"
start_engramd "$run/port" "$engramd" --trusted-proxy 127.0.0.1 "$@"
export ENGRAM_PUBLIC=$public
export ENGRAM_BACKEND=127.0.0.1:$(cat "$run/port")
export ENGRAM_ERRORS=$root/deploy/haproxy/errors
export ENGRAM_HEADER_TIMEOUT=${ENGRAM_HEADER_TIMEOUT:-5s}
export ENGRAM_PER_SOURCE=${ENGRAM_PER_SOURCE:-64}
export ENGRAM_BACKEND_MAXCONN=${ENGRAM_BACKEND_MAXCONN:-48}
haproxy -db -f "$root/deploy/haproxy/engram.cfg" &
echo "engramd behind haproxy on http://$public (engramd on $ENGRAM_BACKEND)" >&2
# Either one ending ends both.
wait -n
