// Free-hanging parts of the STGM: leaf pruning and rigid placement (see stgm_branches.h).
#include "tensepose/core/stgm_branches.h"

#include <Eigen/SVD>

#include "tensepose/core/stgm_solver.h"
#include "tensepose/core/stgm_unit.h"

namespace tp {

RigidMap best_fit_rigid(const std::vector<Eigen::Vector3d>& from,
                        const std::vector<Eigen::Vector3d>& to) {
  RigidMap map;
  if (from.empty()) return map;
  Eigen::Vector3d cf = Eigen::Vector3d::Zero(), ct = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < from.size(); ++i) {
    cf += from[i];
    ct += to[i];
  }
  cf /= static_cast<double>(from.size());
  ct /= static_cast<double>(to.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < from.size(); ++i) cov += (to[i] - ct) * (from[i] - cf).transpose();
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(cov, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  d(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1.0 : 1.0;
  map.rotation = Eigen::Quaterniond(svd.matrixU() * d * svd.matrixV().transpose()).normalized();
  map.translation = ct - map.rotation * cf;
  return map;
}

namespace {

// The hub at the other end of unit u from hub h.
std::size_t other_end(const StgmStructure& structure, std::int32_t u, std::size_t h) {
  const auto& ends = structure.unit_hubs[static_cast<std::size_t>(u)];
  return static_cast<std::size_t>(ends[0] == static_cast<std::int32_t>(h) ? ends[1] : ends[0]);
}

// For each hub of the remaining structure (hubs and units not yet hanging), whether its
// connected component holds a fixed hub.
std::vector<char> in_loaded_component(const StgmStructure& structure,
                                      const std::vector<std::vector<std::int32_t>>& units_at,
                                      const std::vector<char>& hub_fixed,
                                      const HangingBranches& b) {
  const std::size_t hubs = structure.hubs.size();
  std::vector<int> component(hubs, -1);
  std::vector<char> component_fixed;
  std::vector<std::size_t> stack;
  for (std::size_t start = 0; start < hubs; ++start) {
    if (b.hub_hanging[start] || component[start] >= 0) continue;
    const int c = static_cast<int>(component_fixed.size());
    component_fixed.push_back(0);
    component[start] = c;
    stack.assign(1, start);
    while (!stack.empty()) {
      const std::size_t h = stack.back();
      stack.pop_back();
      if (hub_fixed[h]) component_fixed[static_cast<std::size_t>(c)] = 1;
      for (std::int32_t u : units_at[h]) {
        if (b.unit_hanging[static_cast<std::size_t>(u)]) continue;
        const std::size_t o = other_end(structure, u, h);
        if (component[o] < 0) {
          component[o] = c;
          stack.push_back(o);
        }
      }
    }
  }
  std::vector<char> loaded(hubs, 0);
  for (std::size_t h = 0; h < hubs; ++h)
    loaded[h] = component[h] >= 0 && component_fixed[static_cast<std::size_t>(component[h])];
  return loaded;
}

// The part of the remaining structure reached from `start` without passing hub a, into `part`;
// every hub reached is marked seen[h] = a. Returns whether the part holds a fixed hub.
bool collect_part(const StgmStructure& structure,
                  const std::vector<std::vector<std::int32_t>>& units_at,
                  const std::vector<char>& hub_fixed, const HangingBranches& b, std::size_t a,
                  std::size_t start, std::vector<int>& seen, std::vector<std::size_t>& part) {
  part.assign(1, start);
  seen[start] = static_cast<int>(a);
  bool loaded = false;
  for (std::size_t next = 0; next < part.size(); ++next) {
    const std::size_t h = part[next];
    loaded = loaded || hub_fixed[h];
    for (std::int32_t u : units_at[h]) {
      if (b.unit_hanging[static_cast<std::size_t>(u)]) continue;
      const std::size_t o = other_end(structure, u, h);
      if (seen[o] != static_cast<int>(a)) {
        seen[o] = static_cast<int>(a);
        part.push_back(o);
      }
    }
  }
  return loaded;
}

// For every hub, the hub it hangs from: the hub a whose largest unloaded part (a component of
// the remaining structure minus a, holding no fixed hub) contains it; -1 where there is none.
std::vector<std::int32_t> hangs_from(const StgmStructure& structure,
                                     const std::vector<std::vector<std::int32_t>>& units_at,
                                     const std::vector<char>& hub_fixed, const HangingBranches& b) {
  const std::size_t hubs = structure.hubs.size();
  const std::vector<char> loaded_component = in_loaded_component(structure, units_at, hub_fixed, b);
  std::vector<std::int32_t> parent(hubs, -1);
  std::vector<std::size_t> part_size(hubs, 0);
  std::vector<int> seen(hubs, -1);
  std::vector<std::size_t> part;
  for (std::size_t a = 0; a < hubs; ++a) {
    if (b.hub_hanging[a] || !loaded_component[a]) continue;
    seen[a] = static_cast<int>(a);
    for (std::int32_t first : units_at[a]) {
      if (b.unit_hanging[static_cast<std::size_t>(first)]) continue;
      const std::size_t start = other_end(structure, first, a);
      if (seen[start] == static_cast<int>(a)) continue;
      if (collect_part(structure, units_at, hub_fixed, b, a, start, seen, part)) continue;
      for (std::size_t h : part) {
        if (part.size() > part_size[h]) {
          part_size[h] = part.size();
          parent[h] = static_cast<std::int32_t>(a);
        }
      }
    }
  }
  return parent;
}

// The parts left after leaf pruning that still hang by one joint: for a hub a of the remaining
// structure, a component of (remaining structure minus hub a) that holds no fixed hub, with its
// units to a. Such a part (it contains a loop, or pruning would have removed it) touches the
// rest only at a, so like a hanging tree it carries no load and moves rigidly with a. The
// largest such part around each hub is taken, so its hubs follow a hub that is itself solved.
// Components without any fixed hub are left to pruning and the solve. Cost: one search of the
// structure per hub, O(joints x segments) per solve (microseconds at 25 joints).
void hang_loops(const StgmStructure& structure,
                const std::vector<std::vector<std::int32_t>>& units_at,
                const std::vector<char>& hub_fixed, HangingBranches& b) {
  const std::vector<std::int32_t> parent = hangs_from(structure, units_at, hub_fixed, b);
  // The hubs that hang now come first in the placement order: pruned hubs may follow them.
  std::vector<std::int32_t> order;
  for (std::size_t h = 0; h < parent.size(); ++h) {
    if (parent[h] < 0) continue;
    b.hub_hanging[h] = 1;
    b.follows[h] = parent[h];
    order.push_back(static_cast<std::int32_t>(h));
  }
  for (std::size_t u = 0; u < structure.unit_hubs.size(); ++u) {
    if (b.unit_hanging[u]) continue;
    for (std::int32_t h : structure.unit_hubs[u]) {
      if (parent[static_cast<std::size_t>(h)] < 0) continue;
      b.unit_hanging[u] = 1;
      b.unit_follows[u] = h;
    }
  }
  order.insert(order.end(), b.order.begin(), b.order.end());
  b.order = std::move(order);
}

}  // namespace

HangingBranches find_hanging_branches(const StgmStructure& structure,
                                      const std::vector<char>& hub_fixed) {
  const std::size_t hubs = structure.hubs.size();
  std::vector<std::vector<std::int32_t>> units_at(hubs);
  for (std::size_t u = 0; u < structure.unit_hubs.size(); ++u) {
    for (std::int32_t h : structure.unit_hubs[u])
      units_at[static_cast<std::size_t>(h)].push_back(static_cast<std::int32_t>(u));
  }
  HangingBranches b;
  b.unit_hanging.assign(structure.unit_hubs.size(), 0);
  b.hub_hanging.assign(hubs, 0);
  b.follows.assign(hubs, -1);
  b.unit_follows.assign(structure.unit_hubs.size(), -1);
  std::vector<int> degree(hubs, 0);
  std::vector<std::int32_t> queue;
  for (std::size_t h = 0; h < hubs; ++h) {
    degree[h] = static_cast<int>(units_at[h].size());
    if (!hub_fixed[h] && degree[h] == 1) queue.push_back(static_cast<std::int32_t>(h));
  }
  // Removal order is leaf first; placement runs it backwards (a hub after the one it follows).
  std::vector<std::int32_t> removed;
  for (std::size_t next = 0; next < queue.size(); ++next) {
    const auto h = static_cast<std::size_t>(queue[next]);
    if (b.hub_hanging[h]) continue;
    b.hub_hanging[h] = 1;
    removed.push_back(static_cast<std::int32_t>(h));
    for (std::int32_t u : units_at[h]) {
      const auto uu = static_cast<std::size_t>(u);
      if (b.unit_hanging[uu]) continue;
      b.unit_hanging[uu] = 1;
      b.unit_follows[uu] = static_cast<std::int32_t>(h);
      const std::int32_t other = structure.unit_hubs[uu][0] == static_cast<std::int32_t>(h)
                                     ? structure.unit_hubs[uu][1]
                                     : structure.unit_hubs[uu][0];
      const auto o = static_cast<std::size_t>(other);
      b.follows[h] = other;
      if (--degree[o] <= 1 && !hub_fixed[o] && !b.hub_hanging[o]) queue.push_back(other);
    }
  }
  b.order.assign(removed.rbegin(), removed.rend());
  hang_loops(structure, units_at, hub_fixed, b);
  return b;
}

namespace {

// The rigid motion of the rest shape that best fits the current hubs of the component rooted
// at `root` (the hubs that follow it, directly or not): centres and points one loop radius
// along each hub axis.
RigidMap fit_component(const StgmStructure& structure, const HangingBranches& b,
                       const std::vector<std::int32_t>& root_of, std::int32_t root,
                       const StgmState& state) {
  const double r = structure.loop_radius > 0 ? structure.loop_radius : 1.0;
  std::vector<Eigen::Vector3d> from, to;
  for (std::int32_t h : b.order) {
    const auto hh = static_cast<std::size_t>(h);
    if (root_of[hh] != root) continue;
    for (int axis = -1; axis < 3; ++axis) {
      const Eigen::Vector3d offset =
          axis < 0 ? Eigen::Vector3d::Zero() : Eigen::Vector3d(r * Eigen::Vector3d::Unit(axis));
      from.push_back(structure.hubs[hh].rest_center + offset);
      to.push_back(state.hub_position[hh] + state.hub_rotation[hh] * offset);
    }
  }
  return best_fit_rigid(from, to);
}

}  // namespace

void place_hanging_branches(const StgmStructure& structure, const HangingBranches& b,
                            StgmState& state) {
  if (!b.any()) return;
  const std::size_t hubs = structure.hubs.size();
  std::vector<std::int32_t> root_of(hubs, -1);
  for (std::int32_t h : b.order) {
    const auto hh = static_cast<std::size_t>(h);
    const std::int32_t f = b.follows[hh];
    root_of[hh] = f < 0 ? h : b.hub_hanging[static_cast<std::size_t>(f)] ? root_of[f] : f;
  }
  // Motion of each hub from rest: a core hub's own, a root's fitted, the rest inherited.
  std::vector<RigidMap> motion(hubs);
  auto own = [&](std::size_t h) {
    RigidMap m;
    m.rotation = state.hub_rotation[h];
    m.translation = state.hub_position[h] - m.rotation * structure.hubs[h].rest_center;
    return m;
  };
  for (std::int32_t h : b.order) {
    const auto hh = static_cast<std::size_t>(h);
    const std::int32_t f = b.follows[hh];
    if (f < 0) {
      motion[hh] = fit_component(structure, b, root_of, h, state);
    } else {
      const auto ff = static_cast<std::size_t>(f);
      motion[hh] = b.hub_hanging[ff] ? motion[ff] : own(ff);
    }
  }
  for (std::int32_t h : b.order) {
    const auto hh = static_cast<std::size_t>(h);
    state.hub_position[hh] = motion[hh](structure.hubs[hh].rest_center);
    state.hub_rotation[hh] = motion[hh].rotation;
  }
  for (std::size_t u = 0; u < b.unit_hanging.size(); ++u) {
    if (!b.unit_hanging[u]) continue;
    const RigidMap& m = motion[static_cast<std::size_t>(b.unit_follows[u])];
    for (int local = 6; local < stgm_unit::kNodes; ++local) {
      const StgmNode& node = structure.nodes[u * static_cast<std::size_t>(stgm_unit::kNodes) +
                                             static_cast<std::size_t>(local)];
      state.interior[static_cast<std::size_t>(node.interior)] = m(node.rest);
    }
  }
}

}  // namespace tp
