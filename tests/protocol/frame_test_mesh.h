// Test meshes of the frame tests: a shuffled, triangulated grid, what a session serves of it
// (GET /mesh with its frame order) and the decoded-against-expected error.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "tensepose/protocol/frame_codec.h"
#include "tensepose/protocol/frame_order.h"
#include "tensepose/protocol/mesh_codec.h"

namespace tp::protocol {

inline const Box kBox{{-1, -1, -1}, {2, 2, 2}};

// A (cols x rows) grid of vertices in [-1, 2]^2 at height z, triangulated, with its vertex
// indices shuffled (files are rarely stored in a surface-coherent order) and `extra` vertices no
// face uses.
struct TestMesh {
  std::vector<double> xyz;
  std::vector<std::int32_t> faces;
};
inline TestMesh shuffled_grid(int cols, int rows, int extra, unsigned seed) {
  const int n = cols * rows;
  std::vector<std::int32_t> label(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) label[static_cast<std::size_t>(i)] = i;
  std::mt19937 rng(seed);
  std::shuffle(label.begin(), label.end(), rng);
  TestMesh m;
  m.xyz.resize(3 * static_cast<std::size_t>(n + extra));
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const auto v = static_cast<std::size_t>(label[static_cast<std::size_t>(r * cols + c)]);
      m.xyz[3 * v] = -1.0 + 3.0 * c / (cols - 1);
      m.xyz[3 * v + 1] = -1.0 + 3.0 * r / (rows - 1);
      m.xyz[3 * v + 2] = 0.3 * std::sin(2.0 * c / cols) * std::cos(3.0 * r / rows);
    }
  }
  for (int e = 0; e < extra; ++e) m.xyz[3 * static_cast<std::size_t>(n + e)] = 0.5;
  auto at = [&](int r, int c) { return label[static_cast<std::size_t>(r * cols + c)]; };
  for (int r = 0; r + 1 < rows; ++r) {
    for (int c = 0; c + 1 < cols; ++c) {
      m.faces.insert(m.faces.end(), {at(r, c), at(r, c + 1), at(r + 1, c + 1)});
      m.faces.insert(m.faces.end(), {at(r, c), at(r + 1, c + 1), at(r + 1, c)});
    }
  }
  return m;
}

// What a session serves (GET /mesh with its frame order) and the basis a client reads from it.
struct Served {
  std::vector<std::uint8_t> mesh_drc;
  FrameBasis basis;
};
inline Served serve(const TestMesh& m, const QuantizationGrid& grid) {
  const auto vertices = static_cast<std::uint32_t>(m.xyz.size() / 3);
  Served s;
  s.mesh_drc = encode_draco_mesh(m.xyz, m.faces, &grid, coherent_vertex_order(m.faces, vertices));
  auto basis = read_frame_basis(s.mesh_drc);
  EXPECT_TRUE(basis.is_ok()) << basis.error().message;
  if (basis) s.basis = std::move(basis.value());
  return s;
}

// The largest |decoded - expected| over every coordinate (a frame is exact to its grid:
// step / 2, plus float32 rounding of the decoded values, about 1e-6 at magnitudes <= 8).
inline double worst_error(const std::vector<float>& decoded, const std::vector<double>& expected) {
  EXPECT_EQ(decoded.size(), expected.size());
  double worst = 0.0;
  for (std::size_t i = 0; i < decoded.size() && i < expected.size(); ++i) {
    worst = std::max(worst, std::abs(decoded[i] - expected[i]));
  }
  return worst;
}

}  // namespace tp::protocol
