// Painted regions (the region brush, protocol/README.md sections 3.1 and 4) of a session or of
// the CLI's skeleton document: per vertex, -1 (the automatic region) or the index of the joint
// the vertex was painted into, as tp::WeightOptions::region_overrides takes them. Converts from and
// to the skeleton document's `regions` and applies a PUT /regions paint or erase, checking every
// vertex against the mesh and every joint against the bound skeleton first (an error changes
// nothing).
#pragma once

#include <cstdint>
#include <vector>

#include "tensepose/core/skeleton.h"
#include "tensepose/protocol/error.h"
#include "tensepose/protocol/messages.h"
#include "tensepose/protocol/skeleton_doc.h"

namespace tp::bridge {

// Empty (nothing painted) or one entry per vertex.
using PaintedVertices = std::vector<std::int32_t>;

// `path` is the JSON pointer of the list (errors point into it).
protocol::Result<PaintedVertices> painted_from_docs(
    const std::vector<protocol::PaintedRegion>& regions, const Skeleton& skeleton,
    std::int64_t vertex_count, const std::string& path);

// One region per painted joint, in joint order, vertices ascending.
std::vector<protocol::PaintedRegion> painted_docs(const PaintedVertices& painted,
                                                  const Skeleton& skeleton);

// `painted` after the request: its vertices painted into its joint or erased, or every region
// replaced.
protocol::Result<PaintedVertices> painted_after(const PaintedVertices& painted,
                                                const protocol::RegionsRequest& request,
                                                const Skeleton& skeleton,
                                                std::int64_t vertex_count);

// Number of painted vertices.
std::int64_t painted_count(const PaintedVertices& painted);

}  // namespace tp::bridge
