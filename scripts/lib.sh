# Pieces the start scripts share (scripts/run.sh, scripts/serve_proxied.sh,
# scripts/fleet.sh); sourced, not run.

# ensure_tokens FILE: writes FILE with a fresh secret per role (admin,
# teacher, robot, reader) unless it exists; later runs reuse it.
ensure_tokens() {
  local file=$1
  [[ -f "$file" ]] && return 0
  mkdir -p "$(dirname "$file")"
  (
    umask 077
    {
      echo "# name role secret (engramd --tokens); keep this file private"
      for role in admin teacher robot reader; do
        echo "$role $role egt_$(od -An -N32 -tx1 /dev/urandom | tr -d ' \n')"
      done
    } > "$file"
  )
}

# token FILE ROLE: the secret of ROLE's token in FILE.
token_of() { awk -v r="$2" '$2 == r { print $3 }' "$1"; }

# start_engramd PORT_FILE ENGRAMD [FLAGS...]: starts ENGRAMD in the
# background on a free loopback port (written to PORT_FILE) and waits up to
# 30 s for it to listen; the caller's $! is engramd's pid. Exits 1 when it
# does not start.
start_engramd() {
  local port_file=$1 engramd=$2
  shift 2
  rm -f "$port_file"
  "$engramd" --listen 127.0.0.1:0 --port-file "$port_file" "$@" &
  local pid=$!
  for _ in $(seq 300); do
    [[ -s "$port_file" ]] && return 0
    kill -0 "$pid" 2>/dev/null || { echo "engramd did not start" >&2; exit 1; }
    sleep 0.1
  done
  echo "engramd did not listen in 30 s" >&2
  exit 1
}
