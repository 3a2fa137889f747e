#!/usr/bin/env bash
# Installs what is missing, builds in Release, and starts the knowledge
# server engramd on var/engram.db at http://127.0.0.1:8080 (ENGRAM_LISTEN
# overrides), printing how to reach it. The first run writes
# var/tokens.txt with a fresh secret per role; later runs reuse it.
# Ctrl-C (SIGINT) or SIGTERM stops the server gracefully.
# ENGRAM_PROXY=haproxy serves it behind haproxy instead, the deployment for
# untrusted networks (docs/deployment.md, scripts/serve_proxied.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install_deps.sh
scripts/build.sh build Release -DENGRAM_WERROR=OFF
source scripts/lib.sh
ensure_tokens var/tokens.txt
LISTEN=${ENGRAM_LISTEN:-127.0.0.1:8080}
URL="http://${LISTEN}"
token() { token_of var/tokens.txt "$1"; }
cat <<MSG

engramd: knowledge base var/engram.db, listening on ${URL}
  console:  ${URL}/   (in a browser; paste a token from var/tokens.txt; docs/web.md)
  health:   curl ${URL}/healthz
  info:     curl -H "Authorization: Bearer $(token reader)" ${URL}/v1/info
  teacher:  export ENGRAM_URL=${URL} ENGRAM_TOKEN=$(token teacher)
            clients/curl/walkthrough.sh     (every teaching action, with curl)
  tokens:   var/tokens.txt (admin, teacher, robot, reader); API: docs/api.md
  stop:     Ctrl-C
MSG
if [[ "${ENGRAM_PROXY:-}" == haproxy ]]; then
  exec scripts/serve_proxied.sh build/server/engramd "${LISTEN}" \
    --db var/engram.db --tokens var/tokens.txt
fi
exec build/server/engramd --db var/engram.db --listen "${LISTEN}" --tokens var/tokens.txt
