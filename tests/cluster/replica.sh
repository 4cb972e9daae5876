#!/usr/bin/env bash
# One replica of a cluster that tests/cluster/up.sh started in DIR, by name (replica0..2):
#   replica.sh DIR NAME start    start it with the command line up.sh recorded (its own ports,
#                                --replica-id NAME, --id-prefix), wait until /api/v1/health
#                                answers, print its pid (also in DIR/NAME.pid)
#   replica.sh DIR NAME stop     SIGTERM (the replica flushes and releases its leases), wait
#                                for the exit (SIGKILL after 20 s)
#   replica.sh DIR NAME restart  stop, then start
# The tests kill -9 / SIGSTOP replicas by the pid themselves.
set -uo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
[ $# -eq 3 ] || { echo "usage: tests/cluster/replica.sh DIR NAME start|stop|restart" >&2; exit 2; }
dir="$1" name="$2" action="$3"
line="$(grep "^$name " "$dir/replicas" 2>/dev/null)" || { echo "replica.sh: no replica $name in $dir" >&2; exit 2; }
read -r _ prefix http_port ws_port <<<"$line"
. "$here/tools.sh"

stop() {
  local pid
  pid="$(cat "$dir/$name.pid" 2>/dev/null)" || return 0
  kill -0 "$pid" 2>/dev/null || return 0
  kill -CONT "$pid" 2>/dev/null
  kill -TERM "$pid" 2>/dev/null
  for _ in $(seq 1 200); do kill -0 "$pid" 2>/dev/null || return 0; sleep 0.1; done
  kill -KILL "$pid" 2>/dev/null
  for _ in $(seq 1 50); do kill -0 "$pid" 2>/dev/null || return 0; sleep 0.1; done
}

start() {
  mapfile -t command <"$dir/replica-command"
  mkdir -p "$dir/$name-data"
  setsid "${command[@]}" --port "$http_port" --ws-port "$ws_port" --data "$dir/$name-data" \
    --replica-id "$name" --id-prefix "$prefix" </dev/null >>"$dir/$name.log" 2>&1 &
  local pid=$!
  echo "$pid" >"$dir/$name.pid"
  for _ in $(seq 1 150); do
    healthy "$http_port" && { echo "$pid"; return 0; }
    kill -0 "$pid" 2>/dev/null || { echo "replica.sh: $name exited at start (see $dir/$name.log)" >&2; return 1; }
    sleep 0.2
  done
  echo "replica.sh: $name does not answer /api/v1/health on port $http_port" >&2
  return 1
}

case "$action" in
  start) start ;;
  stop) stop ;;
  restart) stop && start ;;
  *) echo "replica.sh: unknown action $action (start, stop or restart)" >&2; exit 2 ;;
esac
