#!/usr/bin/env bash
# Stops the cluster tests/cluster/up.sh started in DIR: the replicas (SIGTERM, so they flush and
# release their leases; a stopped one is continued first), nginx, then PostgreSQL (pg_ctl stop
# -m fast). Only the processes whose pids up.sh recorded in DIR; DIR itself stays (logs).
#   tests/cluster/down.sh DIR
set -uo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
[ $# -eq 1 ] || { echo "usage: tests/cluster/down.sh DIR" >&2; exit 2; }
dir="$1"
root="$(cd "$here/../.." && pwd)"
. "$here/tools.sh"
if [ -f "$dir/replicas" ]; then
  while read -r name _; do
    "$here/replica.sh" "$dir" "$name" stop &
  done <"$dir/replicas"
  wait
fi
if pid="$(cat "$dir/nginx.pid" 2>/dev/null)" && kill -0 "$pid" 2>/dev/null; then
  kill -QUIT "$pid"
  for _ in $(seq 1 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
  kill -0 "$pid" 2>/dev/null && kill -KILL "$pid"
fi
if [ -f "$dir/pg/postmaster.pid" ]; then
  if [ "$(id -u)" -eq 0 ]; then
    runuser -u postgres -- "$pg_bin/pg_ctl" -D "$dir/pg" -m fast -w stop >/dev/null
  else
    "$pg_bin/pg_ctl" -D "$dir/pg" -m fast -w stop >/dev/null
  fi
fi
rm -f "$dir/cluster.json"
