// Generated shapes: a capped bar and a four-legged creature (see shapes.h).
#include "tensepose/core/shapes.h"

#include <Eigen/Geometry>
#include <Eigen/SVD>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <string>
#include <unordered_map>
#include <vector>

namespace tp {
namespace {

Mesh to_mesh(const std::vector<Eigen::Vector3d>& vertices,
             const std::vector<std::array<std::int32_t, 3>>& triangles) {
  Mesh mesh;
  mesh.positions.resize(static_cast<Eigen::Index>(vertices.size()), 3);
  for (std::size_t i = 0; i < vertices.size(); ++i) {
    mesh.positions.row(static_cast<Eigen::Index>(i)) = vertices[i].transpose();
  }
  mesh.faces.resize(static_cast<Eigen::Index>(triangles.size()), 3);
  for (std::size_t i = 0; i < triangles.size(); ++i) {
    for (int c = 0; c < 3; ++c) mesh.faces(static_cast<Eigen::Index>(i), c) = triangles[i][c];
  }
  return mesh;
}

void add_chain(Skeleton& skeleton, const std::vector<std::string>& names) {
  for (std::size_t i = 0; i + 1 < names.size(); ++i) {
    skeleton.segments.push_back({*skeleton.find(names[i]), *skeleton.find(names[i + 1])});
  }
}

// ---- creature: signed distance of a smooth union of capsules ----

struct Capsule {
  Eigen::Vector3d a, b;
  double radius;
};

double capsule_distance(const Capsule& c, const Eigen::Vector3d& p) {
  const Eigen::Vector3d ab = c.b - c.a;
  const double t = std::clamp((p - c.a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
  return (p - (c.a + t * ab)).norm() - c.radius;
}

// Polynomial smooth minimum (blend width k), so limbs join the body without creases.
double smooth_min(double a, double b, double k) {
  const double h = std::clamp(0.5 + 0.5 * (b - a) / k, 0.0, 1.0);
  return b + (a - b) * h - k * h * (1.0 - h);
}

std::vector<Capsule> creature_capsules() {
  std::vector<Capsule> parts = {
      {{-1.0, 0, 0}, {1.0, 0, 0}, 0.45},        // body
      {{1.0, 0, 0.1}, {1.5, 0, 0.6}, 0.22},     // neck
      {{1.55, 0, 0.65}, {2.0, 0, 0.72}, 0.26},  // head
      {{-1.0, 0, 0.1}, {-1.9, 0, 0.55}, 0.09},  // tail
  };
  for (double x : {0.8, -0.8}) {
    for (double y : {0.3, -0.3}) {
      parts.push_back({{x, y, -0.1}, {x + 0.05, y * 1.15, -1.25}, 0.14});  // leg
    }
  }
  return parts;
}

double creature_field(const std::vector<Capsule>& parts, const Eigen::Vector3d& p) {
  double d = capsule_distance(parts[0], p);
  for (std::size_t i = 1; i < parts.size(); ++i) {
    d = smooth_min(d, capsule_distance(parts[i], p), 0.08);
  }
  return d;
}

// Marching tetrahedra on a regular grid (Kuhn decomposition of each cube into 6 tetrahedra,
// consistent across neighbouring cubes, so the output is closed and manifold as long as no
// grid value is exactly zero).
class TetPolygoniser {
 public:
  TetPolygoniser(Eigen::Vector3d origin, double step, std::array<int, 3> size,
                 std::vector<double> values)
      : origin_(origin), step_(step), n_(size), f_(std::move(values)) {}

  Mesh run() {
    static constexpr std::array<std::array<int, 3>, 6> kAxisOrders = {
        {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}}};
    for (int k = 0; k + 1 < n_[2]; ++k) {
      for (int j = 0; j + 1 < n_[1]; ++j) {
        for (int i = 0; i + 1 < n_[0]; ++i) {
          for (const auto& order : kAxisOrders) {
            std::array<int, 3> c = {i, j, k};
            std::array<std::int64_t, 4> tet;
            tet[0] = index(c);
            for (int s = 0; s < 3; ++s) {
              ++c[static_cast<std::size_t>(order[static_cast<std::size_t>(s)])];
              tet[static_cast<std::size_t>(s) + 1] = index(c);
            }
            polygonise(tet);
          }
        }
      }
    }
    return to_mesh(vertices_, triangles_);
  }

 private:
  std::int64_t index(const std::array<int, 3>& c) const {
    return (static_cast<std::int64_t>(c[2]) * n_[1] + c[1]) * n_[0] + c[0];
  }
  Eigen::Vector3d point(std::int64_t id) const {
    const std::int64_t i = id % n_[0], j = (id / n_[0]) % n_[1], k = id / (n_[0] * n_[1]);
    return origin_ + step_ * Eigen::Vector3d(static_cast<double>(i), static_cast<double>(j),
                                             static_cast<double>(k));
  }
  std::int32_t edge_vertex(std::int64_t p, std::int64_t q) {
    if (p > q) std::swap(p, q);
    const std::int64_t key = p * static_cast<std::int64_t>(f_.size()) + q;
    auto [it, inserted] =
        edge_vertices_.try_emplace(key, static_cast<std::int32_t>(vertices_.size()));
    if (inserted) {
      const double fp = f_[static_cast<std::size_t>(p)], fq = f_[static_cast<std::size_t>(q)];
      // Keep new vertices off the grid corners so no triangle degenerates to a point.
      const double t = std::clamp(fp / (fp - fq), 0.02, 0.98);
      vertices_.push_back((1.0 - t) * point(p) + t * point(q));
    }
    return it->second;
  }
  void emit(std::array<std::int32_t, 3> tri, const Eigen::Vector3d& outward) {
    const Eigen::Vector3d& a = vertices_[static_cast<std::size_t>(tri[0])];
    const Eigen::Vector3d n = (vertices_[static_cast<std::size_t>(tri[1])] - a)
                                  .cross(vertices_[static_cast<std::size_t>(tri[2])] - a);
    if (n.dot(outward) < 0) std::swap(tri[1], tri[2]);
    triangles_.push_back(tri);
  }
  void polygonise(const std::array<std::int64_t, 4>& tet) {
    std::array<std::int64_t, 4> in{}, out{};
    int n_in = 0, n_out = 0;
    for (std::int64_t v : tet) {
      (f_[static_cast<std::size_t>(v)] < 0 ? in[static_cast<std::size_t>(n_in++)]
                                           : out[static_cast<std::size_t>(n_out++)]) = v;
    }
    if (n_in == 0 || n_out == 0) return;
    Eigen::Vector3d outward = Eigen::Vector3d::Zero();
    for (int i = 0; i < n_out; ++i) outward += point(out[static_cast<std::size_t>(i)]) / n_out;
    for (int i = 0; i < n_in; ++i) outward -= point(in[static_cast<std::size_t>(i)]) / n_in;
    if (n_in == 1 || n_out == 1) {
      const bool lone_inside = n_in == 1;
      const std::int64_t lone = lone_inside ? in[0] : out[0];
      const auto& others = lone_inside ? out : in;
      emit({edge_vertex(lone, others[0]), edge_vertex(lone, others[1]),
            edge_vertex(lone, others[2])},
           outward);
      return;
    }
    const std::int32_t ac = edge_vertex(in[0], out[0]), ad = edge_vertex(in[0], out[1]);
    const std::int32_t bd = edge_vertex(in[1], out[1]), bc = edge_vertex(in[1], out[0]);
    emit({ac, ad, bd}, outward);
    emit({ac, bd, bc}, outward);
  }

  Eigen::Vector3d origin_;
  double step_;
  std::array<int, 3> n_;
  std::vector<double> f_;
  std::unordered_map<std::int64_t, std::int32_t> edge_vertices_;
  std::vector<Eigen::Vector3d> vertices_;
  std::vector<std::array<std::int32_t, 3>> triangles_;
};

}  // namespace

GeneratedShape make_bar(const BarOptions& o) {
  std::vector<Eigen::Vector3d> v;
  std::vector<std::array<std::int32_t, 3>> f;
  const int rings = std::max(o.rings, 2), sides = std::max(o.sides, 3);
  for (int i = 0; i < rings; ++i) {
    const double x = o.length * i / (rings - 1);
    for (int j = 0; j < sides; ++j) {
      const double a = 2.0 * std::numbers::pi * j / sides;
      v.emplace_back(x, o.radius * std::cos(a), o.radius * std::sin(a));
    }
  }
  auto id = [sides](int ring, int side) { return ring * sides + (side % sides); };
  for (int i = 0; i + 1 < rings; ++i) {
    for (int j = 0; j < sides; ++j) {
      f.push_back({id(i, j), id(i, j + 1), id(i + 1, j)});
      f.push_back({id(i, j + 1), id(i + 1, j + 1), id(i + 1, j)});
    }
  }
  const auto start_cap = static_cast<std::int32_t>(v.size());
  v.emplace_back(0.0, 0.0, 0.0);
  const auto end_cap = static_cast<std::int32_t>(v.size());
  v.emplace_back(o.length, 0.0, 0.0);
  for (int j = 0; j < sides; ++j) {
    f.push_back({start_cap, id(0, j + 1), id(0, j)});
    f.push_back({end_cap, id(rings - 1, j), id(rings - 1, j + 1)});
  }

  GeneratedShape shape;
  shape.mesh = to_mesh(v, f);
  const int n = std::max(o.skeleton_segments, 1);
  const double margin = 0.5 * o.radius;
  std::vector<std::string> names;
  for (int k = 0; k <= n; ++k) {
    Joint joint;
    joint.name = "j";
    joint.name += std::to_string(k);
    joint.rest_position = {margin + (o.length - 2 * margin) * k / n, 0.0, 0.0};
    shape.skeleton.joints.push_back(joint);
    names.push_back(joint.name);
  }
  add_chain(shape.skeleton, names);
  return shape;
}

GeneratedShape make_creature(const CreatureOptions& o) {
  const std::vector<Capsule> parts = creature_capsules();
  const Eigen::Vector3d lo(-2.2, -0.75, -1.55), hi(2.45, 0.75, 1.15);
  const double h = std::max(o.resolution, 0.005);
  std::array<int, 3> n{};
  for (int a = 0; a < 3; ++a)
    n[static_cast<std::size_t>(a)] = static_cast<int>(std::ceil((hi[a] - lo[a]) / h)) + 1;
  std::vector<double> values(static_cast<std::size_t>(n[0]) * n[1] * n[2]);
  for (int k = 0; k < n[2]; ++k) {
    for (int j = 0; j < n[1]; ++j) {
      for (int i = 0; i < n[0]; ++i) {
        const Eigen::Vector3d p = lo + h * Eigen::Vector3d(i, j, k);
        double d = creature_field(parts, p);
        if (d == 0.0) d = 1e-12;  // no grid value exactly on the surface: keeps it manifold
        values[(static_cast<std::size_t>(k) * n[1] + j) * n[0] + i] = d;
      }
    }
  }
  GeneratedShape shape;
  shape.mesh = TetPolygoniser(lo, h, n, std::move(values)).run();

  auto joint = [&](const std::string& name, Eigen::Vector3d p) {
    Joint j;
    j.name = name;
    j.rest_position = p;
    shape.skeleton.joints.push_back(j);
  };
  joint("pelvis", {-0.8, 0, 0});
  joint("spine", {0.0, 0, 0});
  joint("chest", {0.8, 0, 0});
  joint("neck", {1.3, 0, 0.4});
  joint("head", {1.8, 0, 0.68});
  joint("tail", {-1.5, 0, 0.35});
  joint("tail_tip", {-1.8, 0, 0.5});
  for (const auto& [side, y] : {std::pair{"left", 0.3}, std::pair{"right", -0.3}}) {
    for (const auto& [end, x] : {std::pair{"front", 0.8}, std::pair{"back", -0.8}}) {
      const std::string leg = std::string(end) + "_" + side;
      joint(leg + "_knee", {x + 0.025, y * 1.075, -0.65});
      joint(leg + "_foot", {x + 0.045, y * 1.13, -1.15});
    }
  }
  add_chain(shape.skeleton, {"tail_tip", "tail", "pelvis", "spine", "chest", "neck", "head"});
  add_chain(shape.skeleton, {"chest", "front_left_knee", "front_left_foot"});
  add_chain(shape.skeleton, {"chest", "front_right_knee", "front_right_foot"});
  add_chain(shape.skeleton, {"pelvis", "back_left_knee", "back_left_foot"});
  add_chain(shape.skeleton, {"pelvis", "back_right_knee", "back_right_foot"});

  // Modelled with z up; turned to y up (x, y, z) -> (x, z, -y), the convention of glTF and
  // three.js, so that viewers show it standing.
  auto y_up = [](Eigen::Vector3d p) { return Eigen::Vector3d(p.x(), p.z(), -p.y()); };
  for (Eigen::Index v = 0; v < shape.mesh.positions.rows(); ++v) {
    shape.mesh.positions.row(v) = y_up(shape.mesh.positions.row(v).transpose()).transpose();
  }
  for (Joint& j : shape.skeleton.joints) j.rest_position = y_up(j.rest_position);
  return shape;
}

Skeleton make_branching_skeleton() {
  Skeleton s;
  auto add = [&](const Eigen::Vector3d& p) {
    s.joints.push_back({"j" + std::to_string(s.joints.size()), p});
    return static_cast<std::int32_t>(s.joints.size() - 1);
  };
  std::vector<std::int32_t> spine;
  for (int i = 0; i < 5; ++i) spine.push_back(add({0.9 * i, 0.1 * i * i, 0}));
  for (int i = 0; i + 1 < 5; ++i) s.segments.push_back({spine[i], spine[i + 1]});
  for (int i = 1; i < 4; ++i) {
    for (double side : {-1.0, 1.0}) {
      std::int32_t previous = spine[static_cast<std::size_t>(i)];
      Eigen::Vector3d p = s.joints[static_cast<std::size_t>(previous)].rest_position;
      for (int k = 1; k <= (i == 2 ? 2 : 3); ++k) {
        p += Eigen::Vector3d(0.15 * k, -0.5 - 0.1 * k, side * (0.6 + 0.1 * i));
        const std::int32_t next = add(p);
        s.segments.push_back({previous, next});
        previous = next;
      }
    }
  }
  return s;
}

Mesh subdivide_midpoint(const Mesh& mesh) {
  std::vector<Eigen::Vector3d> v;
  v.reserve(static_cast<std::size_t>(mesh.num_vertices() + mesh.num_faces() * 3 / 2 + 8));
  for (Eigen::Index i = 0; i < mesh.num_vertices(); ++i) v.push_back(mesh.positions.row(i));
  std::unordered_map<std::int64_t, std::int32_t> midpoint;
  midpoint.reserve(static_cast<std::size_t>(mesh.num_faces() * 2));
  auto mid = [&](std::int32_t a, std::int32_t b) {
    const std::int64_t key =
        static_cast<std::int64_t>(std::min(a, b)) * mesh.num_vertices() + std::max(a, b);
    auto [it, inserted] = midpoint.try_emplace(key, static_cast<std::int32_t>(v.size()));
    if (inserted)
      v.push_back(0.5 * (v[static_cast<std::size_t>(a)] + v[static_cast<std::size_t>(b)]));
    return it->second;
  };
  std::vector<std::array<std::int32_t, 3>> f;
  f.reserve(static_cast<std::size_t>(mesh.num_faces() * 4));
  for (Eigen::Index i = 0; i < mesh.num_faces(); ++i) {
    const std::int32_t a = mesh.faces(i, 0), b = mesh.faces(i, 1), c = mesh.faces(i, 2);
    const std::int32_t ab = mid(a, b), bc = mid(b, c), ca = mid(c, a);
    f.push_back({a, ab, ca});
    f.push_back({ab, b, bc});
    f.push_back({ca, bc, c});
    f.push_back({ab, bc, ca});
  }
  return to_mesh(v, f);
}

Skeleton principal_axis_skeleton(const Mesh& mesh, int segments) {
  const Eigen::RowVector3d mean = mesh.positions.colwise().mean();
  const Positions centred = mesh.positions.rowwise() - mean;
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(centred, Eigen::ComputeThinV);
  const Eigen::Vector3d axis = svd.matrixV().col(0);
  const Eigen::VectorXd t = centred * axis;
  const double lo = t.minCoeff(), hi = t.maxCoeff();
  Skeleton s;
  for (int k = 0; k <= segments; ++k) {
    const double a = lo + (hi - lo) * (k + 0.25) / (segments + 0.5),
                 b = a + 0.25 * (hi - lo) / (segments + 0.5);
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    int n = 0;
    for (Eigen::Index v = 0; v < t.size(); ++v) {
      if (t[v] >= a && t[v] <= b) {
        sum += mesh.positions.row(v).transpose();
        ++n;
      }
    }
    Joint j;
    j.name = "a" + std::to_string(k);
    j.rest_position =
        n > 0 ? Eigen::Vector3d(sum / n) : Eigen::Vector3d(mean.transpose() + 0.5 * (a + b) * axis);
    s.joints.push_back(j);
  }
  for (int k = 0; k < segments; ++k) s.segments.push_back({k, k + 1});
  return s;
}

}  // namespace tp
