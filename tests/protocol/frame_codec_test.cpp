// Frames and Draco meshes: the byte layout of the header, vertex order kept, positions within
// the documented quantization bound, the frame order coherent, bad frames refused.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <random>
#include <set>

#include "frame_test_mesh.h"
#include "tensepose/protocol/frame_codec.h"
#include "tensepose/protocol/frame_order.h"
#include "tensepose/protocol/mesh_codec.h"

namespace tp::protocol {
namespace {

TEST(FrameHeader, LayoutIsLittleEndianByteForByte) {
  FrameHeader h;
  h.frame = 14;
  h.edit_seq = 41;
  h.vertex_count = 1442;
  h.payload_bytes = 2210;
  h.step = 0.5;  // IEEE 754 double 0x3FE0000000000000
  h.joint_count = 3;
  h.joint_bytes = 180;
  h.skin_version = 0x01020304;
  std::array<std::uint8_t, kFrameHeaderBytes> bytes{};
  write_frame_header(h, bytes);
  const std::array<std::uint8_t, kFrameHeaderBytes> expected = {
      'T', 'P', 'F', 'R', 5, 0, 4, 0, 14,   0,    0, 0, 41, 0, 0,   0, 0xa2, 0x05, 0, 0, 0xa2, 0x08,
      0,   0,   0,   0,   0, 0, 0, 0, 0xe0, 0x3f, 3, 0, 0,  0, 180, 0, 0,    0,    4, 3, 2,    1};
  EXPECT_EQ(bytes, expected);
}

// Joint states with every bit of their float64 values meaningful, one of them fixed.
std::vector<FrameJoint> sample_joints() {
  return {{{0.1, -2.5e-7, 3.0}, {0.0, 0.0, 0.0, 1.0}, true},
          {{1.0 / 3.0, 2.0 / 3.0, -7.25}, {0.5, -0.5, 0.5, 0.5}, false},
          {{-1e-300, 1e300, 0.0}, {0.0, 0.7071067811865476, 0.0, 0.7071067811865476}, false}};
}

TEST(FrameCodec, JointStatesRoundTripBitForBitInSkeletonOrder) {
  const TestMesh mesh = shuffled_grid(12, 9, 0, 8);
  auto grid = QuantizationGrid::around(kBox, 14);
  Served served = serve(mesh, grid);
  FrameEncoder encoder(grid, served.basis);
  const auto joints = sample_joints();
  auto bytes = encoder.encode(5, 6, mesh.xyz, joints);
  auto decoded = decode_frame(bytes, served.basis);
  ASSERT_TRUE(decoded.is_ok()) << decoded.error().message;
  EXPECT_EQ(decoded->header.joint_count, 3u);
  EXPECT_EQ(decoded->header.joint_bytes, 3 * kFrameJointBytes);
  ASSERT_EQ(decoded->joints.size(), joints.size());
  for (std::size_t j = 0; j < joints.size(); ++j) {
    EXPECT_EQ(decoded->joints[j].position, joints[j].position) << j;  // float64: exact
    EXPECT_EQ(decoded->joints[j].rotation, joints[j].rotation) << j;
    EXPECT_EQ(decoded->joints[j].fixed, joints[j].fixed) << j;
  }
  // The joints steer only the prediction: the decoded positions are those of a frame without
  // joints, bit for bit.
  auto bare = decode_frame(encoder.encode(5, 6, mesh.xyz), served.basis);
  ASSERT_TRUE(bare.is_ok());
  EXPECT_TRUE(bare->joints.empty());
  EXPECT_EQ(decoded->positions, bare->positions);
}

TEST(FrameCodec, InconsistentOrTruncatedJointSectionsAreRefused) {
  const TestMesh mesh = shuffled_grid(12, 9, 0, 9);
  Served served = serve(mesh, QuantizationGrid::around(kBox));
  FrameEncoder encoder(QuantizationGrid::around(kBox), served.basis);
  const auto bytes = encoder.encode(1, 1, mesh.xyz, sample_joints());
  ASSERT_TRUE(decode_frame(bytes, served.basis).is_ok());
  auto refused = [&](std::vector<std::uint8_t> frame, const std::string& why) {
    auto decoded = decode_frame(frame, served.basis);
    ASSERT_FALSE(decoded.is_ok()) << why;
    EXPECT_NE(decoded.error().message.find(why), std::string::npos) << decoded.error().message;
  };
  auto count_mismatch = bytes;
  count_mismatch[32] = 2;  // 2 joints claimed, 180 joint bytes present
  refused(count_mismatch, "joint bytes do not match its joint count");
  auto longer_claim = bytes;
  longer_claim[32] = 4;  // 4 joints and 240 bytes claimed: the frame is 60 bytes short
  longer_claim[36] = 240;
  refused(longer_claim, "frame length does not match");
  auto truncated = bytes;
  truncated.resize(kFrameHeaderBytes + 100);  // inside the second joint record
  refused(truncated, "frame length does not match");
  auto nan = bytes;
  const std::size_t second_joint_y = kFrameHeaderBytes + kFrameJointBytes + 8;
  nan[second_joint_y + 6] = 0xf8;  // 0x7ff8000000000000: a quiet NaN
  nan[second_joint_y + 7] = 0x7f;
  for (std::size_t i = 0; i < 6; ++i) nan[second_joint_y + i] = 0;
  refused(nan, "frame joint 1 is not finite");
  auto flags = bytes;
  flags[kFrameHeaderBytes + 56] = 2;
  refused(flags, "frame joint 0 has unknown flags");
}

TEST(FrameCodec, DecodedPositionsAreInVertexOrderWithinTheQuantizationBound) {
  // Random displacements of every vertex: any reordering would show up as a large error.
  const TestMesh mesh = shuffled_grid(60, 50, 7, 1);
  const std::size_t n = mesh.xyz.size() / 3;
  auto grid = QuantizationGrid::around(kBox, 14);
  Served served = serve(mesh, grid);
  auto xyz = mesh.xyz;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-0.4, 0.4);
  for (auto& v : xyz) v += u(rng);
  FrameEncoder encoder(grid, served.basis);
  auto bytes = encoder.encode(3, 99, xyz);
  auto decoded = decode_frame(bytes, served.basis);
  ASSERT_TRUE(decoded.is_ok()) << decoded.error().message;
  EXPECT_EQ(decoded->header.frame, 3u);
  EXPECT_EQ(decoded->header.edit_seq, 99u);
  EXPECT_EQ(decoded->header.vertex_count, n);
  EXPECT_EQ(decoded->header.step, grid.step());
  ASSERT_EQ(decoded->positions.size(), 3 * n);
  EXPECT_LE(worst_error(decoded->positions, xyz), grid.max_error() + 1e-6);
}

TEST(FrameCodec, RestPoseFrameDecodesToExactlyTheServedMesh) {
  const TestMesh mesh = shuffled_grid(30, 20, 3, 2);
  auto grid = QuantizationGrid::around(kBox, 14);
  Served served = serve(mesh, grid);
  FrameEncoder encoder(grid, served.basis);
  auto frame = decode_frame(encoder.encode(1, 0, mesh.xyz), served.basis);
  ASSERT_TRUE(frame.is_ok());
  auto quantized = decode_draco_mesh(served.mesh_drc);
  ASSERT_TRUE(quantized.is_ok());
  EXPECT_EQ(frame->positions, quantized->positions);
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
  const TestMesh mesh = shuffled_grid(3, 3, 0, 3);
  Served served = serve(mesh, grid);
  auto xyz = mesh.xyz;
  xyz[0] = 1000.0;
  xyz[2] = -1000.0;
  FrameEncoder encoder(grid, served.basis);
  auto decoded = decode_frame(encoder.encode(1, 1, xyz), served.basis);
  ASSERT_TRUE(decoded.is_ok());
  EXPECT_NEAR(decoded->positions[0], grid.origin[0] + grid.range, grid.max_error() + 1e-5);
  EXPECT_NEAR(decoded->positions[2], grid.origin[2], grid.max_error() + 1e-5);
}

TEST(FrameCodec, SamePositionsGiveIdenticalBytes) {
  const TestMesh mesh = shuffled_grid(10, 10, 0, 4);
  Served served = serve(mesh, QuantizationGrid::around(kBox));
  FrameEncoder encoder(QuantizationGrid::around(kBox), served.basis);
  auto a = encoder.encode(1, 1, mesh.xyz);
  auto b = encoder.encode(1, 1, mesh.xyz);
  EXPECT_EQ(a, b);
}

TEST(FrameCodec, TruncatedOrCorruptFramesAreRefused) {
  const TestMesh mesh = shuffled_grid(20, 10, 0, 5);
  Served served = serve(mesh, QuantizationGrid::around(kBox));
  FrameEncoder encoder(QuantizationGrid::around(kBox), served.basis);
  auto bytes = encoder.encode(1, 1, mesh.xyz);
  ASSERT_TRUE(decode_frame(bytes, served.basis).is_ok());
  auto truncated = bytes;
  truncated.resize(bytes.size() - 5);
  EXPECT_FALSE(decode_frame(truncated, served.basis).is_ok());
  EXPECT_FALSE(
      decode_frame(std::vector<std::uint8_t>(bytes.begin(), bytes.begin() + 10), served.basis)
          .is_ok());
  auto bad_magic = bytes;
  bad_magic[0] = 'X';
  EXPECT_FALSE(decode_frame(bad_magic, served.basis).is_ok());
  auto old_version = bytes;
  old_version[4] = 4;  // a protocol 4 frame: the payload would be misread
  EXPECT_FALSE(decode_frame(old_version, served.basis).is_ok());
  auto bad_step = bytes;
  bad_step[31] = 0xff;  // NaN
  bad_step[30] = 0xff;
  EXPECT_FALSE(decode_frame(bad_step, served.basis).is_ok());
  auto garbage = bytes;
  for (std::size_t i = kFrameHeaderBytes; i < garbage.size(); ++i) garbage[i] = 0x5a;
  EXPECT_FALSE(decode_frame(garbage, served.basis).is_ok());
  // The payload's own point count is checked before Draco allocates for it (the fuzz target
  // found a count of 2^30 that made Draco reserve gigabytes), and only the sequential point
  // cloud FrameEncoder writes is read.
  auto many_points = bytes;
  many_points[kFrameHeaderBytes + 14] = 0x40;
  auto many = decode_frame(many_points, served.basis);
  ASSERT_FALSE(many.is_ok());
  EXPECT_NE(many.error().message.find("declares 1073742024 points, the frame 200"),
            std::string::npos)
      << many.error().message;
  auto kd_tree = bytes;
  kd_tree[kFrameHeaderBytes + 8] = 1;
  auto kd = decode_frame(kd_tree, served.basis);
  ASSERT_FALSE(kd.is_ok());
  EXPECT_NE(kd.error().message.find("not a sequential point cloud"), std::string::npos)
      << kd.error().message;
  FrameBasis other = served.basis;
  other.order.pop_back();
  other.rest.resize(3 * other.order.size());
  EXPECT_FALSE(decode_frame(bytes, other).is_ok());
}

TEST(FrameOrder, IsAPermutationWhoseNeighboursInOrderAreNeighboursOnTheSurface) {
  const TestMesh mesh = shuffled_grid(80, 60, 11, 6);
  const auto n = static_cast<std::uint32_t>(mesh.xyz.size() / 3);
  const auto order = coherent_vertex_order(mesh.faces, n);
  ASSERT_TRUE(is_vertex_permutation(order, n));
  // Unreferenced vertices (the last 11 indices) come last, in index order.
  for (std::uint32_t e = 0; e < 11; ++e) EXPECT_EQ(order[n - 11 + e], n - 11 + e);
  std::set<std::pair<std::uint32_t, std::uint32_t>> edges;
  for (std::size_t f = 0; f < mesh.faces.size(); f += 3) {
    for (std::size_t c = 0; c < 3; ++c) {
      auto a = static_cast<std::uint32_t>(mesh.faces[f + c]);
      auto b = static_cast<std::uint32_t>(mesh.faces[f + (c + 1) % 3]);
      edges.insert({std::min(a, b), std::max(a, b)});
    }
  }
  std::size_t adjacent = 0;
  for (std::uint32_t k = 0; k + 12 < n; ++k) {
    adjacent += edges.count({std::min(order[k], order[k + 1]), std::max(order[k], order[k + 1])});
  }
  // The walk leaves the surface only at dead ends; the shuffled file order almost never is an
  // edge. 90% leaves room for the dead ends of a 4,800-vertex grid (a few dozen).
  EXPECT_GE(static_cast<double>(adjacent), 0.9 * (n - 12));
}

TEST(MeshCodec, SequentialMeshKeepsVertexOrderFacesAndFrameOrder) {
  const TestMesh mesh = shuffled_grid(20, 15, 2, 8);
  const std::size_t n = mesh.xyz.size() / 3;
  auto lossless = decode_draco_mesh(encode_draco_mesh(mesh.xyz, mesh.faces, nullptr));
  ASSERT_TRUE(lossless.is_ok()) << lossless.error().message;
  ASSERT_EQ(lossless->positions.size(), 3 * n);
  for (std::size_t i = 0; i < 3 * n; ++i) {
    EXPECT_EQ(lossless->positions[i], static_cast<float>(mesh.xyz[i]));
  }
  EXPECT_EQ(lossless->faces, mesh.faces);
  EXPECT_TRUE(lossless->frame_order.empty());
  const auto order = coherent_vertex_order(mesh.faces, static_cast<std::uint32_t>(n));
  auto grid = QuantizationGrid::around(kBox, 14);
  auto served = decode_draco_mesh(encode_draco_mesh(mesh.xyz, mesh.faces, &grid, order));
  ASSERT_TRUE(served.is_ok());
  EXPECT_EQ(served->frame_order, order);
  EXPECT_EQ(served->faces, mesh.faces);
}

TEST(MeshCodec, FrameOrderThatIsNotAPermutationIsAParseError) {
  const TestMesh mesh = shuffled_grid(5, 5, 0, 9);
  std::vector<std::uint32_t> order(mesh.xyz.size() / 3, 0);
  auto decoded = decode_draco_mesh(encode_draco_mesh(mesh.xyz, mesh.faces, nullptr, order));
  ASSERT_FALSE(decoded.is_ok());
  EXPECT_EQ(decoded.error().code, ErrorCode::kParseError);
}

TEST(MeshCodec, CorruptBytesAreAParseError) {
  std::vector<std::uint8_t> junk(64, 7);
  auto decoded = decode_draco_mesh(junk);
  ASSERT_FALSE(decoded.is_ok());
  EXPECT_EQ(decoded.error().code, ErrorCode::kParseError);
}

}  // namespace
}  // namespace tp::protocol
