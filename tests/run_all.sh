#!/usr/bin/env bash
# The whole test suite, as the README gives it and CI runs it: builds the release preset with
# warnings as errors, runs every C++ test (CTest), the load smoke, the docker/ and cluster tests
# (tests/cluster: PostgreSQL, three replicas, nginx), the web client's unit tests (node) and its
# end-to-end browser tests (headless Debian chromium and firefox-esr), a short libFuzzer run of
# every parser of user input, then the address/undefined-behaviour sanitizer build of the C++
# tests (all but the socket integration tests). Ends with one PASS/FAIL line per stage.
#
#   tests/run_all.sh            everything
#   TENSEPOSE_SKIP_FUZZ=1 ...   skip the fuzzing stage; FUZZ_RUNS=N sets its inputs per target
#   TENSEPOSE_SKIP_ASAN=1 ...   skip the sanitizer stage (faster local runs)
set -uo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
jobs="$(nproc)"
declare -a summary=()
status=0

stage() {
  local name="$1"; shift
  echo "==== $name"
  local start=$SECONDS
  if "$@"; then
    summary+=("PASS  $name ($((SECONDS - start)) s)")
  else
    summary+=("FAIL  $name ($((SECONDS - start)) s)")
    status=1
  fi
}

build() {
  local preset="$1"; shift
  cmake --preset "$preset" -DTENSEPOSE_WERROR=ON >/dev/null && cmake --build --preset "$preset" -j "$jobs" "$@"
}

layering() {
  # core and protocol know nothing of each other or of transports (ARCHITECTURE.md); both may
  # use core/common/ (tensepose/common/), which knows neither (nor JSON, Eigen, OpenMesh or a
  # transport).
  ! grep -rnE '#include *[<"](httplib\.h|nlohmann/|boost/beast|boost/asio|tensepose/protocol/|tensepose/bridge/)' core &&
  ! grep -rnE '#include *[<"](httplib\.h|boost/beast|boost/asio|tensepose/core/|tensepose/bridge/)' protocol &&
  ! grep -rnE '#include *[<"](httplib\.h|nlohmann/|boost/|Eigen/|OpenMesh/|tensepose/(core|protocol|bridge)/)' core/common
}

stage "layering: core and protocol stay independent" layering
stage "format: clang-format" bash -c "git ls-files '*.h' '*.cpp' | xargs clang-format --dry-run --Werror"
stage "build: release, -Werror" build ci
stage "tests: C++ (ctest)" ctest --preset ci -j "$jobs" --timeout 600
stage "tests: load smoke" tests/load/smoke.sh
stage "tests: docker files and nginx proxy" tests/docker/run.sh
stage "tests: cluster (PostgreSQL, 3 replicas, nginx)" tests/cluster/run.sh
stage "tests: web client units (node)" bash -c "cd web_client && npm test --silent"
if [ -d web_client/e2e ]; then
  stage "tests: web end-to-end (chromium)" bash -c \
    "cd web_client && TENSEPOSE_SERVER=\$PWD/../build/ci/bin/tensepose-server npm run e2e --silent"
  stage "tests: web end-to-end (firefox)" bash -c \
    "cd web_client && TENSEPOSE_SERVER=\$PWD/../build/ci/bin/tensepose-server npm run e2e:firefox --silent"
fi
if [ -z "${TENSEPOSE_SKIP_FUZZ:-}" ]; then
  # Every parser of user input under libFuzzer: the kept crash inputs replayed, then a short run
  # of fixed inputs (seeded, from the seed corpus alone: a pass here is a pass everywhere).
  stage "tests: fuzz (regressions, then ${FUZZ_RUNS:-20000} seeded inputs per target)" \
    env FUZZ_RUNS="${FUZZ_RUNS:-20000}" tests/fuzz/run.sh
fi
if [ -z "${TENSEPOSE_SKIP_ASAN:-}" ]; then
  # The engine, the wire codecs and the service (sessions, persistence, bridge) in-process:
  # where user input is parsed, geometry computed and sessions shared between threads. The
  # socket integration tests are not built here (they would add the HTTP/WebSocket server).
  stage "build: asan + ubsan (core, protocol, service)" \
    build asan --target core_tests protocol_tests server_service_tests
  stage "tests: core, protocol and service under asan + ubsan" \
    ctest --preset asan -j "$jobs" --timeout 900 -L "core|protocol|server"
fi

echo
echo "==== summary"
printf '%s\n' "${summary[@]}"
if [ "$status" -eq 0 ]; then echo "ALL PASSED"; else echo "SOME STAGES FAILED"; fi
exit "$status"
