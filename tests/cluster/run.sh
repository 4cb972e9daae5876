#!/usr/bin/env bash
# The cluster tests (tests/run_all.sh stage "tests: cluster"): tests/cluster/up.sh in a temporary
# directory (PostgreSQL, three replicas with --lease-seconds 3, nginx), then
# tests/cluster/cluster_test.mjs against it (spread, kill -9 mid-drag, SIGSTOP past the lease,
# rolling restart under the load tool), then tests/cluster/down.sh. Skips with a message when
# PostgreSQL 15, nginx or the server binary is not installed.
#   tests/cluster/run.sh [TEST...]   spread kill stop down rolling (default all)
#   TENSEPOSE_KEEP=1   keep the cluster's directory (logs) afterwards
#   TENSEPOSE_SERVER, PG_BIN, NGINX: the programs (tests/cluster/tools.sh)
set -uo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/../.."
root="$PWD"
. tests/cluster/tools.sh
if [ ! -x "$pg_bin/initdb" ]; then echo "SKIP  cluster tests: PostgreSQL 15 is not installed (Debian package postgresql-15)"; exit 0; fi
if [ -z "$nginx" ] || [ ! -x "$nginx" ]; then echo "SKIP  cluster tests: nginx is not installed (Debian package nginx)"; exit 0; fi
if [ ! -x "$server" ]; then echo "SKIP  cluster tests: no server binary at $server (cmake --build --preset ci)"; exit 0; fi

dir="$(mktemp -d)"
cleanup() {
  local rc=$?
  tests/cluster/down.sh "$dir"
  if [ "$rc" -ne 0 ]; then
    for f in "$dir"/replica*.log "$dir"/nginx/error.log "$dir"/pg.log; do
      [ -s "$f" ] && { echo "---- $f (last lines)"; tail -n 20 "$f"; }
    done
  fi
  if [ -n "${TENSEPOSE_KEEP:-}" ]; then echo "kept $dir"; else rm -rf "$dir"; fi
  exit "$rc"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

# 200 sessions over three replicas are 67 each (default --max-sessions 64), all created from
# nginx's loopback address (default --session-rate 120 per minute).
TENSEPOSE_SERVER="$server" TENSEPOSE_LEASE_SECONDS=3 \
  TENSEPOSE_SERVER_ARGS="--max-sessions 256 --session-rate 0" tests/cluster/up.sh "$dir" >/dev/null || exit 1
echo "ok    cluster up: $(cat "$dir/cluster.json")"
node --experimental-websocket --no-warnings tests/cluster/cluster_test.mjs "$dir" "$@"
