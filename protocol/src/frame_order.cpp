// The coherent vertex order of frames (a greedy surface walk; see the header).
#include "tensepose/protocol/frame_order.h"

#include <algorithm>

namespace tp::protocol {
namespace {

// Compressed adjacency (CSR) of the edges of the faces, each neighbour once.
struct Adjacency {
  std::vector<std::uint32_t> offsets, neighbours;
};

Adjacency adjacency(std::span<const std::int32_t> faces, std::uint32_t n) {
  std::vector<std::uint32_t> degree(std::size_t{n} + 1, 0);
  for (std::size_t f = 0; f + 2 < faces.size(); f += 3) {
    for (std::size_t c = 0; c < 3; ++c) degree[static_cast<std::uint32_t>(faces[f + c])] += 2;
  }
  Adjacency a;
  a.offsets.assign(std::size_t{n} + 1, 0);
  for (std::uint32_t v = 0; v < n; ++v) a.offsets[v + 1] = a.offsets[v] + degree[v];
  a.neighbours.resize(a.offsets[n]);
  std::vector<std::uint32_t> fill(a.offsets.begin(), a.offsets.end() - 1);
  for (std::size_t f = 0; f + 2 < faces.size(); f += 3) {
    for (std::size_t c = 0; c < 3; ++c) {
      const auto v = static_cast<std::uint32_t>(faces[f + c]);
      a.neighbours[fill[v]++] = static_cast<std::uint32_t>(faces[f + (c + 1) % 3]);
      a.neighbours[fill[v]++] = static_cast<std::uint32_t>(faces[f + (c + 2) % 3]);
    }
  }
  // Deduplicate each row in place, then compact.
  std::uint32_t out = 0;
  for (std::uint32_t v = 0; v < n; ++v) {
    auto begin = a.neighbours.begin() + a.offsets[v];
    auto end = a.neighbours.begin() + a.offsets[v + 1];
    std::sort(begin, end);
    end = std::unique(begin, end);
    const std::uint32_t start = out;
    for (auto it = begin; it != end; ++it) a.neighbours[out++] = *it;
    a.offsets[v] = start;
  }
  a.offsets[n] = out;
  a.neighbours.resize(out);
  return a;
}

}  // namespace

std::vector<std::uint32_t> coherent_vertex_order(std::span<const std::int32_t> faces,
                                                 std::uint32_t vertex_count) {
  const std::uint32_t n = vertex_count;
  const Adjacency adj = adjacency(faces, n);
  std::vector<std::uint32_t> unvisited_neighbours(n);
  for (std::uint32_t v = 0; v < n; ++v) {
    unvisited_neighbours[v] = adj.offsets[v + 1] - adj.offsets[v];
  }
  std::vector<char> visited(n, 0);
  std::vector<std::uint32_t> order;
  order.reserve(n);
  std::vector<std::uint32_t> discovered;  // unvisited neighbours of visited vertices, newest last
  auto visit = [&](std::uint32_t v) {
    visited[v] = 1;
    order.push_back(v);
    for (std::uint32_t e = adj.offsets[v]; e < adj.offsets[v + 1]; ++e) {
      const std::uint32_t w = adj.neighbours[e];
      --unvisited_neighbours[w];
      if (!visited[w]) discovered.push_back(w);
    }
  };
  std::uint32_t next_start = 0;
  for (;;) {
    std::uint32_t current = n;
    while (!discovered.empty() && current == n) {
      if (!visited[discovered.back()]) current = discovered.back();
      discovered.pop_back();
    }
    if (current == n) {  // component done: the lowest unvisited vertex that a face uses
      while (next_start < n &&
             (visited[next_start] || adj.offsets[next_start] == adj.offsets[next_start + 1])) {
        ++next_start;
      }
      if (next_start == n) break;
      current = next_start;
    }
    visit(current);
    for (;;) {
      std::uint32_t best = n;
      for (std::uint32_t e = adj.offsets[current]; e < adj.offsets[current + 1]; ++e) {
        const std::uint32_t w = adj.neighbours[e];
        if (!visited[w] && (best == n || unvisited_neighbours[w] < unvisited_neighbours[best])) {
          best = w;
        }
      }
      if (best == n) break;
      visit(best);
      current = best;
    }
  }
  for (std::uint32_t v = 0; v < n; ++v) {
    if (!visited[v]) order.push_back(v);  // no face uses it
  }
  return order;
}

bool is_vertex_permutation(std::span<const std::uint32_t> order, std::uint32_t vertex_count) {
  if (order.size() != vertex_count) return false;
  std::vector<char> seen(vertex_count, 0);
  for (std::uint32_t v : order) {
    if (v >= vertex_count || seen[v]) return false;
    seen[v] = 1;
  }
  return true;
}

}  // namespace tp::protocol
