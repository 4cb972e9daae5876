// Building the Skeleton TGM along a skeleton (see stgm_structure.h, stgm_unit.h).
#include "tensepose/core/stgm_structure.h"

#include <cmath>
#include <numbers>
#include <queue>

#include <Eigen/Geometry>

#include "tensepose/core/stgm_unit.h"

namespace tp {
namespace {

Eigen::Vector3d any_perpendicular(const Eigen::Vector3d& t) {
  Eigen::Index smallest = 0;
  t.cwiseAbs().minCoeff(&smallest);
  return t.cross(Eigen::Vector3d::Unit(smallest)).normalized();
}

// In-plane reference direction of every segment's loops, propagated over the skeleton by
// parallel transport (minimal rotation between consecutive segment directions), so that a
// straight chain has all its loops aligned and no built-in twist.
std::vector<Eigen::Vector3d> transported_references(const Skeleton& skeleton) {
  const auto incident = skeleton.incident_segments();
  const std::size_t n = skeleton.segments.size();
  std::vector<Eigen::Vector3d> reference(n);
  std::vector<bool> done(n, false);
  auto direction = [&](std::size_t s) {
    const Segment& seg = skeleton.segments[s];
    return (skeleton.joints[static_cast<std::size_t>(seg.b)].rest_position -
            skeleton.joints[static_cast<std::size_t>(seg.a)].rest_position)
        .normalized()
        .eval();
  };
  for (std::size_t root = 0; root < n; ++root) {
    if (done[root]) continue;
    reference[root] = any_perpendicular(direction(root));
    done[root] = true;
    std::queue<std::size_t> queue;
    queue.push(root);
    while (!queue.empty()) {
      const std::size_t s = queue.front();
      queue.pop();
      const Eigen::Vector3d ds = direction(s);
      for (std::int32_t joint : {skeleton.segments[s].a, skeleton.segments[s].b}) {
        for (std::int32_t next : incident[static_cast<std::size_t>(joint)]) {
          const auto t = static_cast<std::size_t>(next);
          if (done[t]) continue;
          const Eigen::Vector3d dt = direction(t);
          // Directions only matter up to sign: the loop plane is what is transported.
          const Eigen::Vector3d from = ds.dot(dt) >= 0 ? ds : Eigen::Vector3d(-ds);
          const Eigen::Vector3d moved = Eigen::Quaterniond::FromTwoVectors(from, dt) * reference[s];
          const Eigen::Vector3d projected = moved - moved.dot(dt) * dt;
          reference[t] = projected.norm() > 1e-9 ? projected.normalized() : any_perpendicular(dt);
          done[t] = true;
          queue.push(t);
        }
      }
    }
  }
  return reference;
}

}  // namespace

Result<StgmStructure> build_stgm(const Skeleton& skeleton, double stiffness) {
  if (!std::isfinite(stiffness) || stiffness <= 0) {
    return invalid_argument("stiffness c must be finite and > 0");
  }
  if (Status s = validate_skeleton(skeleton); !s) return s;

  StgmStructure st;
  st.segment_length = skeleton.mean_segment_length();
  st.loop_radius = stiffness * st.segment_length;
  st.hubs.resize(skeleton.joints.size());
  for (std::size_t j = 0; j < skeleton.joints.size(); ++j) {
    st.hubs[j].joint = static_cast<std::int32_t>(j);
    st.hubs[j].rest_center = skeleton.joints[j].rest_position;
  }

  const std::vector<Eigen::Vector3d> reference = transported_references(skeleton);
  constexpr auto kMembers = stgm_unit::members();
  for (std::size_t s = 0; s < skeleton.segments.size(); ++s) {
    const Segment& seg = skeleton.segments[s];
    const Eigen::Vector3d pa = skeleton.joints[static_cast<std::size_t>(seg.a)].rest_position;
    const Eigen::Vector3d pb = skeleton.joints[static_cast<std::size_t>(seg.b)].rest_position;
    const Eigen::Vector3d axis = (pb - pa).normalized();
    const Eigen::Vector3d u = reference[s], w = axis.cross(u);

    std::array<std::int32_t, stgm_unit::kNodes> node_of{};
    for (int local = 0; local < stgm_unit::kNodes; ++local) {
      const double phi = stgm_unit::angle_degrees(local) * std::numbers::pi / 180.0;
      StgmNode node;
      node.rest = pa + stgm_unit::station(local) * (pb - pa) +
                  st.loop_radius * (std::cos(phi) * u + std::sin(phi) * w);
      if (local < 6) {
        node.hub = local < 3 ? seg.a : seg.b;
      } else {
        node.interior = st.num_interior++;
      }
      node_of[static_cast<std::size_t>(local)] = static_cast<std::int32_t>(st.nodes.size());
      if (node.hub >= 0)
        st.hubs[static_cast<std::size_t>(node.hub)].ends.push_back(
            node_of[static_cast<std::size_t>(local)]);
      st.nodes.push_back(node);
    }
    for (const auto& m : kMembers) {
      StgmMember member;
      member.a = node_of[m.a];
      member.b = node_of[m.b];
      member.kind = m.kind;
      member.rest_length = (st.nodes[static_cast<std::size_t>(member.a)].rest -
                            st.nodes[static_cast<std::size_t>(member.b)].rest)
                               .norm();
      member.active = st.nodes[static_cast<std::size_t>(member.a)].hub < 0 ||
                      st.nodes[static_cast<std::size_t>(member.a)].hub !=
                          st.nodes[static_cast<std::size_t>(member.b)].hub;
      st.members.push_back(member);
    }
    st.unit_hubs.push_back({seg.a, seg.b});
    ++st.num_units;
  }

  const double synthetic_radius = st.loop_radius > 0 ? st.loop_radius : 1.0;
  for (StgmHub& hub : st.hubs) {
    if (hub.ends.size() >= 2) {
      hub.rest_frame_end1 = st.nodes[static_cast<std::size_t>(hub.ends[0])].rest;
      hub.rest_frame_end2 = st.nodes[static_cast<std::size_t>(hub.ends[1])].rest;
    } else {
      hub.rest_frame_end1 = hub.rest_center + synthetic_radius * Eigen::Vector3d::UnitX();
      hub.rest_frame_end2 = hub.rest_center + synthetic_radius * Eigen::Vector3d::UnitY();
    }
  }
  return st;
}

}  // namespace tp
