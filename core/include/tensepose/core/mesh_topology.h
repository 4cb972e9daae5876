// MeshTopology: the connectivity that the weighting and picking algorithms search.
//
// Built once per mesh from (positions, faces). The vertex graph is stored in compressed sparse
// rows (CSR): the neighbours of vertex v are neighbors[offsets[v] .. offsets[v+1]) with the
// Euclidean edge lengths alongside; this is the graph on which "geodesic" distances are
// measured (Dijkstra on mesh edges, as in the paper, section 3.3.1 step 4).
// vertex_area[v] is the total area of the faces adjacent to v (the a_i of Eqns. 3.2-3.3).
#pragma once

#include <cstdint>
#include <vector>

#include "tensepose/core/mesh.h"

namespace tp {

struct MeshTopology {
  std::vector<std::int32_t> offsets;    // #V+1
  std::vector<std::int32_t> neighbors;  // 2 * #undirected edges
  std::vector<double> edge_length;      // parallel to neighbors
  std::vector<double> vertex_area;      // #V, sum of adjacent face areas
  std::vector<std::int32_t> component;  // #V, connected component id (-1 for unreferenced)
  std::int32_t num_components = 0;
  std::int64_t boundary_edges = 0;  // edges with exactly one adjacent face
  double mean_edge_length = 0.0;
  double total_area = 0.0;

  std::int32_t degree(std::int32_t v) const { return offsets[v + 1] - offsets[v]; }
};

MeshTopology build_topology(const Mesh& mesh);

}  // namespace tp
