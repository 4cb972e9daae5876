// spanning_tree: breadth-first trees from each component's centre, see rig_tree.h.
#include "deform/rig_tree.h"

#include <algorithm>
#include <deque>
#include <limits>

namespace tp::detail {
namespace {

using Adjacency = std::vector<std::vector<std::int32_t>>;

// Hop distances from `start` (-1 where unreachable).
std::vector<std::int32_t> hops_from(const Adjacency& adjacency, std::int32_t start) {
  std::vector<std::int32_t> hops(adjacency.size(), -1);
  std::deque<std::int32_t> queue = {start};
  hops[static_cast<std::size_t>(start)] = 0;
  while (!queue.empty()) {
    const std::int32_t j = queue.front();
    queue.pop_front();
    for (std::int32_t n : adjacency[static_cast<std::size_t>(j)]) {
      if (hops[static_cast<std::size_t>(n)] >= 0) continue;
      hops[static_cast<std::size_t>(n)] = hops[static_cast<std::size_t>(j)] + 1;
      queue.push_back(n);
    }
  }
  return hops;
}

}  // namespace

JointTree spanning_tree(const Skeleton& skeleton) {
  const std::size_t n = skeleton.joints.size();
  Adjacency adjacency(n);
  for (const Segment& s : skeleton.segments) {
    adjacency[static_cast<std::size_t>(s.a)].push_back(s.b);
    adjacency[static_cast<std::size_t>(s.b)].push_back(s.a);
  }
  for (auto& list : adjacency) std::sort(list.begin(), list.end());

  JointTree tree;
  tree.parent.assign(n, -1);
  tree.children.assign(n, {});
  std::vector<bool> placed(n, false);
  for (std::size_t first = 0; first < n; ++first) {
    if (placed[first]) continue;
    // The component of `first`, and its centre.
    const std::vector<std::int32_t> reach = hops_from(adjacency, static_cast<std::int32_t>(first));
    std::int32_t centre = static_cast<std::int32_t>(first);
    std::int32_t best = std::numeric_limits<std::int32_t>::max();
    for (std::size_t j = 0; j < n; ++j) {
      if (reach[j] < 0) continue;
      const std::vector<std::int32_t> hops = hops_from(adjacency, static_cast<std::int32_t>(j));
      const std::int32_t eccentricity = *std::max_element(hops.begin(), hops.end());
      if (eccentricity < best) {
        best = eccentricity;
        centre = static_cast<std::int32_t>(j);
      }
    }
    tree.roots.push_back(centre);
    std::deque<std::int32_t> queue = {centre};
    placed[static_cast<std::size_t>(centre)] = true;
    while (!queue.empty()) {
      const std::int32_t j = queue.front();
      queue.pop_front();
      tree.order.push_back(j);
      for (std::int32_t c : adjacency[static_cast<std::size_t>(j)]) {
        if (placed[static_cast<std::size_t>(c)]) continue;
        placed[static_cast<std::size_t>(c)] = true;
        tree.parent[static_cast<std::size_t>(c)] = j;
        tree.children[static_cast<std::size_t>(j)].push_back(c);
        queue.push_back(c);
      }
    }
  }
  std::sort(tree.roots.begin(), tree.roots.end());
  for (const Segment& s : skeleton.segments) {
    const bool in_tree = tree.parent[static_cast<std::size_t>(s.a)] == s.b ||
                         tree.parent[static_cast<std::size_t>(s.b)] == s.a;
    if (!in_tree) tree.extra_segments.push_back(s);
  }
  return tree;
}

}  // namespace tp::detail
