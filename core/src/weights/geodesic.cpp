// GeodesicSearch: the indexed 4-ary heap, scratch reset and path extraction (the search itself is a
// template in geodesic.h so that the per-vertex visitor inlines).
#include "tensepose/core/geodesic.h"

#include <algorithm>

namespace tp {

GeodesicSearch::GeodesicSearch(const MeshTopology& topology)
    : topology_(&topology),
      dist_(topology.vertex_area.size(), kUnreached),
      pred_(topology.vertex_area.size(), -1),
      slot_(topology.vertex_area.size(), -1) {}

void GeodesicSearch::reset() {
  for (std::int32_t v : touched_) {
    dist_[v] = kUnreached;
    pred_[v] = -1;
  }
  touched_.clear();
}

void GeodesicSearch::sift_up(std::size_t i, Entry e) {
  while (i > 0) {
    const std::size_t parent = (i - 1) / 4;
    if (heap_[parent].d <= e.d) break;
    place(i, heap_[parent]);
    i = parent;
  }
  place(i, e);
}

void GeodesicSearch::push(std::int32_t v, double d) {
  touched_.push_back(v);
  dist_[v] = d;
  heap_.push_back({d, v});
  sift_up(heap_.size() - 1, {d, v});
}

void GeodesicSearch::decrease(std::int32_t v, double d) {
  dist_[v] = d;
  sift_up(static_cast<std::size_t>(slot_[v]), {d, v});
}

GeodesicSearch::Entry GeodesicSearch::pop() {
  const Entry top = heap_.front();
  slot_[top.v] = -1;
  const Entry last = heap_.back();
  heap_.pop_back();
  const std::size_t n = heap_.size();
  if (n == 0) return top;
  std::size_t i = 0;
  for (;;) {  // sift `last` down from the root: move the smallest of up to 4 children up
    const std::size_t first = 4 * i + 1;
    if (first >= n) break;
    std::size_t best = first;
    const std::size_t end = std::min(first + 4, n);
    for (std::size_t c = first + 1; c < end; ++c) {
      if (heap_[c].d < heap_[best].d) best = c;
    }
    if (heap_[best].d >= last.d) break;
    place(i, heap_[best]);
    i = best;
  }
  place(i, last);
  return top;
}

std::vector<std::int32_t> GeodesicSearch::path_to(std::int32_t v) const {
  std::vector<std::int32_t> path;
  if (dist_[v] == kUnreached) return path;
  for (std::int32_t u = v; u >= 0; u = pred_[u]) path.push_back(u);
  return path;
}

}  // namespace tp
