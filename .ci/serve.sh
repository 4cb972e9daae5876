#!/usr/bin/env bash
# The README's first command: installs what is missing, builds the release preset and starts
# tensepose-server with the posing UI, a generated sample ready to open. Prints the URL.
#   .ci/serve.sh [--port 8080] [--data DIR] [any other tensepose-server flag]
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
.ci/install-deps.sh
cmake --preset release >/dev/null
cmake --build --preset release -j "$(nproc)" --target tensepose-server tensepose
port=8080
args=("$@")
for ((i = 0; i < ${#args[@]}; ++i)); do [ "${args[i]}" = "--port" ] && port="${args[i + 1]}"; done
mkdir -p "${TENSEPOSE_DATA:-$HOME/.local/share/tensepose}"
echo "Tensepose: open http://localhost:${port}/?sample=creature to pose the generated creature"
echo "           (or http://localhost:${port}/ to pick a sample or upload a mesh)."
exec build/release/bin/tensepose-server --port "$port" --web web_client \
  --data "${TENSEPOSE_DATA:-$HOME/.local/share/tensepose}" "$@"
