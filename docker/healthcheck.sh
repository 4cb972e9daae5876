#!/usr/bin/env bash
# The image's HEALTHCHECK: GET /api/v1/health on the server's HTTP port must answer 200 with
# {"status":"ok"}. Plain bash (/dev/tcp) and coreutils, so the slim image needs no HTTP client.
#   TENSEPOSE_HEALTH_HOST (default 127.0.0.1), TENSEPOSE_PORT (default 8080)
# Exit 0 healthy, 1 not. tests/docker/run.sh runs this very file against a real server.
set -uo pipefail
host="${TENSEPOSE_HEALTH_HOST:-127.0.0.1}"
port="${TENSEPOSE_PORT:-8080}"
response="$(timeout 5 bash -c '
  exec 3<>"/dev/tcp/$0/$1" || exit 1
  printf "GET /api/v1/health HTTP/1.1\r\nHost: %s:%s\r\nConnection: close\r\n\r\n" "$0" "$1" >&3
  cat <&3' "$host" "$port" 2>/dev/null)" || exit 1
status_line="${response%%$'\r'*}"
case "$status_line" in
  "HTTP/1."?" 200"*) ;;
  *) echo "unhealthy: ${status_line:-no answer}"; exit 1 ;;
esac
if grep -Eq '"status" *: *"ok"' <<<"$response"; then exit 0; fi
echo "unhealthy: status is not ok"
exit 1
