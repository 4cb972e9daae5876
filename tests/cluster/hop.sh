#!/usr/bin/env bash
# The nginx hop's cost (README.md "Cluster"): two identical tensepose-servers, one reached
# directly, one through nginx running docker/nginx-cluster.conf (all three replica names mapped
# to it, so a request takes the map and the per-replica upstreams as in the cluster, and the
# server's --public-stream-url puts the WebSocket through nginx too). The load tool runs
# against them in turns (direct, nginx, direct, nginx, ...) so both see the same machine;
# prints one line per run and the medians of p50 and p99 edit-to-frame per path.
# A measurement, not a test: nothing is asserted.
#   tests/cluster/hop.sh [ROUNDS] [LOAD_TOOL_FLAGS...]   (default 3 rounds, --sessions 4
#                                                        --rate 30 --duration 10)
#   TENSEPOSE_SERVER, NGINX: the programs (tests/cluster/tools.sh)
set -uo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/../.."
root="$PWD"
. tests/cluster/tools.sh
[ -x "$server" ] && [ -n "$nginx" ] || { echo "hop.sh: needs $server and nginx" >&2; exit 2; }
rounds="${1:-3}"
shift $(($# > 0 ? 1 : 0))
flags=("$@")
[ ${#flags[@]} -gt 0 ] || flags=(--sessions 4 --rate 30 --duration 10)

tmp="$(mktemp -d)"
chmod 755 "$tmp"
mkdir -p "$tmp/nginx/tmp" "$tmp/direct" "$tmp/proxied"
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill -TERM "$p" 2>/dev/null; done
  for p in "${pids[@]}"; do wait "$p" 2>/dev/null; done
  rm -rf "$tmp"
}
trap cleanup EXIT
read -r d_http d_ws p_http p_ws n_port < <(free_ports 5)
"$server" --host 127.0.0.1 --port "$d_http" --ws-port "$d_ws" --data "$tmp/direct" --session-rate 0 \
  >"$tmp/direct.log" 2>&1 &
pids+=($!)
"$server" --host 127.0.0.1 --port "$p_http" --ws-port "$p_ws" --data "$tmp/proxied" --session-rate 0 \
  --public-stream-url "ws://127.0.0.1:$n_port" >"$tmp/proxied.log" 2>&1 &
pids+=($!)
python3 tests/cluster/nginx_conf.py docker/nginx-cluster.conf "$tmp/nginx" "$n_port" \
  "replica0=$p_http:$p_ws" "replica1=$p_http:$p_ws" "replica2=$p_http:$p_ws" || exit 1
"$nginx" -p "$tmp/nginx" -c "$tmp/nginx/nginx.conf" -e "$tmp/nginx/error.log" &
pids+=($!)
for port in "$d_http" "$p_http" "$n_port"; do
  for _ in $(seq 1 100); do healthy "$port" && break; sleep 0.2; done
done

run() {
  node --experimental-websocket --no-warnings tests/load/tensepose-load.mjs --url "$2" "${flags[@]}" \
    --json-file "$tmp/run.json" >/dev/null
  node -e '
    const r = JSON.parse(require("fs").readFileSync(process.argv[1], "utf8"));
    console.log(`${process.argv[2].padEnd(6)} p50 ${r.latency_ms.p50} p99 ${r.latency_ms.p99} ms, ${r.frames_per_s_per_session} frames/s per session, errors ${r.errors}`);
  ' "$tmp/run.json" "$1" | tee -a "$tmp/runs.txt"
}
echo "load tool ${flags[*]}, $rounds rounds, $(nproc) cores, load average $(cut -d' ' -f1-3 /proc/loadavg)"
for _ in $(seq 1 "$rounds"); do
  run direct "http://127.0.0.1:$d_http"
  run nginx "http://127.0.0.1:$n_port"
done
python3 - "$tmp/runs.txt" <<'PY'
import re, statistics, sys
runs = {}
for line in open(sys.argv[1]):
    m = re.match(r"(\w+)\s+p50 ([\d.]+) p99 ([\d.]+)", line)
    if m:
        runs.setdefault(m.group(1), []).append((float(m.group(2)), float(m.group(3))))
for path, values in runs.items():
    print(f"median over {len(values)} runs, {path}: p50 {statistics.median(v[0] for v in values):.2f} ms,"
          f" p99 {statistics.median(v[1] for v in values):.2f} ms")
PY
