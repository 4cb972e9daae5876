// The frame order of a session (README section 6): the permutation of its vertices in which frame
// payloads list them, computed once from the faces at load and sent with GET /mesh.
//
// Draco's sequential point-cloud coder predicts every value from the previous one, so a frame
// compresses well only when consecutive points are neighbours on the surface; files are rarely
// stored that way. The order is a walk over the mesh's edges that always steps to an unvisited
// neighbour with the fewest unvisited neighbours of its own (it hugs the visited region's border,
// like a spiral, so it rarely gets stuck); at a dead end it jumps to the most recently discovered
// unvisited vertex (near the dead end), and to the lowest unvisited index when a component is
// done. Vertices no face uses come last, in index order. O(V + F) time and memory.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

namespace tp::protocol {

// faces: 3 * F vertex indices in [0, vertex_count). Returns order with order[k] = the vertex listed
// k-th; a permutation of 0 .. vertex_count - 1.
std::vector<std::uint32_t> coherent_vertex_order(std::span<const std::int32_t> faces,
                                                 std::uint32_t vertex_count);

// True when `order` is a permutation of 0 .. vertex_count - 1.
bool is_vertex_permutation(std::span<const std::uint32_t> order, std::uint32_t vertex_count);

}  // namespace tp::protocol
