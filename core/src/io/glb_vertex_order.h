// The file's vertex order for a GLB decoded by Draco.
//
// Draco 1.5.5's glTF decoder numbers vertices by first reference in the index buffer (it builds
// a triangle soup and merges equal points), so a GLB loaded through it comes out in another
// order than its POSITION accessor. The weights depend on the order in places (the greedy
// centres of the sampled smoothing, weight_smoothing.h), so a mesh that went out as a GLB (a rig)
// and came back would get other weights. For the common case of one triangle primitive placed
// by one node, this puts the decoded vertices back in their POSITION accessor order (vertices no
// face uses stay dropped, as Draco drops them): each decoded vertex is matched to the accessor
// element of exactly the same position. Nothing changes when the file has several primitives or
// mesh nodes, or when a decoded vertex has no unique match (a node transform moved it, or the
// accessor repeats a position).
#pragma once

#include <cstdint>
#include <span>

#include "io/mesh_repair.h"

namespace tp::detail {

// `bytes` passed check_glb_container; `soup` is what Draco decoded from them.
void restore_glb_vertex_order(std::span<const std::uint8_t> bytes, PolygonSoup& soup);

}  // namespace tp::detail
