// EdgeTable: the undirected edges of a triangle list, each with the face sides lying on it.
//
// Shared by build_topology (adjacency, boundary edges) and the load-time repair (non-manifold
// edges and vertex fans). Side s = 3 * f + k of face f runs from corner k to corner (k + 1) % 3.
// Edges come out sorted by (v0, v1) with v0 < v1; sides whose two corners are the same vertex
// (degenerate faces) belong to no edge. Built by bucketing sides on their smaller vertex, so the
// cost is O(F) plus sorting the (small) buckets, with no global sort.
#pragma once

#include <cstdint>
#include <vector>

#include "tensepose/core/mesh.h"

namespace tp::detail {

struct EdgeTable {
  std::vector<std::int32_t> v0;            // #E, smaller endpoint
  std::vector<std::int32_t> v1;            // #E, larger endpoint
  std::vector<std::int64_t> side_offsets;  // #E+1: sides of edge e are sides[offsets[e]..[e+1])
  std::vector<std::int64_t> sides;         // 3f + k, grouped by edge, ascending within an edge

  std::int64_t num_edges() const { return static_cast<std::int64_t>(v0.size()); }
  std::int64_t multiplicity(std::int64_t e) const {
    return side_offsets[static_cast<std::size_t>(e) + 1] -
           side_offsets[static_cast<std::size_t>(e)];
  }
};

// Precondition: every index of `faces` is in [0, num_vertices).
EdgeTable build_edge_table(const Faces& faces, std::int64_t num_vertices);

}  // namespace tp::detail
