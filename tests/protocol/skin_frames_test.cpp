// Codec 4: the skin basis (its bytes, quantised weights and checks) and frames predicted by the
// linear blend it gives: smaller, exact to the grid, refused or decoded elsewhere (never
// crashed) when skin or joints do not match.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <numeric>

#include "frame_test_mesh.h"
#include "tensepose/protocol/frame_codec.h"
#include "tensepose/protocol/skin_basis.h"

namespace tp::protocol {
namespace {

// Weights rows of `rows` vertices: vertex v has min(v % 11, 10) influences of uneven weights
// (rows over kSkinInfluences are cut), joints (v + i) % joints.
struct Rows {
  std::vector<std::int32_t> offsets{0}, joint;
  std::vector<double> weight;
  SkinWeightsView view() const { return {offsets, joint, weight}; }
};
Rows uneven_rows(std::size_t rows, std::int32_t joints) {
  Rows r;
  for (std::size_t v = 0; v < rows; ++v) {
    const std::size_t n = v % 11;
    for (std::size_t i = 0; i < n; ++i) {
      r.joint.push_back(static_cast<std::int32_t>((v + i) % static_cast<std::size_t>(joints)));
      r.weight.push_back(1.0 / static_cast<double>(i + 1) + 1e-3 * static_cast<double>(v % 7));
    }
    r.offsets.push_back(static_cast<std::int32_t>(r.joint.size()));
  }
  return r;
}

std::vector<Vec3> origins(std::size_t joints) {
  std::vector<Vec3> out(joints);
  for (std::size_t j = 0; j < joints; ++j) out[j] = {0.1 * static_cast<double>(j), 1.0 / 3.0, -2.0};
  return out;
}

TEST(SkinBasis, KeepsTheLargestInfluencesWithWeightsSummingExactlyAndRoundTripsItsBytes) {
  const Rows rows = uneven_rows(300, 12);
  const SkinBasis skin = make_skin_basis(rows.view(), origins(12));
  ASSERT_EQ(skin.vertex_count(), 300u);
  EXPECT_NE(skin.version, 0u);
  for (std::size_t v = 0; v < 300; ++v) {
    const std::uint32_t begin = skin.offsets[v], end = skin.offsets[v + 1];
    EXPECT_EQ(end - begin, std::min<std::size_t>(v % 11, kSkinInfluences)) << v;
    std::uint32_t sum = 0;
    for (std::uint32_t e = begin; e < end; ++e) sum += skin.weight[e];
    if (end == begin) continue;
    EXPECT_EQ(sum, kSkinWeightOne) << v;
    // Largest first: joint v % 12 has weight 1 + ..., the largest of the row.
    EXPECT_EQ(skin.joint[begin], v % 12) << v;
  }
  const std::vector<std::uint8_t> bytes = encode_skin_basis(skin);
  auto read = read_skin_basis(bytes);
  ASSERT_TRUE(read.is_ok()) << read.error().message;
  EXPECT_EQ(read->version, skin.version);
  EXPECT_EQ(read->origins, skin.origins);  // float64: exact
  EXPECT_EQ(read->offsets, skin.offsets);
  EXPECT_EQ(read->joint, skin.joint);
  EXPECT_EQ(read->weight, skin.weight);
  // Same weights, same version (a restarted server keeps it); other weights, another.
  EXPECT_EQ(make_skin_basis(rows.view(), origins(12)).version, skin.version);
  Rows other = rows;
  other.weight[5] *= 2.0;
  EXPECT_NE(make_skin_basis(other.view(), origins(12)).version, skin.version);
}

TEST(SkinBasis, CorruptOrTruncatedBytesAreRefused) {
  const Rows rows = uneven_rows(40, 300);  // > 256 joints: u16 joint indices
  const std::vector<std::uint8_t> bytes =
      encode_skin_basis(make_skin_basis(rows.view(), origins(300)));
  ASSERT_TRUE(read_skin_basis(bytes).is_ok());
  auto refused = [&](std::vector<std::uint8_t> b, const std::string& why) {
    auto read = read_skin_basis(b);
    ASSERT_FALSE(read.is_ok()) << why;
    EXPECT_NE(read.error().message.find(why), std::string::npos) << read.error().message;
  };
  auto truncated = bytes;
  truncated.pop_back();
  refused(truncated, "length does not match");
  refused(std::vector<std::uint8_t>(bytes.begin(), bytes.begin() + 10), "shorter than its header");
  auto flipped = bytes;
  flipped.back() ^= 1;  // a weight changed: the contents no longer hash to the version
  refused(flipped, "version is not the hash");
  auto magic = bytes;
  magic[0] = 'X';
  refused(magic, "bad magic");
  auto old = bytes;
  old[4] = 4;
  refused(old, "protocol version 4");
  // A vertex count beyond the vertex bytes is refused before its rows are allocated (the fuzz
  // target found 620 million vertices in 70 bytes reserving 2.5 GB).
  auto many = bytes;
  many[15] = 0x25;
  refused(many, "more vertices than vertex bytes");
}

// shuffled_grid's part x > 0.5 turned by `angle` about the y axis through (0.5, 0, 0) and
// lifted by 0.2, blended linearly (Eqn. 3.8) with the rest over x in [0, 1]: a blend's
// non-rigid part everywhere in the band, which no rotation of the previous point predicts.
struct Blended {
  std::vector<double> xyz;
  std::vector<FrameJoint> joints;
  Rows rows;
};
Blended blended(const TestMesh& mesh, double angle) {
  Blended b{mesh.xyz,
            {{{0, 0, 0}, kIdentityRotation, true},
             {{0.5, 0, 0.2}, {0.0, std::sin(angle / 2), 0.0, std::cos(angle / 2)}, false}},
            {}};
  for (std::size_t v = 0; 3 * v < b.xyz.size(); ++v) {
    const double x = mesh.xyz[3 * v] - 0.5, z = mesh.xyz[3 * v + 2];
    const double w = std::clamp(mesh.xyz[3 * v], 0.0, 1.0);  // joint 1's weight
    b.xyz[3 * v] =
        (1 - w) * mesh.xyz[3 * v] + w * (0.5 + std::cos(angle) * x + std::sin(angle) * z);
    b.xyz[3 * v + 2] = (1 - w) * z + w * (0.2 - std::sin(angle) * x + std::cos(angle) * z);
    for (std::int32_t j = 0; j < 2; ++j) {
      const double wj = j == 0 ? 1 - w : w;
      if (wj <= 0) continue;
      b.rows.joint.push_back(j);
      b.rows.weight.push_back(wj);
    }
    b.rows.offsets.push_back(static_cast<std::int32_t>(b.rows.joint.size()));
  }
  return b;
}

// A served shuffled_grid(n, n) on the 14-bit grid around kBox, blended by `angle`, and its skin.
struct Scene {
  TestMesh mesh;
  QuantizationGrid grid;
  Served served;
  Blended b;
  SkinBasis skin;
};
Scene scene(int n, unsigned seed, double angle) {
  Scene s;
  s.mesh = shuffled_grid(n, n, 3, seed);
  s.grid = QuantizationGrid::around(kBox, 14);
  s.served = serve(s.mesh, s.grid);
  s.b = blended(s.mesh, angle);
  s.skin = make_skin_basis(s.b.rows.view(), {{0, 0, 0}, {0.5, 0, 0}});
  return s;
}

std::uint32_t payload(const std::vector<std::uint8_t>& frame) {
  return read_frame_header(frame).value().payload_bytes;
}

TEST(SkinFrames, BlendPredictedFrameIsAQuarterTheSizeAndDecodesWithinTheBound) {
  // Without the skin a frame holds the displacements themselves (hundreds of steps in the
  // band); with it, the residual is the weights' u16 rounding and the grid's: 0 or +-1.
  const auto [mesh, grid, served, b, skin] = scene(50, 13, 0.9);
  FrameEncoder encoder(grid, served.basis);
  const auto predicted = encoder.encode(1, 1, b.xyz, b.joints, &skin);
  const auto plain = encoder.encode(1, 1, b.xyz, b.joints);
  EXPECT_EQ(read_frame_header(predicted).value().skin_version, skin.version);
  EXPECT_EQ(read_frame_header(plain).value().skin_version, 0u);
  EXPECT_LT(4 * payload(predicted), payload(plain))
      << payload(predicted) << " vs " << payload(plain) << " payload bytes";
  auto decoded = decode_frame(predicted, served.basis, &skin);
  ASSERT_TRUE(decoded.is_ok()) << decoded.error().message;
  EXPECT_LE(worst_error(decoded->positions, b.xyz), grid.max_error() + 1e-6);
  auto without = decode_frame(plain, served.basis, &skin);  // version 0: the skin is not used
  ASSERT_TRUE(without.is_ok());
  EXPECT_EQ(without->positions, decoded->positions);
}

TEST(SkinFrames, AFrameIsNeverDecodedAgainstAnotherSkin) {
  const auto [mesh, grid, served, b, skin] = scene(20, 14, 0.5);
  const auto bytes = FrameEncoder(grid, served.basis).encode(1, 1, b.xyz, b.joints, &skin);
  auto missing = decode_frame(bytes, served.basis);
  ASSERT_FALSE(missing.is_ok());
  EXPECT_EQ(missing.error().code, ErrorCode::kConflict);  // the client fetches GET /skin
  SkinBasis other = skin;
  other.version ^= 0x10;
  auto stale = decode_frame(bytes, served.basis, &other);
  ASSERT_FALSE(stale.is_ok());
  EXPECT_EQ(stale.error().code, ErrorCode::kConflict);
  auto renamed = bytes;
  renamed[40] ^= 1;  // the header names another skin version
  EXPECT_EQ(decode_frame(renamed, served.basis, &skin).error().code, ErrorCode::kConflict);
  SkinBasis three = skin;  // a skin of three joints for a frame of two
  three.origins.push_back({0, 0, 0});
  auto counts = decode_frame(bytes, served.basis, &three);
  ASSERT_FALSE(counts.is_ok());
  EXPECT_EQ(counts.error().code, ErrorCode::kParseError);
}

TEST(SkinFrames, AbsurdJointRecordsDecodeWithoutOverflow) {
  // A corrupt record (finite, far from a unit quaternion, a huge position) makes predictions
  // infinite or NaN: those are taken as 0 steps, so the integers stay bounded (UBSan would flag
  // an overflowing cast) and encoder and decoder still agree: the frame is exact to the grid.
  const auto [mesh, grid, served, b, skin] = scene(10, 12, 0.0);
  const std::vector<FrameJoint> joints = {
      {{1e308, 0, 0}, {1e300, -1e300, 3.0, 1e200}, false},
      {{0, 0, 0}, {1e300, 1e300, 1e300, 1e300}, false}};  // inf - inf
  auto decoded = decode_frame(
      FrameEncoder(grid, served.basis).encode(1, 1, mesh.xyz, joints, &skin), served.basis, &skin);
  ASSERT_TRUE(decoded.is_ok()) << decoded.error().message;
  EXPECT_LE(worst_error(decoded->positions, mesh.xyz), grid.max_error() + 1e-6);
}

TEST(SkinFrames, CorruptedJointRecordsOrPayloadDecodeElsewhereOrAreRefused) {
  // The decoder predicts from the frame's own joint records: another rotation moves the blended
  // band by many steps (the prediction really is used; no state from an earlier frame).
  const auto [mesh, grid, served, b, skin] = scene(30, 11, 0.6);
  const auto bytes = FrameEncoder(grid, served.basis).encode(1, 1, b.xyz, b.joints, &skin);
  auto turned = bytes;
  const std::size_t w = kFrameHeaderBytes + kFrameJointBytes + 24 + 24;  // joint 1's w
  const std::uint64_t one = std::bit_cast<std::uint64_t>(1.0);
  for (std::size_t i = 0; i < 8; ++i) {
    turned[w + i] = static_cast<std::uint8_t>(one >> (8 * i));
    turned[w - 16 + i] = 0;  // joint 1's y
  }
  auto decoded = decode_frame(turned, served.basis, &skin);
  ASSERT_TRUE(decoded.is_ok());
  EXPECT_GT(worst_error(decoded->positions, b.xyz), 10 * grid.max_error());
  auto truncated = bytes;
  truncated.resize(bytes.size() - 7);
  EXPECT_FALSE(decode_frame(truncated, served.basis, &skin).is_ok());
  auto garbage = bytes;
  for (std::size_t i = kFrameHeaderBytes + 2 * kFrameJointBytes; i < garbage.size(); ++i) {
    garbage[i] = 0x5a;
  }
  EXPECT_FALSE(decode_frame(garbage, served.basis, &skin).is_ok());
}

}  // namespace
}  // namespace tp::protocol
