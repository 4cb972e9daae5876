// build_topology: CSR vertex graph with edge lengths, per-vertex areas, connected components and
// boundary edges, from the edge table (linear in the number of faces apart from tiny sorts).
#include "tensepose/core/mesh_topology.h"

#include <Eigen/Geometry>
#include <numeric>

#include "mesh/edge_table.h"

namespace tp {
namespace {

std::int32_t find_root(std::vector<std::int32_t>& parent, std::int32_t x) {
  while (parent[static_cast<std::size_t>(x)] != x) {
    const std::int32_t up = parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(x)])];
    parent[static_cast<std::size_t>(x)] = up;  // path halving
    x = up;
  }
  return x;
}

}  // namespace

MeshTopology build_topology(const Mesh& mesh) {
  const auto nv = static_cast<std::size_t>(mesh.num_vertices());
  const detail::EdgeTable edges = detail::build_edge_table(mesh.faces, mesh.num_vertices());
  const auto ne = static_cast<std::size_t>(edges.num_edges());
  const auto position = [&mesh](std::int32_t v) -> Eigen::Vector3d {
    return mesh.positions.row(v).transpose();
  };

  MeshTopology topo;
  topo.offsets.assign(nv + 1, 0);
  for (std::size_t e = 0; e < ne; ++e) {
    ++topo.offsets[static_cast<std::size_t>(edges.v0[e]) + 1];
    ++topo.offsets[static_cast<std::size_t>(edges.v1[e]) + 1];
  }
  std::partial_sum(topo.offsets.begin(), topo.offsets.end(), topo.offsets.begin());
  topo.neighbors.resize(2 * ne);
  topo.edge_length.resize(2 * ne);
  std::vector<std::int32_t> fill(topo.offsets.begin(), topo.offsets.end() - 1);
  double length_sum = 0.0;
  // Edges are sorted by (v0, v1), so every neighbour list comes out in ascending order.
  for (std::size_t e = 0; e < ne; ++e) {
    const std::int32_t a = edges.v0[e];
    const std::int32_t b = edges.v1[e];
    const double length = (position(a) - position(b)).norm();
    length_sum += length;
    const auto ia = static_cast<std::size_t>(fill[static_cast<std::size_t>(a)]++);
    const auto ib = static_cast<std::size_t>(fill[static_cast<std::size_t>(b)]++);
    topo.neighbors[ia] = b;
    topo.edge_length[ia] = length;
    topo.neighbors[ib] = a;
    topo.edge_length[ib] = length;
    if (edges.multiplicity(static_cast<std::int64_t>(e)) == 1) ++topo.boundary_edges;
  }
  topo.mean_edge_length = ne > 0 ? length_sum / static_cast<double>(ne) : 0.0;

  topo.vertex_area.assign(nv, 0.0);
  std::vector<std::int32_t> parent(nv);
  std::iota(parent.begin(), parent.end(), 0);
  std::vector<char> referenced(nv, 0);
  for (Eigen::Index f = 0; f < mesh.num_faces(); ++f) {
    const std::int32_t a = mesh.faces(f, 0);
    const std::int32_t b = mesh.faces(f, 1);
    const std::int32_t c = mesh.faces(f, 2);
    const double area = 0.5 * (position(b) - position(a)).cross(position(c) - position(a)).norm();
    topo.total_area += area;
    for (const std::int32_t v : {a, b, c}) {
      topo.vertex_area[static_cast<std::size_t>(v)] += area;
      referenced[static_cast<std::size_t>(v)] = 1;
    }
    parent[static_cast<std::size_t>(find_root(parent, b))] = find_root(parent, a);
    parent[static_cast<std::size_t>(find_root(parent, c))] = find_root(parent, a);
  }

  // Components are numbered in the order of their lowest vertex index.
  topo.component.assign(nv, -1);
  std::vector<std::int32_t> label_of_root(nv, -1);
  for (std::size_t v = 0; v < nv; ++v) {
    if (!referenced[v]) continue;
    const auto root = static_cast<std::size_t>(find_root(parent, static_cast<std::int32_t>(v)));
    if (label_of_root[root] < 0) label_of_root[root] = topo.num_components++;
    topo.component[v] = label_of_root[root];
  }
  return topo;
}

}  // namespace tp
