// Geodesic distance on the mesh edge graph: bounded, multi-source Dijkstra (paper ref. [11]).
//
// The weighting (paper 3.3, Eqns. 3.1-3.3) runs millions of small searches: the path between
// two seed faces, the Gamma-ball around a vertex, the h-ball around a sampling centre. A
// GeodesicSearch owns the scratch arrays of one thread (distance and predecessor per vertex,
// the heap, the list of touched vertices) and resets only what the previous search touched,
// so a search costs O(k log k) for the k vertices it reaches, never O(V). The queue is an
// indexed 4-ary heap with decrease-key: each reached vertex enters it once and leaves it once
// (a lazy-deletion binary heap pops ~3 stale entries per vertex and is ~2x slower).
//
// Distances are sums of Euclidean edge lengths along mesh edges (MeshTopology's CSR graph), as
// in the paper; they overestimate the true surface geodesic by a few percent.
#pragma once

#include <cstdint>
#include <limits>
#include <span>
#include <utility>
#include <vector>

#include "tensepose/core/mesh_topology.h"

namespace tp {

class GeodesicSearch {
 public:
  static constexpr double kUnreached = std::numeric_limits<double>::infinity();

  // The topology must outlive the search object.
  explicit GeodesicSearch(const MeshTopology& topology);

  // Dijkstra from all `sources` at distance 0. Vertices are settled in increasing distance
  // order, each once, while their distance is <= radius; visit(v, distance) is called for each
  // settled vertex and returns true to continue or false to stop the search there.
  // Returns the number of settled vertices. Afterwards distance() / predecessor() describe the
  // search until the next run.
  template <typename Visit>
  std::int64_t run(std::span<const std::int32_t> sources, double radius, Visit&& visit);

  std::int64_t run(std::span<const std::int32_t> sources, double radius) {
    return run(sources, radius, [](std::int32_t, double) { return true; });
  }

  // Distance found by the last search (kUnreached when the vertex was not reached). A vertex
  // that was reached but not settled (still queued when the visitor stopped) has an upper bound.
  double distance(std::int32_t v) const { return dist_[v]; }
  // Previous vertex on the shortest path of the last search, -1 for a source or unreached.
  std::int32_t predecessor(std::int32_t v) const { return pred_[v]; }
  // Vertices from `v` back to its source along the last search's shortest-path tree.
  std::vector<std::int32_t> path_to(std::int32_t v) const;

 private:
  struct Entry {
    double d;
    std::int32_t v;
  };
  void reset();
  void push(std::int32_t v, double d);      // v not queued
  void decrease(std::int32_t v, double d);  // v queued with a larger key
  Entry pop();
  void place(std::size_t i, Entry e) {
    heap_[i] = e;
    slot_[e.v] = static_cast<std::int32_t>(i);
  }
  void sift_up(std::size_t i, Entry e);

  const MeshTopology* topology_;
  std::vector<double> dist_;
  std::vector<std::int32_t> pred_;
  std::vector<std::int32_t> slot_;  // heap position of a queued vertex, -1 otherwise
  std::vector<std::int32_t> touched_;
  std::vector<Entry> heap_;
};

template <typename Visit>
std::int64_t GeodesicSearch::run(std::span<const std::int32_t> sources, double radius,
                                 Visit&& visit) {
  reset();
  for (std::int32_t s : sources) {
    if (dist_[s] == kUnreached) push(s, 0.0);
  }
  const std::int32_t* offsets = topology_->offsets.data();
  const std::int32_t* neighbors = topology_->neighbors.data();
  const double* length = topology_->edge_length.data();
  std::int64_t settled = 0;
  while (!heap_.empty()) {
    const Entry e = pop();
    ++settled;
    if (!visit(e.v, e.d)) break;
    for (std::int32_t k = offsets[e.v]; k < offsets[e.v + 1]; ++k) {
      const std::int32_t u = neighbors[k];
      const double nd = e.d + length[k];
      if (nd > radius || nd >= dist_[u]) continue;  // settled vertices never improve
      pred_[u] = e.v;
      if (dist_[u] == kUnreached) {
        push(u, nd);
      } else {
        decrease(u, nd);
      }
    }
  }
  for (const Entry& e : heap_) slot_[e.v] = -1;
  heap_.clear();
  return settled;
}

}  // namespace tp
