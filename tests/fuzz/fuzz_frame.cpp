// libFuzzer targets for the binary codec 4 inputs a client reads (README section 6), chosen at
// compile time with -DTP_FUZZ_CODEC=frame|skin (tests/fuzz/build.sh builds one binary each):
//   frame: a WebSocket binary frame given to read_frame_header, read_frame_joints and
//          decode_frame against the session of frame_scene.h, with its skin and without;
//   skin:  the bytes of GET /skin given to read_skin_basis as they are, and again with their
//          version field set to the hash of the rest, so that mutations get past the hash
//          check into the joint and vertex sections. A skin that reads must encode to the
//          same bytes.
// Every input must give a value or an Error: no crash, leak or UB.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <span>
#include <vector>

#include "frame_scene.h"
#include "tensepose/protocol/frame_codec.h"
#include "tensepose/protocol/skin_basis.h"

namespace p = tp::protocol;

#define TP_CODEC_frame 1
#define TP_CODEC_skin 2
#define TP_CAT(a, b) a##b
#define TP_CODEC_ID(x) TP_CAT(TP_CODEC_, x)

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::span<const std::uint8_t> bytes(data, size);
#if TP_CODEC_ID(TP_FUZZ_CODEC) == TP_CODEC_frame
  static const tp::fuzz::FrameScene scene = tp::fuzz::make_frame_scene();
  auto header = p::read_frame_header(bytes);
  if (header) (void)p::read_frame_joints(bytes, header.value());
  for (const p::SkinBasis* skin : {&scene.skin, static_cast<const p::SkinBasis*>(nullptr)}) {
    auto frame = p::decode_frame(bytes, scene.basis, skin);
    if (frame && (frame->positions.size() != scene.basis.rest.size() ||
                  frame->joints.size() != frame->header.joint_count)) {
      std::abort();
    }
  }
#elif TP_CODEC_ID(TP_FUZZ_CODEC) == TP_CODEC_skin
  auto check = [](std::span<const std::uint8_t> b) {
    auto skin = p::read_skin_basis(b);
    if (skin && p::encode_skin_basis(skin.value()) != std::vector<std::uint8_t>(b.begin(), b.end()))
      std::abort();
  };
  check(bytes);
  if (size >= p::kSkinHeaderBytes) {
    std::vector<std::uint8_t> fixed(bytes.begin(), bytes.end());
    std::uint32_t h = 2166136261u;  // FNV-1a of everything after the version (skin_basis.h)
    for (std::size_t i = 12; i < size; ++i) h = (h ^ fixed[i]) * 16777619u;
    if (h == 0) h = 1;
    for (std::size_t i = 0; i < 4; ++i) fixed[8 + i] = static_cast<std::uint8_t>(h >> (8 * i));
    check(fixed);
  }
#else
#error unknown TP_FUZZ_CODEC
#endif
  return 0;
}
