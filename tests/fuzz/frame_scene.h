// The one session the codec 4 fuzz targets decode frames against (fuzz_frame.cpp) and make_seeds
// writes frames and skins of: a tiny bar (make_bar, 3 rings of 4 sides) served on its 14-bit
// grid with its frame order, two joints along its axis, a skin of two influences per vertex
// blending them along the axis, the second joint turned and lifted, and the bar displaced by
// about that much (so a frame's residuals are small but not all zero).
// Both programs build it the same way, so a seed frame names the skin version the target holds.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "tensepose/core/shapes.h"
#include "tensepose/protocol/frame_codec.h"
#include "tensepose/protocol/frame_order.h"
#include "tensepose/protocol/mesh_codec.h"
#include "tensepose/protocol/skin_basis.h"

namespace tp::fuzz {

struct FrameScene {
  std::vector<double> xyz;  // rest positions, 3 per vertex
  std::vector<std::int32_t> faces;
  protocol::QuantizationGrid grid;
  protocol::FrameBasis basis;
  protocol::SkinBasis skin;
  std::vector<protocol::FrameJoint> joints;  // the posed joint states
  std::vector<double> posed;                 // the bar displaced along and across its axis
};

inline FrameScene make_frame_scene() {
  BarOptions bo;
  bo.rings = 3;
  bo.sides = 4;
  bo.skeleton_segments = 2;
  const Mesh bar = make_bar(bo).mesh;
  FrameScene s;
  protocol::Box box{{1e9, 1e9, 1e9}, {-1e9, -1e9, -1e9}};
  for (Eigen::Index v = 0; v < bar.positions.rows(); ++v) {
    for (int a = 0; a < 3; ++a) {
      const double x = bar.positions(v, a);
      s.xyz.push_back(x);
      box.min[static_cast<std::size_t>(a)] = std::min(box.min[static_cast<std::size_t>(a)], x);
      box.max[static_cast<std::size_t>(a)] = std::max(box.max[static_cast<std::size_t>(a)], x);
    }
  }
  for (Eigen::Index f = 0; f < bar.faces.rows(); ++f) {
    for (int c = 0; c < 3; ++c) s.faces.push_back(bar.faces(f, c));
  }
  const auto vertices = static_cast<std::uint32_t>(s.xyz.size() / 3);
  s.grid = protocol::QuantizationGrid::around(box);
  s.basis = protocol::read_frame_basis(
                protocol::encode_draco_mesh(s.xyz, s.faces, &s.grid,
                                            protocol::coherent_vertex_order(s.faces, vertices)))
                .value();
  // Joint 0 at the bar's low end, joint 1 halfway up its longest axis.
  std::size_t axis = 0;
  for (std::size_t a = 1; a < 3; ++a) {
    if (box.max[a] - box.min[a] > box.max[axis] - box.min[axis]) axis = a;
  }
  const double length = box.max[axis] - box.min[axis];
  protocol::Vec3 c0 = box.min, c1 = box.min;
  c1[axis] += 0.5 * length;
  std::vector<std::int32_t> offsets{0}, joint;
  std::vector<double> weight;
  for (std::uint32_t v = 0; v < vertices; ++v) {
    const double w1 = std::clamp((s.xyz[3 * v + axis] - box.min[axis]) / length, 0.0, 1.0);
    joint.insert(joint.end(), {0, 1});
    weight.insert(weight.end(), {1.0 - w1 + 1e-3, w1 + 1e-3});
    offsets.push_back(static_cast<std::int32_t>(joint.size()));
  }
  s.skin = protocol::make_skin_basis({offsets, joint, weight}, {c0, c1});
  const double half = 0.3;  // joint 1 turned by 0.6 rad about the next axis and lifted
  protocol::Quat q{0, 0, 0, std::cos(half)};
  q[(axis + 1) % 3] = std::sin(half);
  protocol::Vec3 p1 = c1;
  p1[(axis + 2) % 3] += 0.1 * length;
  s.joints = {{c0, protocol::kIdentityRotation, true}, {p1, q, false}};
  s.posed = s.xyz;
  for (std::uint32_t v = 0; v < vertices; ++v) {
    const double w1 = std::clamp((s.xyz[3 * v + axis] - box.min[axis]) / length, 0.0, 1.0);
    s.posed[3 * v + axis] += 0.05 * w1 * length + 1e-3 * static_cast<double>(v % 5);
    s.posed[3 * v + (axis + 2) % 3] += 0.1 * w1 * length;
  }
  return s;
}

}  // namespace tp::fuzz
