#!/usr/bin/env bash
# Builds the libFuzzer targets (clang 14, -fsanitize=fuzzer,address,undefined) straight from the
# core/ and protocol/ sources into build/fuzz/ (no CMake; objects are reused when nothing they
# may include changed). Targets, one per parser of user input:
#   fuzz_mesh_{obj,off,ply,stl,drc,glb,gltf}  tp::load_mesh_bytes per mesh format
#   fuzz_skeleton, fuzz_pose, fuzz_session, fuzz_ws_message, fuzz_requests
#                                         parse_json + the protocol's *_from_json
#   fuzz_frame, fuzz_skin                 decode_frame (+ header, joints), read_skin_basis
# plus make_seeds (the seed-corpus writer). Usage: tests/fuzz/build.sh [-jN] (default -j2).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/../.."
jobs=2
[ "${1:-}" ] && jobs="${1#-j}"
CXX="${CXX:-clang++-14}"
out=build/fuzz
mkdir -p "$out/obj"
san="-fsanitize=address,undefined -fno-sanitize-recover=all"
common=(-std=c++20 -O1 -g -fno-omit-frame-pointer -DNDEBUG -w
  -Icore/common/include -Icore/include -Icore/src -Iprotocol/include -isystem /usr/include/eigen3)
# Only what the loaders and codecs need (the linker tells when this list is short).
sources=(core/common/src/*.cpp core/src/mesh/*.cpp core/src/io/*.cpp core/src/deform/{rig_import,shapes,skeleton}.cpp
  protocol/src/*.cpp)
newest_header="$(ls -t core/common/include/tensepose/common/*.h core/include/tensepose/core/*.h protocol/include/tensepose/protocol/*.h core/src/*/*.h protocol/src/*.h | head -1)"
compile() {  # src -> obj, skipped when up to date
  local src="$1" obj="$out/obj/$(echo "$1" | tr / _).o"
  if [ "$obj" -nt "$src" ] && [ "$obj" -nt "$newest_header" ] && [ "$obj" -nt tests/fuzz/build.sh ]; then return 0; fi
  echo "  CXX $src"
  $CXX "${common[@]}" $san -fsanitize=fuzzer-no-link -c "$src" -o "$obj"
}
export -f compile; export out newest_header CXX san
export common_str="${common[*]}"
compile_one() { local IFS=' '; read -ra common <<<"$common_str"; compile "$1"; }
export -f compile_one
printf '%s\n' "${sources[@]}" | xargs -P "$jobs" -I{} bash -c 'compile_one "$@"' _ {}
objs=()
for s in "${sources[@]}"; do objs+=("$out/obj/$(echo "$s" | tr / _).o"); done
libs=(/usr/lib/x86_64-linux-gnu/libOpenMeshCore.so /usr/lib/x86_64-linux-gnu/libdraco.so -lpthread)
link() {  # name, source, defines...
  local name="$1" src="$2"; shift 2
  if [ "$out/$name" -nt "$src" ] && [ "$out/$name" -nt tests/fuzz/frame_scene.h ] && [ "$out/$name" -nt "$out/obj" ] && [ "$out/$name" -nt tests/fuzz/build.sh ]; then return 0; fi
  echo "  LINK $name"
  $CXX "${common[@]}" $san -fsanitize=fuzzer "$@" "$src" "${objs[@]}" "${libs[@]}" -o "$out/$name"
}

for f in obj off ply stl drc glb gltf; do
  link "fuzz_mesh_$f" tests/fuzz/fuzz_mesh.cpp "-DTP_FUZZ_FORMAT=k${f^}" &
  [ "$(jobs -r | wc -l)" -ge "$jobs" ] && wait -n
done
for d in skeleton pose session ws_message requests; do
  link "fuzz_$d" tests/fuzz/fuzz_protocol.cpp "-DTP_FUZZ_DOC=$d" &
  [ "$(jobs -r | wc -l)" -ge "$jobs" ] && wait -n
done
for c in frame skin; do
  link "fuzz_$c" tests/fuzz/fuzz_frame.cpp "-DTP_FUZZ_CODEC=$c" &
  [ "$(jobs -r | wc -l)" -ge "$jobs" ] && wait -n
done
wait
if ! [ "$out/make_seeds" -nt tests/fuzz/make_seeds.cpp ] || ! [ "$out/make_seeds" -nt tests/fuzz/frame_scene.h ] || ! [ "$out/make_seeds" -nt "$out/obj" ]; then
  echo "  LINK make_seeds"
  $CXX "${common[@]}" $san tests/fuzz/make_seeds.cpp "${objs[@]}" "${libs[@]}" -o "$out/make_seeds"
fi
echo "fuzz targets in $out/"
