#!/usr/bin/env bash
# The docker/ tests, no Docker engine needed (tests/run_all.sh runs this):
#  1. tests/docker/check_static.py: every file and path docker/Dockerfile, docker/compose.yml and
#     docker/nginx.conf name exists, and they agree with each other and with the server.
#  2. Debian's nginx with docker/nginx.conf (upstreams and listen moved to free loopback ports,
#     everything it writes in a temporary prefix) in front of a real tensepose-server; the
#     image's HEALTHCHECK script (docker/healthcheck.sh) against both, then a whole session
#     through nginx only (tests/docker/proxy_session.py: HTTP and WebSocket on one port), then
#     the edge limits (tests/docker/edge_limits.py: 413 for an oversized body, 429 for a flood
#     of session creations, slow-header clients cut while /health answers).
# Skips part 2 with a message when nginx or the server binary is absent.
#   TENSEPOSE_SERVER  the server binary (default build/ci/bin/tensepose-server, as run_all builds)
#   NGINX             the nginx binary (default /usr/sbin/nginx, else nginx on PATH)
set -uo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/../.."
root="$PWD"

echo "-- docker files: paths exist, Dockerfile / compose / nginx agree"
python3 tests/docker/check_static.py || exit 1

server="${TENSEPOSE_SERVER:-build/ci/bin/tensepose-server}"
nginx="${NGINX:-/usr/sbin/nginx}"
[ -x "$nginx" ] || nginx="$(command -v nginx || true)"
if [ -z "$nginx" ] || [ ! -x "$nginx" ]; then
  echo "SKIP  nginx proxy test: nginx is not installed (Debian package nginx)"; exit 0
fi
if [ ! -x "$server" ]; then
  echo "SKIP  nginx proxy test: no server binary at $server (build it: cmake --build --preset ci)"; exit 0
fi

echo "-- nginx ($("$nginx" -v 2>&1 | sed 's/.*: //')) with docker/nginx.conf in front of $server"
tmp="$(mktemp -d)"
chmod 755 "$tmp"  # nginx workers run as another user when started by root
mkdir -p "$tmp/tmp" "$tmp/data"
server_pid=""
nginx_pid=""
cleanup() {
  local rc=$?
  [ -n "$nginx_pid" ] && kill -TERM "$nginx_pid" 2>/dev/null
  [ -n "$server_pid" ] && kill -TERM "$server_pid" 2>/dev/null
  [ -n "$nginx_pid" ] && wait "$nginx_pid" 2>/dev/null
  [ -n "$server_pid" ] && wait "$server_pid" 2>/dev/null
  if [ "$rc" -ne 0 ]; then
    for f in server.log error.log access.log; do
      [ -s "$tmp/$f" ] && { echo "---- $f (last lines)"; tail -n 25 "$tmp/$f"; }
    done
  fi
  rm -rf "$tmp"
  exit "$rc"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

# Polls "$@" until it succeeds, at most $1 seconds; fails if the process $2 died meanwhile.
wait_until() {
  local limit="$1" pid="$2"; shift 2
  local deadline=$((SECONDS + limit))
  until "$@" >/dev/null 2>&1; do
    kill -0 "$pid" 2>/dev/null || return 1
    [ "$SECONDS" -lt "$deadline" ] || return 1
    sleep 0.2
  done
}
healthy() { TENSEPOSE_PORT="$1" docker/healthcheck.sh; }

# Three free loopback ports; another process may take one meanwhile, so try again then.
started=0
for attempt in 1 2 3; do
  read -r http_port ws_port proxy_port < <(python3 -c '
import socket
socks = [socket.socket() for _ in range(3)]
for s in socks: s.bind(("127.0.0.1", 0))
print(*(s.getsockname()[1] for s in socks))')
  "$root/$server" --host 127.0.0.1 --port "$http_port" --ws-port "$ws_port" \
    --data "$tmp/data" --web "$root/web_client" \
    --public-stream-url "ws://127.0.0.1:$proxy_port" >"$tmp/server.log" 2>&1 &
  server_pid=$!
  if ! wait_until 30 "$server_pid" healthy "$http_port"; then
    kill -TERM "$server_pid" 2>/dev/null; wait "$server_pid" 2>/dev/null; server_pid=""
    echo "note  server did not start on ports $http_port/$ws_port (attempt $attempt)"; continue
  fi
  python3 tests/docker/nginx_test_conf.py docker/nginx.conf "$tmp" "$http_port" "$ws_port" "$proxy_port" || exit 1
  "$nginx" -t -q -p "$tmp" -c "$tmp/nginx.conf" -e "$tmp/error.log" || exit 1
  "$nginx" -p "$tmp" -c "$tmp/nginx.conf" -e "$tmp/error.log" &
  nginx_pid=$!
  if wait_until 15 "$nginx_pid" healthy "$proxy_port"; then started=1; break; fi
  kill -TERM "$nginx_pid" 2>/dev/null; wait "$nginx_pid" 2>/dev/null; nginx_pid=""
  kill -TERM "$server_pid" 2>/dev/null; wait "$server_pid" 2>/dev/null; server_pid=""
  echo "note  nginx did not start on port $proxy_port (attempt $attempt)"
done
[ "$started" -eq 1 ] || { echo "FAIL  could not start the server and nginx"; exit 1; }
echo "ok    server on 127.0.0.1:$http_port (ws $ws_port), nginx on 127.0.0.1:$proxy_port"
echo "ok    docker/healthcheck.sh (the image's HEALTHCHECK) passes on the server and through nginx"
if healthy "$ws_port" >/dev/null; then echo "FAIL  healthcheck.sh passes on the WebSocket port"; exit 1; fi
echo "ok    docker/healthcheck.sh fails where there is no health endpoint (the ws port)"

python3 tests/docker/proxy_session.py --proxy "127.0.0.1:$proxy_port" --ws-port "$ws_port" --timeout 20 || exit 1
grep -Eq '"GET /api/v1/sessions/[0-9a-f]+/stream\?token=[^ ]+ HTTP/1\.1" 101 ' "$tmp/access.log" ||
  { echo "FAIL  nginx's access log has no upgraded stream request"; exit 1; }
echo "ok    nginx's access log has the upgraded stream (101) next to the API calls"
python3 tests/docker/edge_limits.py --proxy "127.0.0.1:$proxy_port" --http-threads 8 || exit 1
echo "docker tests: PASS"
