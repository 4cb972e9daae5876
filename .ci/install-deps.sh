#!/usr/bin/env bash
# Installs everything a fresh Debian 12 machine lacks to build, test and run Tensepose.
# Used by the README's commands, by CI (.ci/run) and by docker/Dockerfile: one list, one place.
#   .ci/install-deps.sh            build + test + runtime dependencies
#   .ci/install-deps.sh --runtime  only what the server needs at run time (slim image)
set -euo pipefail

runtime_only=0
[ "${1:-}" = "--runtime" ] && runtime_only=1

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi

RUNTIME_PACKAGES=(
  libopenmesh1 libdraco7 libcpp-httplib0.11 libsqlite3-0 libpq5 libssl3 zlib1g libbrotli1 ca-certificates
)
BUILD_PACKAGES=(
  build-essential cmake pkg-config git
  libopenmesh-dev libeigen3-dev libdraco-dev libcpp-httplib-dev nlohmann-json3-dev libboost-dev
  libsqlite3-dev libpq-dev postgresql-15 libssl-dev zlib1g-dev libbrotli-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  clang clang-format libclang-rt-14-dev
  nodejs npm chromium firefox-esr libegl1 libgl1-mesa-dri nginx
)

packages=("${RUNTIME_PACKAGES[@]}")
[ "$runtime_only" -eq 0 ] && packages+=("${BUILD_PACKAGES[@]}")

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
# Node.js may come from outside Debian (node and npm already on PATH): keep it.
if command -v node >/dev/null && command -v npm >/dev/null; then
  filtered=()
  for p in "${missing[@]}"; do [ "$p" = nodejs ] || [ "$p" = npm ] || filtered+=("$p"); done
  missing=("${filtered[@]}")
fi
if [ "${#missing[@]}" -gt 0 ]; then
  echo "install-deps: installing ${missing[*]}"
  $SUDO apt-get update
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y --no-install-recommends "${missing[@]}"
else
  echo "install-deps: all Debian packages present"
fi

if [ "$runtime_only" -eq 0 ]; then
  here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
  (cd "$here/web_client" && npm ci --no-audit --no-fund)
fi
