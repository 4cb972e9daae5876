// EdgeTable construction: bucket the face sides on their smaller vertex, then sort each bucket on
// the larger vertex and cut it into runs, one run per undirected edge.
#include "mesh/edge_table.h"

#include <algorithm>
#include <utility>

namespace tp::detail {

EdgeTable build_edge_table(const Faces& faces, std::int64_t num_vertices) {
  const std::int64_t num_sides = 3 * static_cast<std::int64_t>(faces.rows());
  const auto side_ends = [&faces](std::int64_t s) {
    const auto f = static_cast<Eigen::Index>(s / 3);
    const auto k = static_cast<Eigen::Index>(s % 3);
    const std::int32_t a = faces(f, k);
    const std::int32_t b = faces(f, (k + 1) % 3);
    return a < b ? std::pair{a, b} : std::pair{b, a};
  };

  std::vector<std::int64_t> bucket_start(static_cast<std::size_t>(num_vertices) + 1, 0);
  for (std::int64_t s = 0; s < num_sides; ++s) {
    const auto [a, b] = side_ends(s);
    if (a != b) ++bucket_start[static_cast<std::size_t>(a) + 1];
  }
  for (std::size_t v = 0; v + 1 < bucket_start.size(); ++v) bucket_start[v + 1] += bucket_start[v];

  // (larger vertex, side) pairs, bucketed on the smaller vertex; sides enter in ascending order.
  std::vector<std::pair<std::int32_t, std::int64_t>> bucket(
      static_cast<std::size_t>(bucket_start.back()));
  std::vector<std::int64_t> fill(bucket_start.begin(), bucket_start.end() - 1);
  for (std::int64_t s = 0; s < num_sides; ++s) {
    const auto [a, b] = side_ends(s);
    if (a != b) bucket[static_cast<std::size_t>(fill[static_cast<std::size_t>(a)]++)] = {b, s};
  }

  EdgeTable table;
  table.sides.reserve(bucket.size());
  table.side_offsets.reserve(bucket.size() / 2 + 1);
  table.side_offsets.push_back(0);
  for (std::int64_t a = 0; a < num_vertices; ++a) {
    const auto first = bucket.begin() + bucket_start[static_cast<std::size_t>(a)];
    const auto last = bucket.begin() + bucket_start[static_cast<std::size_t>(a) + 1];
    std::sort(first, last);
    for (auto it = first; it != last; ++it) {
      if (it == first || it->first != (it - 1)->first) {
        if (it != first)
          table.side_offsets.push_back(static_cast<std::int64_t>(table.sides.size()));
        table.v0.push_back(static_cast<std::int32_t>(a));
        table.v1.push_back(it->first);
      }
      table.sides.push_back(it->second);
    }
    if (first != last) table.side_offsets.push_back(static_cast<std::int64_t>(table.sides.size()));
  }
  return table;
}

}  // namespace tp::detail
