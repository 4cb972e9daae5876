#!/usr/bin/env bash
# Load smoke (run_all.sh stage "tests: load smoke"): a short load run against a freshly spawned
# server (3 sessions x 30 edits/s x 3 s of the "bar" sample) that must end with errors == 0 and
# frames delivered on every session, then the hostile-client checks (tests/load/hostile.mjs).
# No timing assertions: this machine is shared.
#   tests/load/smoke.sh [SERVER_BINARY]   (default build/ci/bin/tensepose-server)
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/../.."
server="${1:-build/ci/bin/tensepose-server}"
[ -x "$server" ] || { echo "smoke: no server binary at $server" >&2; exit 1; }
node="node --experimental-websocket --no-warnings"
out="$(mktemp)"
trap 'rm -f "$out"' EXIT
$node tests/load/tensepose-load.mjs --spawn "$server" --sessions 3 --rate 30 --duration 3 \
  --json-file "$out"
node -e '
  const r = JSON.parse(require("fs").readFileSync(process.argv[1], "utf8"));
  if (r.errors !== 0) { console.error("smoke: errors", r.error_list); process.exit(1); }
  if (!(r.frames_delivered > 0)) { console.error("smoke: no frames"); process.exit(1); }
  console.log(`smoke: load ok (${r.frames_delivered} frames, p99 ${r.latency_ms.p99} ms, 0 errors)`);
' "$out"
if [ -f tests/load/hostile.mjs ]; then
  $node tests/load/hostile.mjs --spawn "$server"
fi
