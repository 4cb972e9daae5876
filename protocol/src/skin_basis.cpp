// The skin basis: top influences, quantised weights, bytes and their checks (skin_basis.h).
#include "tensepose/protocol/skin_basis.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <numeric>
#include <string>

#include "little_endian.h"
#include "tensepose/protocol/version.h"

namespace tp::protocol {
namespace {

inline constexpr std::array<std::uint8_t, 4> kSkinMagic = {'T', 'P', 'S', 'K'};
inline constexpr std::size_t kVersionAt = 8;  // the hash covers every byte after the version

std::uint32_t fnv1a(std::span<const std::uint8_t> bytes) {
  std::uint32_t h = 2166136261u;
  for (std::uint8_t b : bytes) h = (h ^ b) * 16777619u;
  return h == 0 ? 1 : h;
}

std::size_t index_bytes(std::size_t joints) { return joints <= 256 ? 1 : 2; }

Error skin_error(std::string message) {
  return Error{ErrorCode::kParseError, "skin basis: " + std::move(message), ""};
}

}  // namespace

SkinBasis make_skin_basis(const SkinWeightsView& weights, std::vector<Vec3> origins) {
  SkinBasis skin;
  skin.origins = std::move(origins);
  const std::size_t vertices = weights.offsets.empty() ? 0 : weights.offsets.size() - 1;
  skin.offsets.assign(1, 0);
  std::vector<std::size_t> row;
  for (std::size_t v = 0; v < vertices; ++v) {
    row.resize(static_cast<std::size_t>(weights.offsets[v + 1] - weights.offsets[v]));
    std::iota(row.begin(), row.end(), static_cast<std::size_t>(weights.offsets[v]));
    std::sort(row.begin(), row.end(), [&](std::size_t a, std::size_t b) {
      if (weights.weight[a] != weights.weight[b]) return weights.weight[a] > weights.weight[b];
      return weights.joint[a] < weights.joint[b];
    });
    row.resize(std::min(row.size(), kSkinInfluences));
    double total = 0.0;
    for (std::size_t e : row) total += weights.weight[e];
    const std::size_t first = skin.joint.size();
    std::uint32_t sum = 0;
    for (std::size_t e : row) {
      const auto q = static_cast<std::uint32_t>(
          std::floor(weights.weight[e] / total * static_cast<double>(kSkinWeightOne) + 0.5));
      if (q == 0) continue;
      skin.joint.push_back(static_cast<std::uint16_t>(weights.joint[e]));
      skin.weight.push_back(static_cast<std::uint16_t>(q));
      sum += q;
    }
    if (skin.joint.size() > first) {  // the largest takes the remainder: the sum is exact
      skin.weight[first] = static_cast<std::uint16_t>(skin.weight[first] + kSkinWeightOne - sum);
    }
    skin.offsets.push_back(static_cast<std::uint32_t>(skin.joint.size()));
  }
  const std::vector<std::uint8_t> bytes = encode_skin_basis(skin);
  skin.version = le::get32(&bytes[kVersionAt]);
  return skin;
}

std::vector<std::uint8_t> encode_skin_basis(const SkinBasis& skin) {
  const std::size_t joints = skin.origins.size(), vertices = skin.vertex_count();
  const std::size_t ib = index_bytes(joints);
  std::size_t vertex_bytes = vertices;
  for (std::size_t v = 0; v < vertices; ++v) {
    const std::size_t n = skin.offsets[v + 1] - skin.offsets[v];
    vertex_bytes += n * ib + (n > 0 ? 2 * (n - 1) : 0);
  }
  std::vector<std::uint8_t> out(kSkinHeaderBytes + 24 * joints + vertex_bytes);
  std::copy(kSkinMagic.begin(), kSkinMagic.end(), out.begin());
  le::put16(&out[4], kProtocolVersion);
  le::put16(&out[6], static_cast<std::uint16_t>(kSkinInfluences));
  le::put32(&out[12], static_cast<std::uint32_t>(vertices));
  le::put32(&out[16], static_cast<std::uint32_t>(joints));
  le::put32(&out[20], static_cast<std::uint32_t>(vertex_bytes));
  std::uint8_t* p = out.data() + kSkinHeaderBytes;
  for (const Vec3& c : skin.origins) {
    for (double x : c) {
      le::put64(p, std::bit_cast<std::uint64_t>(x));
      p += 8;
    }
  }
  for (std::size_t v = 0; v < vertices; ++v) {
    const std::uint32_t begin = skin.offsets[v], end = skin.offsets[v + 1];
    *p++ = static_cast<std::uint8_t>(end - begin);
    for (std::uint32_t e = begin; e < end; ++e) {
      if (ib == 1) {
        *p++ = static_cast<std::uint8_t>(skin.joint[e]);
      } else {
        le::put16(p, skin.joint[e]);
        p += 2;
      }
    }
    for (std::uint32_t e = begin; e + 1 < end; ++e) {
      le::put16(p, skin.weight[e]);
      p += 2;
    }
  }
  le::put32(&out[kVersionAt], fnv1a(std::span(out).subspan(kVersionAt + 4)));
  return out;
}

Result<SkinBasis> read_skin_basis(std::span<const std::uint8_t> bytes) {
  if (bytes.size() < kSkinHeaderBytes) return skin_error("shorter than its header");
  if (!std::equal(kSkinMagic.begin(), kSkinMagic.end(), bytes.begin())) {
    return skin_error("bad magic");
  }
  if (le::get16(&bytes[4]) != kProtocolVersion) {
    return skin_error("protocol version " + std::to_string(le::get16(&bytes[4])));
  }
  if (le::get16(&bytes[6]) != kSkinInfluences) return skin_error("unsupported influence count");
  SkinBasis skin;
  skin.version = le::get32(&bytes[kVersionAt]);
  const std::size_t vertices = le::get32(&bytes[12]), joints = le::get32(&bytes[16]);
  const std::size_t vertex_bytes = le::get32(&bytes[20]);
  if (bytes.size() != kSkinHeaderBytes + 24 * std::uint64_t{joints} + vertex_bytes) {
    return skin_error("length does not match its joint and vertex sections");
  }
  if (vertices > vertex_bytes) {  // every vertex takes at least its count byte
    return skin_error("more vertices than vertex bytes");
  }
  if (skin.version != fnv1a(bytes.subspan(kVersionAt + 4))) {
    return skin_error("version is not the hash of its contents");
  }
  const std::uint8_t* p = bytes.data() + kSkinHeaderBytes;
  skin.origins.resize(joints);
  for (Vec3& c : skin.origins) {
    for (double& x : c) {
      x = std::bit_cast<double>(le::get64(p));
      p += 8;
      if (!std::isfinite(x)) return skin_error("a joint origin is not finite");
    }
  }
  const std::uint8_t* end = bytes.data() + bytes.size();
  const std::size_t ib = index_bytes(joints);
  skin.offsets.reserve(vertices + 1);
  skin.offsets.push_back(0);
  for (std::size_t v = 0; v < vertices; ++v) {
    if (p == end) return skin_error("vertex section ends early");
    const std::size_t n = *p++;
    if (n > kSkinInfluences) return skin_error("vertex " + std::to_string(v) + " has too many");
    const std::size_t row = n * ib + (n > 0 ? 2 * (n - 1) : 0);
    if (static_cast<std::size_t>(end - p) < row) return skin_error("vertex section ends early");
    for (std::size_t i = 0; i < n; ++i, p += ib) {
      const std::uint16_t j = ib == 1 ? *p : le::get16(p);
      if (j >= joints) return skin_error("vertex " + std::to_string(v) + " names no joint");
      skin.joint.push_back(j);
    }
    std::uint32_t sum = 0;
    for (std::size_t i = 0; i + 1 < n; ++i, p += 2) {
      skin.weight.push_back(le::get16(p));
      sum += skin.weight.back();
    }
    if (n > 0) {
      if (sum > kSkinWeightOne) return skin_error("vertex " + std::to_string(v) + " sums over 1");
      skin.weight.push_back(static_cast<std::uint16_t>(kSkinWeightOne - sum));
    }
    skin.offsets.push_back(static_cast<std::uint32_t>(skin.joint.size()));
  }
  if (p != end) return skin_error("vertex section is longer than its vertices");
  return skin;
}

}  // namespace tp::protocol
