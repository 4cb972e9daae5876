// libFuzzer target: tp::load_mesh_bytes for one mesh format, chosen at compile time with
// -DTP_FUZZ_FORMAT=kObj|kOff|kPly|kStl|kDrc|kGlb|kGltf (tests/fuzz/build.sh builds one binary
// per format). Every input must give a value or an error Status: no crash, leak or UB. A loaded
// mesh must also be internally consistent (face indices in range). GLB inputs also go through
// tp::read_rig_skeleton, which the server runs on every GLB upload (skin_skeleton).
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <span>

#include "tensepose/core/mesh_io.h"
#include "tensepose/core/rig.h"

#ifndef TP_FUZZ_FORMAT
#error define TP_FUZZ_FORMAT
#endif

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  tp::LoadOptions options;
  options.max_faces = 200'000;  // the server passes --max-faces; keep the fuzzer fast
  auto loaded = tp::load_mesh_bytes(std::span<const std::uint8_t>(data, size),
                                    tp::MeshFormat::TP_FUZZ_FORMAT, options);
  if (loaded.is_ok()) {
    const tp::Mesh& mesh = loaded.value().mesh;
    const auto v = mesh.num_vertices();
    for (Eigen::Index f = 0; f < mesh.num_faces(); ++f)
      for (int k = 0; k < 3; ++k)
        if (mesh.faces(f, k) < 0 || mesh.faces(f, k) >= v) std::abort();
  }
  if (tp::MeshFormat::TP_FUZZ_FORMAT == tp::MeshFormat::kGlb) {
    (void)tp::read_rig_skeleton(std::span<const std::uint8_t>(data, size)).is_ok();
  }
  return 0;
}
