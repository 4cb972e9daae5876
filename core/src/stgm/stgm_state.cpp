// StgmState at rest and node positions in a state (see stgm_solver.h).
#include "tensepose/core/stgm_solver.h"

namespace tp {

StgmState StgmState::rest(const StgmStructure& structure) {
  StgmState state;
  for (const StgmHub& hub : structure.hubs) {
    state.hub_position.push_back(hub.rest_center);
    state.hub_rotation.push_back(Eigen::Quaterniond::Identity());
  }
  state.interior.resize(static_cast<std::size_t>(structure.num_interior));
  for (const StgmNode& node : structure.nodes) {
    if (node.interior >= 0) state.interior[static_cast<std::size_t>(node.interior)] = node.rest;
  }
  return state;
}

Eigen::Vector3d node_position(const StgmStructure& structure, const StgmState& state,
                              std::int32_t node) {
  const StgmNode& n = structure.nodes[static_cast<std::size_t>(node)];
  if (n.interior >= 0) return state.interior[static_cast<std::size_t>(n.interior)];
  const auto h = static_cast<std::size_t>(n.hub);
  return state.hub_position[h] + state.hub_rotation[h] * (n.rest - structure.hubs[h].rest_center);
}

}  // namespace tp
