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

# PostgreSQL 15's programs (Debian's postgresql-15).
pg_bin=/usr/lib/postgresql/15/bin

# as_pg CMD...: runs CMD as the unprivileged "postgres" user when root
# (initdb and postgres refuse to run as root), as is otherwise.
as_pg() {
  if ((EUID == 0)); then
    runuser -u postgres -- "$@"
  else
    "$@"
  fi
}

# start_private_postgres DIR PORT: a PostgreSQL server of its own in DIR
# (initdb on the first run, trust authentication for "postgres"), on a Unix
# socket in DIR only (PORT names the socket file; no TCP listener), started
# and waited for (30 s at most). Exits 1 with the server's log when it does
# not start. The data stays in DIR/data for the next run.
start_private_postgres() {
  local dir=$1 port=$2
  [[ -x $pg_bin/postgres ]] || {
    echo "PostgreSQL 15 is not installed (scripts/install_deps.sh installs it)" >&2
    exit 1
  }
  mkdir -p "$dir"
  ((EUID == 0)) && chown postgres: "$dir"
  if [[ ! -f $dir/data/PG_VERSION ]]; then
    as_pg "$pg_bin/initdb" -D "$dir/data" -U postgres --auth=trust \
      --encoding=UTF8 >"$dir/initdb.log" ||
      { cat "$dir/initdb.log" >&2; exit 1; }
  fi
  as_pg "$pg_bin/pg_ctl" -D "$dir/data" -l "$dir/postgres.log" -w -t 30 \
    -o "-k $dir -p $port -c listen_addresses=" start >/dev/null ||
    { tail -20 "$dir/postgres.log" >&2; exit 1; }
}

# stop_private_postgres DIR: stops start_private_postgres's server (fast).
stop_private_postgres() {
  as_pg "$pg_bin/pg_ctl" -D "$1/data" -m fast -w stop >/dev/null 2>&1 || true
}

# private_postgres_database DIR PORT NAME: creates database NAME on the
# server of DIR unless it exists, and prints its libpq URI.
private_postgres_database() {
  local dir=$1 port=$2 name=$3
  local psql=(psql -h "$dir" -p "$port" -U postgres -X -q -tA)
  if [[ -z $("${psql[@]}" -c "SELECT 1 FROM pg_database WHERE datname = '$name'") ]]; then
    "${psql[@]}" -c "CREATE DATABASE $name"
  fi
  echo "postgresql://postgres@/$name?host=$dir&port=$port"
}
