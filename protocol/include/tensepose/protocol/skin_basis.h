// The skin basis of a session (README section 6.2): what a client needs to compute the linear
// blend of Eqn. 3.8 itself, so a frame carries only the residual of that prediction. Sent once
// per weights computation (GET /sessions/{id}/skin), never per frame.
//
// Per joint k its rest frame origin c_k (float64: the hub centre the STGM turns the joint about;
// a frame's joint record gives the deformed origin p'_k and the rotation R_k relative to rest, so
// the joint moves a rest point x to p'_k + R_k (x - c_k), F'_k F_k^-1 of rig.h). Per vertex its
// kSkinInfluences largest weights, renormalised and quantised to u16 that sum to exactly
// kSkinWeightOne, with their joint indices.
//
// Bytes (little-endian): "TPSK" | u16 protocol version | u16 influences (kSkinInfluences) |
// u32 skin version | u32 vertices V | u32 joints J | u32 vertex bytes | J x 3 f64 origins |
// per vertex: u8 n (0..influences), n joint indices (u8 when J <= 256, else u16), n - 1 u16
// weights (the last is kSkinWeightOne minus the others). The skin version is the FNV-1a hash of
// everything after it (never 0: 0 names "no skin" in frame headers), so identical weights keep
// their version across restarts and different ones change it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "tensepose/protocol/error.h"
#include "tensepose/protocol/types.h"

namespace tp::protocol {

inline constexpr std::size_t kSkinInfluences = 8;
inline constexpr std::uint32_t kSkinWeightOne = 65535;
inline constexpr std::size_t kSkinHeaderBytes = 24;

struct SkinBasis {
  std::uint32_t version = 0;  // FNV-1a of the encoded body, != 0
  std::vector<Vec3> origins;  // c_k per joint
  // CSR rows per vertex, at most kSkinInfluences entries, weights summing to kSkinWeightOne.
  std::vector<std::uint32_t> offsets;  // V + 1
  std::vector<std::uint16_t> joint;
  std::vector<std::uint16_t> weight;

  std::size_t vertex_count() const { return offsets.empty() ? 0 : offsets.size() - 1; }
};

// Sparse weights as the weights computation gives them (rows per vertex: joint indices below
// origins.size() and positive weights; a row may be empty, the vertex keeps its rest position).
struct SkinWeightsView {
  std::span<const std::int32_t> offsets;
  std::span<const std::int32_t> joint;
  std::span<const double> weight;
};

// The largest kSkinInfluences weights of every row (ties to the lower joint), renormalised and
// rounded to integers summing to kSkinWeightOne (the largest takes the rounding remainder);
// entries rounded to 0 are dropped. Sets the version.
SkinBasis make_skin_basis(const SkinWeightsView& weights, std::vector<Vec3> origins);

std::vector<std::uint8_t> encode_skin_basis(const SkinBasis& skin);
// Checks magic, protocol version, influences, lengths, that the version is the body's hash,
// finite origins, joint indices below J and rows whose weights sum to kSkinWeightOne.
Result<SkinBasis> read_skin_basis(std::span<const std::uint8_t> bytes);

}  // namespace tp::protocol
