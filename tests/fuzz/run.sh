#!/usr/bin/env bash
# Short fuzzing run of every target (tests/fuzz/build.sh builds them): replays the regression
# inputs of tests/fuzz/regressions/<target>/ (crashes found earlier, kept), then fuzzes each
# target for FUZZ_SECONDS (default 10) from the seed corpus that make_seeds writes (small meshes of
# each format from our own writers, sample documents) plus the corpus kept in build/fuzz/corpus/.
# A crash fails the run; its input is copied to tests/fuzz/regressions/<target>/ to be committed.
# With FUZZ_RUNS=N each target instead runs N inputs from seed FUZZ_SEED (default 1) on the seed
# corpus alone: the same inputs on every machine, so a pass here is a pass in CI (tests/run_all.sh).
#   tests/fuzz/run.sh [TARGET...]        FUZZ_SECONDS=300 tests/fuzz/run.sh   (a longer run)
#   FUZZ_RUNS=20000 tests/fuzz/run.sh    (the reproducible run CI makes)
set -uo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/../.."
secs="${FUZZ_SECONDS:-10}"
runs="${FUZZ_RUNS:-}"
tests/fuzz/build.sh || exit 1
out=build/fuzz
rm -rf "$out/seeds" && "$out/make_seeds" "$out/seeds" || exit 1
targets=("$@")
[ ${#targets[@]} -eq 0 ] && targets=(mesh_obj mesh_off mesh_ply mesh_stl mesh_drc mesh_glb mesh_gltf skeleton pose session ws_message requests frame skin)
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:${ASAN_OPTIONS:-}"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
status=0
summary=()
for t in "${targets[@]}"; do
  bin="$out/fuzz_$t"
  reg="tests/fuzz/regressions/$t"
  corpus="$out/corpus/$t"
  limit=(-max_total_time="$secs")
  if [ -n "$runs" ]; then
    corpus="$out/fixed-corpus/$t"  # starts empty every time: only the seeds and the seed matter
    rm -rf "$corpus"
    limit=(-runs="$runs" -seed="${FUZZ_SEED:-1}")
  fi
  mkdir -p "$corpus" "$out/artifacts"
  dict=()
  case "$t" in mesh_gltf) dict=(-dict=tests/fuzz/json.dict) ;; mesh_* | frame | skin) ;; *) dict=(-dict=tests/fuzz/json.dict) ;; esac
  if compgen -G "$reg/*" >/dev/null; then
    if ! "$bin" -runs=1 -timeout=10 -rss_limit_mb=2048 "$reg"/* >"$out/$t.replay.log" 2>&1; then
      summary+=("FAIL  $t: a regression input crashes again (see $out/$t.replay.log)"); status=1; continue
    fi
  fi
  log="$out/$t.log"
  rm -f "$out/artifacts/$t-"*  # only this run's findings are kept below
  "$bin" "${limit[@]}" -timeout=10 -rss_limit_mb=2048 -max_len=65536 -print_final_stats=1 \
    -artifact_prefix="$out/artifacts/$t-" "${dict[@]}" "$corpus" "$out/seeds/$t" >"$log" 2>&1
  rc=$?
  executed="$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$')"
  cov="$(grep -oE 'cov: [0-9]+' "$log" | tail -1)"
  if [ $rc -ne 0 ]; then
    mkdir -p "$reg"
    for a in "$out/artifacts/$t-"*; do [ -f "$a" ] && cp "$a" "$reg/" && echo "kept $a in $reg/"; done
    summary+=("FAIL  $t: rc $rc after ${executed:-?} runs (see $log)"); status=1
  else
    how="in ${secs} s"
    [ -n "$runs" ] && how="from seed ${FUZZ_SEED:-1}"
    summary+=("ok    $t: ${executed:-?} runs $how, ${cov:-cov ?}, corpus $(ls "$corpus" | wc -l)")
  fi
done
printf '%s\n' "${summary[@]}"
exit $status
