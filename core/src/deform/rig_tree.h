// The joint tree of a rig (rig.h): a spanning tree of the skeleton graph, one per connected
// component, each grown breadth-first from the component's centre (the joint of least
// eccentricity, the lowest index among equals) so the hierarchy is as shallow as the graph allows.
// Segments left out of the trees (one per independent cycle) are returned as extras.
#pragma once

#include <cstdint>
#include <vector>

#include "tensepose/core/skeleton.h"

namespace tp::detail {

struct JointTree {
  std::vector<std::int32_t> parent;                 // per joint; -1 for a component root
  std::vector<std::vector<std::int32_t>> children;  // per joint, increasing
  std::vector<std::int32_t> roots;                  // one per component, increasing
  std::vector<std::int32_t> order;                  // every joint, parents before children
  std::vector<Segment> extra_segments;              // segments not in the tree
};

JointTree spanning_tree(const Skeleton& skeleton);

}  // namespace tp::detail
