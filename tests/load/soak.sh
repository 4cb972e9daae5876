#!/usr/bin/env bash
# Soak under hostile load (issue 12): one tensepose-server, the load tool's good clients
# (4 sessions x 30 edits/s) for DURATION seconds, and meanwhile every second a hostile request
# (a 300 MB gzip bomb, an endless chunked body, a burst of 50 idle TCP connections to the
# WebSocket port, a session created and deleted, in the first minute also one created and
# kept), /health and /ready timed (curl's time_total) and the server's RSS sampled. Prints the
# load tool's report, the median, p99 and worst probe times (issue target: 100 ms), the RSS
# samples (flat after the first minute), and after a SIGTERM and a restart on the same data
# directory the sessions lost (acknowledged, never deleted, not there) and resurrected
# (deleted with 204, there again), before and after the restart.
#   tests/load/soak.sh build/ci/bin/tensepose-server [DURATION=300]
set -euo pipefail
BIN=${1:?usage: soak.sh PATH_TO_TENSEPOSE_SERVER [DURATION]}
DURATION=${2:-300}
HERE=$(cd "$(dirname "$0")" && pwd)
WORK=$(mktemp -d)
PORT=$((20000 + RANDOM % 20000))
start_server() {
  "$BIN" --port "$PORT" --ws-port $((PORT + 1)) --data "$WORK/data" --max-sessions 200 \
    --max-body-bytes 8000000 2>>"$WORK/server.log" &
  PID=$!
}
start_server
trap 'kill $PID 2>/dev/null || true; rm -rf "$WORK"' EXIT
BASE=http://127.0.0.1:$PORT
for _ in $(seq 100); do curl -sf "$BASE/api/v1/health" >/dev/null && break; sleep 0.1; done
head -c 300000000 /dev/zero | gzip -9 >"$WORK/bomb.gz"
# A session that must survive: created once, checked at the end.
KEEP=$(curl -sf -H 'Content-Type: application/json' -d '{"sample":"bar"}' "$BASE/api/v1/sessions")
KEEP_ID=$(echo "$KEEP" | sed 's/.*"id":"\([0-9a-f]*\)".*/\1/')
KEEP_TOKEN=$(echo "$KEEP" | sed 's/.*"token":"\([^"]*\)".*/\1/')

node --experimental-websocket "$HERE/tensepose-load.mjs" --url "$BASE" --pid "$PID" \
  --sessions 4 --rate 30 --duration "$DURATION" --window 60 >"$WORK/load.txt" 2>&1 &
LOAD=$!

: >"$WORK/probe.txt"
: >"$WORK/rss.txt"
echo "$KEEP_ID $KEEP_TOKEN" >"$WORK/kept.txt"  # acknowledged and never deleted
: >"$WORK/deleted.txt"                        # deleted with 204
end=$((SECONDS + DURATION))
i=0
while [ $SECONDS -lt $end ]; do
  for route in health ready; do
    curl -s -o /dev/null -w "$route %{http_code} %{time_total}\n" --max-time 5 \
      "$BASE/api/v1/$route" >>"$WORK/probe.txt" || echo "$route 000 5" >>"$WORK/probe.txt"
  done
  case $((i % 4)) in
    0) curl -s -o /dev/null --max-time 10 -H 'Content-Encoding: gzip' \
         -H 'Content-Type: application/json' --data-binary @"$WORK/bomb.gz" \
         "$BASE/api/v1/sessions" & ;;
    1) (head -c 20000000 /dev/zero | curl -s -o /dev/null --max-time 10 -H 'Transfer-Encoding: chunked' \
         -H 'Content-Type: application/json' --data-binary @- "$BASE/api/v1/sessions") & ;;
    2) (for _ in $(seq 50); do exec 3<>/dev/tcp/127.0.0.1/$((PORT + 1)) && sleep 2 & done; wait) & ;;
    3) # Kept sessions only in the first minute (15 of them): RSS should be flat after it.
       fates=deleted; [ $i -lt 60 ] && fates="kept deleted"
       for fate in $fates; do
         S=$(curl -s -H 'Content-Type: application/json' -d '{"sample":"bar"}' "$BASE/api/v1/sessions")
         case $S in *'"token"'*) ;; *) continue ;; esac
         SID=$(echo "$S" | sed 's/.*"id":"\([0-9a-f]*\)".*/\1/')
         STOK=$(echo "$S" | sed 's/.*"token":"\([^"]*\)".*/\1/')
         if [ $fate = kept ]; then
           echo "$SID $STOK" >>"$WORK/kept.txt"
         elif [ "$(curl -s -o /dev/null -w '%{http_code}' -X DELETE -H "Authorization: Bearer $STOK" \
                   "$BASE/api/v1/sessions/$SID")" = 204 ]; then
           echo "$SID $STOK" >>"$WORK/deleted.txt"
         fi
       done ;;
  esac
  if [ $((i % 15)) -eq 0 ]; then
    echo "$SECONDS $(awk '/VmRSS/{print $2}' /proc/$PID/status)" >>"$WORK/rss.txt"
  fi
  i=$((i + 1))
  sleep 1
done
wait $LOAD || true
sleep 10  # the last hostile requests (curl --max-time 10, idle sockets of 2 s)
cat "$WORK/load.txt"
for route in health ready; do
  bad=$(grep "^$route " "$WORK/probe.txt" | awk '$2 != 200' | wc -l)
  grep "^$route " "$WORK/probe.txt" | awk '{print $3}' | sort -n | awk -v r=$route -v bad="$bad" \
    '{t[++n] = $1} END {p99 = int(0.99 * n + 0.999); if (p99 < 1) p99 = 1
      printf "%s: %d probes, %d not 200, median %.1f ms, p99 %.1f ms, max %.1f ms\n", r, n,
      bad, 1000*t[int((n+1)/2)], 1000*t[p99], 1000*t[n]}'
done
echo "RSS (s kB):"; tr '\n' ';' <"$WORK/rss.txt"; echo
# Lost: acknowledged, never deleted, not 200. Resurrected: deleted with 204, not 404.
count_sessions() {
  local lost=0 back=0 id token
  while read -r id token; do
    [ "$(curl -s -o /dev/null -w '%{http_code}' -H "Authorization: Bearer $token" \
      "$BASE/api/v1/sessions/$id")" = 200 ] || lost=$((lost + 1))
  done <"$WORK/kept.txt"
  while read -r id token; do
    [ "$(curl -s -o /dev/null -w '%{http_code}' -H "Authorization: Bearer $token" \
      "$BASE/api/v1/sessions/$id")" = 404 ] || back=$((back + 1))
  done <"$WORK/deleted.txt"
  echo "$1: $(wc -l <"$WORK/kept.txt") kept sessions, $lost lost;" \
    "$(wc -l <"$WORK/deleted.txt") deleted, $back resurrected"
}
count_sessions "before restart"
kill -TERM $PID
wait $PID || true
start_server
for _ in $(seq 100); do curl -sf "$BASE/api/v1/health" >/dev/null && break; sleep 0.1; done
count_sessions "after restart"
