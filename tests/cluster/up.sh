#!/usr/bin/env bash
# The local cluster for tests and demos: PostgreSQL 15 (run as the postgres user, its cluster in
# DIR/pg), three tensepose-server replicas sharing it (replica0..2 with --id-prefix 0..2, as in
# docker/compose.yml) and nginx with docker/nginx-cluster.conf in front, all on free loopback
# ports; everything they write stays in DIR. Prints one JSON line
#   {"url": NGINX_URL, "replicas": [{"id", "pid", "http", "ws_port", "prefix"}], "postgres_pid",
#    "nginx_pid", "store": STORE_URI, "lease_seconds"}
# (also written to DIR/cluster.json). tests/cluster/down.sh DIR stops it all;
# tests/cluster/replica.sh DIR NAME restarts one replica with the same command line.
#
#   tests/cluster/up.sh DIR
#   TENSEPOSE_LEASE_SECONDS the replicas' --lease-seconds (default 3)
#   TENSEPOSE_SERVER_ARGS   extra flags for every replica (split on spaces)
#   TENSEPOSE_SERVER, PG_BIN, NGINX: the programs (tests/cluster/tools.sh)
# Exits 2 with a message when PostgreSQL or nginx is not installed, 1 when something does not
# start (the logs' last lines on stderr; what did start is stopped again).
set -uo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
[ $# -eq 1 ] || { echo "usage: tests/cluster/up.sh DIR" >&2; exit 2; }
mkdir -p "$1" && dir="$(cd "$1" && pwd)" || exit 1
[ -e "$dir/cluster.json" ] && { echo "up.sh: $dir already holds a cluster (tests/cluster/down.sh $dir)" >&2; exit 1; }

. "$here/tools.sh"
lease="${TENSEPOSE_LEASE_SECONDS:-3}"
[ -x "$pg_bin/initdb" ] && [ -x "$pg_bin/pg_ctl" ] ||
  { echo "up.sh: PostgreSQL 15 is not installed (Debian package postgresql-15; $pg_bin)" >&2; exit 2; }
[ -n "$nginx" ] && [ -x "$nginx" ] || { echo "up.sh: nginx is not installed (Debian package nginx)" >&2; exit 2; }
[ -x "$server" ] || { echo "up.sh: no server binary at $server (cmake --build --preset ci)" >&2; exit 2; }

fail() {
  echo "up.sh: $*" >&2
  for f in "$dir"/pg.log "$dir"/replica*.log "$dir"/nginx/error.log; do
    [ -s "$f" ] && { echo "---- $f (last lines)" >&2; tail -n 15 "$f" >&2; }
  done
  "$here/down.sh" "$dir" >/dev/null 2>&1
  exit 1
}

# PostgreSQL runs as the postgres user: root starts it through runuser, anyone else as itself.
as_postgres() {
  if [ "$(id -u)" -eq 0 ]; then runuser -u postgres -- "$@"; else "$@"; fi
}

read -r pg_port nginx_port p0 w0 p1 w1 p2 w2 < <(free_ports 8)

mkdir -p "$dir/pg" "$dir/nginx/tmp"
chmod 755 "$dir" "$dir/nginx"  # nginx workers run as another user when started by root
[ "$(id -u)" -eq 0 ] && chown postgres "$dir/pg"
chmod 700 "$dir/pg"
as_postgres "$pg_bin/initdb" -D "$dir/pg" -U postgres --auth=trust -E UTF8 >"$dir/pg-init.log" 2>&1 ||
  fail "initdb failed (see $dir/pg-init.log)"
touch "$dir/pg.log" && { [ "$(id -u)" -ne 0 ] || chown postgres "$dir/pg.log"; }
as_postgres "$pg_bin/pg_ctl" -D "$dir/pg" -l "$dir/pg.log" -w -t 30 \
  -o "-p $pg_port -k $dir/pg -c listen_addresses=127.0.0.1 -c fsync=off" start >/dev/null ||
  fail "PostgreSQL did not start"
as_postgres "$pg_bin/psql" -q -h 127.0.0.1 -p "$pg_port" -U postgres -d postgres \
  -c "CREATE DATABASE tensepose" || fail "could not create the database"
postgres_pid="$(head -n 1 "$dir/pg/postmaster.pid")"
store="postgresql://postgres@127.0.0.1:$pg_port/tensepose"

# One line per replica: NAME PREFIX HTTP_PORT WS_PORT, then the shared flags; replica.sh reads them.
{
  echo "replica0 0 $p0 $w0"
  echo "replica1 1 $p1 $w1"
  echo "replica2 2 $p2 $w2"
} >"$dir/replicas"
{
  echo "$server"
  printf '%s\n' --host 127.0.0.1 --web "$root/web_client" --public-stream-url "ws://127.0.0.1:$nginx_port" \
    --store "$store" --lease-seconds "$lease"
  # shellcheck disable=SC2086  # TENSEPOSE_SERVER_ARGS is a list of flags
  [ -n "${TENSEPOSE_SERVER_ARGS:-}" ] && printf '%s\n' ${TENSEPOSE_SERVER_ARGS}
} >"$dir/replica-command"

# replica0 first: it creates the schema before the others connect.
"$here/replica.sh" "$dir" replica0 start >/dev/null || fail "replica0 did not start"
"$here/replica.sh" "$dir" replica1 start >/dev/null || fail "replica1 did not start"
"$here/replica.sh" "$dir" replica2 start >/dev/null || fail "replica2 did not start"

python3 "$here/nginx_conf.py" "$root/docker/nginx-cluster.conf" "$dir/nginx" "$nginx_port" \
  "replica0=$p0:$w0" "replica1=$p1:$w1" "replica2=$p2:$w2" || fail "could not write the nginx configuration"
"$nginx" -t -q -p "$dir/nginx" -c "$dir/nginx/nginx.conf" -e "$dir/nginx/error.log" || fail "nginx -t failed"
setsid "$nginx" -p "$dir/nginx" -c "$dir/nginx/nginx.conf" -e "$dir/nginx/error.log" </dev/null >/dev/null 2>&1 &
nginx_pid=$!
echo "$nginx_pid" >"$dir/nginx.pid"
for _ in $(seq 1 50); do
  healthy "$nginx_port" && break
  kill -0 "$nginx_pid" 2>/dev/null || fail "nginx exited"
  sleep 0.2
done
healthy "$nginx_port" || fail "nginx does not answer /api/v1/health"

python3 - "$dir" "$nginx_port" "$postgres_pid" "$nginx_pid" "$store" "$lease" <<'PY'
import json, sys
d, port, pg_pid, nginx_pid, store, lease = sys.argv[1:]
replicas = []
for line in open(f"{d}/replicas"):
    name, prefix, http, ws = line.split()
    replicas.append({"id": name, "pid": int(open(f"{d}/{name}.pid").read()), "http": f"http://127.0.0.1:{http}",
                     "ws_port": int(ws), "prefix": prefix})
info = {"url": f"http://127.0.0.1:{port}", "replicas": replicas, "postgres_pid": int(pg_pid),
        "nginx_pid": int(nginx_pid), "store": store, "lease_seconds": float(lease)}
line = json.dumps(info)
open(f"{d}/cluster.json", "w").write(line + "\n")
print(line)
PY
