// Small generated meshes for the geodesic and weights tests (header-only, test code only).
//
//  - make_tube: an open cylinder along +x (rings x sides vertices), the limb of the paper's
//    figures without caps, so that every vertex is a plain ring vertex.
//  - make_u_strip: a flat grid in the xy plane with a slot cut in from the far end, leaving two
//    parallel "legs" joined at x < join_x: the island-removal case (a joint on one leg whose
//    seed ball also covers the other leg).
//  - append: two meshes side by side in one Mesh (several components).
//  - closest_face: the face whose centroid is nearest to a point (brute force).
//  - joints_along_x: joints on the x axis with seed faces above and below them.
#pragma once

#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <numbers>
#include <vector>

#include "tensepose/core/mesh.h"
#include "tensepose/core/weights.h"

namespace tp::test {

// Open tube along x whose ring at x has radius radius_at(x).
inline Mesh make_tube(double length, const std::function<double(double)>& radius_at, int rings,
                      int sides) {
  Mesh m;
  m.positions.resize(static_cast<Eigen::Index>(rings) * sides, 3);
  for (int i = 0; i < rings; ++i) {
    for (int j = 0; j < sides; ++j) {
      const double a = 2.0 * std::numbers::pi * j / sides;
      const double x = length * i / (rings - 1), radius = radius_at(x);
      m.positions.row(i * sides + j) << x, radius * std::cos(a), radius * std::sin(a);
    }
  }
  m.faces.resize(2 * static_cast<Eigen::Index>(rings - 1) * sides, 3);
  Eigen::Index f = 0;
  for (int i = 0; i + 1 < rings; ++i) {
    for (int j = 0; j < sides; ++j) {
      const int a = i * sides + j, b = i * sides + (j + 1) % sides;
      const int c = a + sides, d = b + sides;
      m.faces.row(f++) << a, b, d;  // counter-clockwise seen from outside
      m.faces.row(f++) << a, d, c;
    }
  }
  return m;
}

inline Mesh make_tube(double length, double radius, int rings, int sides) {
  return make_tube(
      length, [radius](double) { return radius; }, rings, sides);
}

// Grid of step `step` over [0, nx*step] x [0, ny*step]; faces with x > join_x and
// |y - centre| < slot/2 are removed.
inline Mesh make_u_strip(int nx, int ny, double step, double join_x, double slot) {
  Mesh m;
  m.positions.resize(static_cast<Eigen::Index>(nx + 1) * (ny + 1), 3);
  for (int i = 0; i <= nx; ++i) {
    for (int j = 0; j <= ny; ++j) m.positions.row(i * (ny + 1) + j) << i * step, j * step, 0.0;
  }
  std::vector<int> f;
  const double centre = 0.5 * ny * step;
  for (int i = 0; i < nx; ++i) {
    for (int j = 0; j < ny; ++j) {
      const double x = (i + 0.5) * step, y = (j + 0.5) * step;
      if (x > join_x && std::abs(y - centre) < 0.5 * slot) continue;
      const int a = i * (ny + 1) + j, b = a + ny + 1;
      f.insert(f.end(), {a, b, b + 1, a, b + 1, a + 1});
    }
  }
  m.faces.resize(static_cast<Eigen::Index>(f.size() / 3), 3);
  for (std::size_t k = 0; k < f.size(); ++k) m.faces(k / 3, k % 3) = f[k];
  return m;
}

inline Mesh append(const Mesh& a, const Mesh& b, const Eigen::Vector3d& shift) {
  Mesh m;
  m.positions.resize(a.num_vertices() + b.num_vertices(), 3);
  m.positions.topRows(a.num_vertices()) = a.positions;
  m.positions.bottomRows(b.num_vertices()) = b.positions.rowwise() + shift.transpose();
  m.faces.resize(a.num_faces() + b.num_faces(), 3);
  m.faces.topRows(a.num_faces()) = a.faces;
  m.faces.bottomRows(b.num_faces()) = b.faces.array() + static_cast<std::int32_t>(a.num_vertices());
  return m;
}

inline std::int32_t closest_face(const Mesh& m, const Eigen::Vector3d& p) {
  std::int32_t best = -1;
  double best_d = std::numeric_limits<double>::infinity();
  for (Eigen::Index f = 0; f < m.num_faces(); ++f) {
    const Eigen::Vector3d c = (m.positions.row(m.faces(f, 0)) + m.positions.row(m.faces(f, 1)) +
                               m.positions.row(m.faces(f, 2))) /
                              3.0;
    if ((c - p).squaredNorm() < best_d) {
      best_d = (c - p).squaredNorm();
      best = static_cast<std::int32_t>(f);
    }
  }
  return best;
}

// Joints at x_k on the axis of a tube; seed faces: the face nearest to (x_k, 0, radius) and the
// one nearest to (x_k, 0, -radius) (the entry and exit faces of a vertical ray).
inline std::vector<WeightJoint> joints_along_x(const Mesh& tube, double radius,
                                               const std::vector<double>& xs) {
  std::vector<WeightJoint> joints;
  for (double x : xs) {
    WeightJoint j;
    j.position = Eigen::Vector3d(x, 0.0, 0.0);
    j.seed_faces = {closest_face(tube, {x, 0.0, radius}), closest_face(tube, {x, 0.0, -radius})};
    joints.push_back(j);
  }
  return joints;
}

}  // namespace tp::test
