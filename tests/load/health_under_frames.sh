#!/usr/bin/env bash
# /health probe times while frame work keeps the server's cores busy, for one --worker-nice
# value (thread_priority.h): one tensepose-server, the load tool's sessions (12 x 30 edits/s,
# 40 s) and meanwhile 100 /health probes every 0.25 s (curl's time_total). Prints the probes'
# median, p90, p99 and worst, and the load tool's edit-to-frame line: run it with 0 and with 10
# one after the other to compare (the machine's load average matters: print it beside).
#   tests/load/health_under_frames.sh build/ci/bin/tensepose-server NICE
set -euo pipefail
BIN=${1:?usage: health_under_frames.sh PATH_TO_TENSEPOSE_SERVER NICE}
NICE=${2:?usage: health_under_frames.sh PATH_TO_TENSEPOSE_SERVER NICE}
HERE=$(cd "$(dirname "$0")" && pwd)
WORK=$(mktemp -d)
PORT=$((30000 + RANDOM % 20000))
"$BIN" --port "$PORT" --ws-port $((PORT + 1)) --data "$WORK/data" --worker-nice "$NICE" \
  --session-rate 0 2>"$WORK/server.log" &
PID=$!
trap 'kill $PID 2>/dev/null || true; rm -rf "$WORK"' EXIT
BASE=http://127.0.0.1:$PORT
for _ in $(seq 100); do curl -sf "$BASE/api/v1/health" >/dev/null && break; sleep 0.1; done
node --experimental-websocket "$HERE/tensepose-load.mjs" --url "$BASE" --sessions 12 --rate 30 \
  --duration 40 --window 40 >"$WORK/load.txt" 2>&1 &
LOAD=$!
sleep 6  # sessions created, frames flowing
for _ in $(seq 100); do
  curl -s -o /dev/null -w "%{time_total}\n" --max-time 5 "$BASE/api/v1/health" || echo 5
  sleep 0.25
done >"$WORK/probes.txt"
wait $LOAD || true
sort -n "$WORK/probes.txt" | awk -v nice="$NICE" '{t[++n] = $1} END {
  printf "--worker-nice %s: %d probes, median %.1f ms, p90 %.1f ms, p99 %.1f ms, max %.1f ms\n",
    nice, n, 1000*t[int((n+1)/2)], 1000*t[int(0.9*n)], 1000*t[int(0.99*n+0.999)], 1000*t[n]}'
grep -E "edit-to-frame|^errors" "$WORK/load.txt"
