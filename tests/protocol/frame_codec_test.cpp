// Frames and Draco meshes: the byte layout of the header, vertex order kept, positions within
// the documented quantization bound, bad frames refused.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "tensepose/protocol/frame_codec.h"
#include "tensepose/protocol/mesh_codec.h"

namespace tp::protocol {
namespace {

std::vector<double> random_points(std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 2.0);
  std::vector<double> xyz(3 * n);
  for (auto& v : xyz) v = u(rng);
  return xyz;
}

const Box kBox{{-1, -1, -1}, {2, 2, 2}};

TEST(FrameHeader, LayoutIsLittleEndianByteForByte) {
  FrameHeader h;
  h.frame = 14;
  h.edit_seq = 41;
  h.vertex_count = 1442;
  h.payload_bytes = 2210;
  std::array<std::uint8_t, kFrameHeaderBytes> bytes{};
  write_frame_header(h, bytes);
  const std::array<std::uint8_t, kFrameHeaderBytes> expected = {
      'T', 'P', 'F', 'R', 1, 0, 1, 0, 14, 0, 0, 0, 41, 0, 0, 0, 0xa2, 0x05, 0, 0, 0xa2, 0x08, 0, 0};
  EXPECT_EQ(bytes, expected);
}

TEST(FrameCodec, DecodedPositionsAreInVertexOrderWithinTheQuantizationBound) {
  // Random points: any reordering by the encoder would show up as a large error.
  const std::size_t n = 5000;
  auto xyz = random_points(n, 1);
  auto grid = QuantizationGrid::around(kBox, 14);
  FrameEncoder encoder(grid, n);
  auto bytes = encoder.encode(3, 99, xyz);
  auto decoded = decode_frame(bytes);
  ASSERT_TRUE(decoded.is_ok()) << decoded.error().message;
  EXPECT_EQ(decoded->header.frame, 3u);
  EXPECT_EQ(decoded->header.edit_seq, 99u);
  EXPECT_EQ(decoded->header.vertex_count, n);
  ASSERT_EQ(decoded->positions.size(), 3 * n);
  // Bound: step / 2, plus float32 rounding of values of magnitude <= 8 (about 1e-6).
  const double bound = grid.max_error() + 1e-6;
  double worst = 0.0;
  for (std::size_t i = 0; i < 3 * n; ++i) {
    worst = std::max(worst, std::abs(decoded->positions[i] - xyz[i]));
  }
  EXPECT_LE(worst, bound);
}

TEST(FrameCodec, GridIsTheRestBoxGrownByItsDiagonal) {
  auto grid = QuantizationGrid::around(kBox, 14);
  const double d = std::sqrt(27.0);
  EXPECT_NEAR(grid.origin[0], -1.0 - d, 1e-12);
  EXPECT_NEAR(grid.range, 3.0 + 2.0 * d, 1e-12);
  EXPECT_NEAR(grid.step(), grid.range / 16383.0, 1e-15);
  // README section 7: max_error <= 9.2e-5 of the diagonal at 14 bits.
  EXPECT_LE(grid.max_error(), 9.2e-5 * d);
}

TEST(FrameCodec, PointsOutsideTheGridAreClampedToItsEdge) {
  auto grid = QuantizationGrid::around(kBox, 14);
  std::vector<double> xyz = {1000.0, 0.0, -1000.0};
  FrameEncoder encoder(grid, 1);
  auto decoded = decode_frame(encoder.encode(1, 1, xyz));
  ASSERT_TRUE(decoded.is_ok());
  EXPECT_NEAR(decoded->positions[0], grid.origin[0] + grid.range, grid.max_error() + 1e-5);
  EXPECT_NEAR(decoded->positions[2], grid.origin[2], grid.max_error() + 1e-5);
}

TEST(FrameCodec, SamePositionsGiveIdenticalBytes) {
  auto xyz = random_points(100, 2);
  FrameEncoder encoder(QuantizationGrid::around(kBox), 100);
  auto a = encoder.encode(1, 1, xyz);
  auto b = encoder.encode(1, 1, xyz);
  EXPECT_EQ(a, b);
}

TEST(FrameCodec, TruncatedOrCorruptFramesAreRefused) {
  auto xyz = random_points(200, 3);
  FrameEncoder encoder(QuantizationGrid::around(kBox), 200);
  auto bytes = encoder.encode(1, 1, xyz);
  auto truncated = bytes;
  truncated.resize(bytes.size() - 5);
  EXPECT_FALSE(decode_frame(truncated).is_ok());
  EXPECT_FALSE(decode_frame(std::vector<std::uint8_t>(bytes.begin(), bytes.begin() + 10)).is_ok());
  auto bad_magic = bytes;
  bad_magic[0] = 'X';
  EXPECT_FALSE(decode_frame(bad_magic).is_ok());
  auto bad_version = bytes;
  bad_version[4] = 2;
  EXPECT_FALSE(decode_frame(bad_version).is_ok());
  auto garbage = bytes;
  for (std::size_t i = kFrameHeaderBytes; i < garbage.size(); ++i) garbage[i] = 0x5a;
  EXPECT_FALSE(decode_frame(garbage).is_ok());
}

TEST(MeshCodec, SequentialMeshKeepsVertexOrderAndFaces) {
  const std::size_t n = 300;
  auto xyz = random_points(n, 4);
  std::vector<std::int32_t> faces;
  for (std::int32_t i = 0; i + 2 < static_cast<std::int32_t>(n); i += 3) {
    faces.insert(faces.end(), {i + 2, i, i + 1});
  }
  auto lossless = decode_draco_mesh(encode_draco_mesh(xyz, faces, nullptr));
  ASSERT_TRUE(lossless.is_ok()) << lossless.error().message;
  ASSERT_EQ(lossless->positions.size(), 3 * n);
  for (std::size_t i = 0; i < 3 * n; ++i) {
    EXPECT_EQ(lossless->positions[i], static_cast<float>(xyz[i]));
  }
  EXPECT_EQ(lossless->faces, faces);

  auto grid = QuantizationGrid::around(kBox, 14);
  auto quantized = decode_draco_mesh(encode_draco_mesh(xyz, faces, &grid));
  ASSERT_TRUE(quantized.is_ok());
  FrameEncoder encoder(grid, static_cast<std::uint32_t>(n));
  auto frame = decode_frame(encoder.encode(1, 0, xyz));
  ASSERT_TRUE(frame.is_ok());
  // Same grid: a frame of the rest positions decodes to exactly the served mesh.
  EXPECT_EQ(frame->positions, quantized->positions);
}

TEST(MeshCodec, CorruptBytesAreAParseError) {
  std::vector<std::uint8_t> junk(64, 7);
  auto decoded = decode_draco_mesh(junk);
  ASSERT_FALSE(decoded.is_ok());
  EXPECT_EQ(decoded.error().code, ErrorCode::kParseError);
}

}  // namespace
}  // namespace tp::protocol
