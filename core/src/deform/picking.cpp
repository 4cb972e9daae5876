// Ray casting and nearest-face queries for joint placement (see picking.h).
#include "tensepose/core/picking.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>

namespace tp {
namespace {

Eigen::Vector3d corner(const Positions& p, const Mesh& mesh, Eigen::Index f, int c) {
  return p.row(mesh.faces(f, c)).transpose();
}

// Möller-Trumbore, both sides; returns t or a negative value for a miss.
double ray_triangle(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& a,
                    const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d e1 = b - a, e2 = c - a;
  const Eigen::Vector3d pv = d.cross(e2);
  const double det = e1.dot(pv);
  if (std::abs(det) < 1e-300) return -1.0;
  const double inv = 1.0 / det;
  const Eigen::Vector3d tv = o - a;
  const double u = tv.dot(pv) * inv;
  if (u < 0.0 || u > 1.0) return -1.0;
  const Eigen::Vector3d qv = tv.cross(e1);
  const double v = d.dot(qv) * inv;
  if (v < 0.0 || u + v > 1.0) return -1.0;
  return e2.dot(qv) * inv;
}

// Closest point on triangle abc to p (Ericson, Real-Time Collision Detection, 5.1.5).
Eigen::Vector3d closest_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                    const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + d1 / (d1 - d3) * ab;
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + d2 / (d2 - d6) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    return b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b);
  }
  const double denom = 1.0 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

}  // namespace

std::vector<RayHit> intersect_ray(const Mesh& mesh, const Positions& positions,
                                  const Eigen::Vector3d& origin, const Eigen::Vector3d& direction) {
  std::vector<RayHit> hits;
  const Eigen::Vector3d d = direction.normalized();
  for (Eigen::Index f = 0; f < mesh.num_faces(); ++f) {
    const double t = ray_triangle(origin, d, corner(positions, mesh, f, 0),
                                  corner(positions, mesh, f, 1), corner(positions, mesh, f, 2));
    if (t > 0.0) hits.push_back({static_cast<std::int32_t>(f), t, origin + t * d});
  }
  std::sort(hits.begin(), hits.end(), [](const RayHit& a, const RayHit& b) { return a.t < b.t; });
  return hits;
}

Result<JointPlacement> place_joint_from_ray(const Mesh& mesh, const Eigen::Vector3d& origin,
                                            const Eigen::Vector3d& direction) {
  if (!origin.allFinite() || !direction.allFinite() || direction.norm() < 1e-300) {
    return invalid_argument("ray origin and direction must be finite and the direction non-zero");
  }
  std::vector<RayHit> hits = intersect_ray(mesh, mesh.positions, origin, direction);
  if (hits.empty()) return not_found("the ray does not hit the mesh");
  // A ray through an edge or a vertex crosses several faces at one point: count it once.
  const double same = 1e-9 * std::max(1.0, hits.back().t);
  std::vector<RayHit> distinct = {hits.front()};
  for (const RayHit& h : hits) {
    if (h.t - distinct.back().t > same) distinct.push_back(h);
  }
  JointPlacement placement;
  placement.hits = static_cast<int>(distinct.size());
  placement.seed_faces[0] = distinct[0].face;
  if (distinct.size() == 1) {
    placement.position = distinct[0].point;
  } else {
    placement.seed_faces[1] = distinct[1].face;
    placement.position = 0.5 * (distinct[0].point + distinct[1].point);
  }
  return placement;
}

NearestFace nearest_face(const Mesh& mesh, const Eigen::Vector3d& position) {
  NearestFace best;
  best.distance = std::numeric_limits<double>::infinity();
  for (Eigen::Index f = 0; f < mesh.num_faces(); ++f) {
    const Eigen::Vector3d q =
        closest_on_triangle(position, corner(mesh.positions, mesh, f, 0),
                            corner(mesh.positions, mesh, f, 1), corner(mesh.positions, mesh, f, 2));
    const double dist = (q - position).norm();
    if (dist < best.distance) best = {static_cast<std::int32_t>(f), dist, q};
  }
  return best;
}

// Seed faces of a joint given by position: what a click's ray through the joint across the
// local thickness would cross (paper 3.3.1 step 1). The first is the nearest face; the second is
// the nearest face whose closest point lies on the other side of the joint: beyond the plane
// through the joint perpendicular to the direction of the first closest point. Then r_i (Eqn.
// 3.1) measures the shape's thickness at the joint, whatever the direction to the surface: a
// ray along the first face's normal would, for a joint near a cap, run the length of the shape
// and make r_i span the mesh. A joint on the surface (no direction) uses that ray.
JointPlacement place_joint_near(const Mesh& mesh, const Eigen::Vector3d& position,
                                const NearestFace& nearest) {
  JointPlacement placement;
  placement.position = position;
  placement.seed_faces[0] = nearest.face;
  const Eigen::Vector3d towards = nearest.point - position;
  if (towards.norm() > 1e-9 * bounding_box(mesh).diagonal()) {
    double best = std::numeric_limits<double>::infinity();
    for (Eigen::Index f = 0; f < mesh.num_faces(); ++f) {
      const Eigen::Vector3d q = closest_on_triangle(position, corner(mesh.positions, mesh, f, 0),
                                                    corner(mesh.positions, mesh, f, 1),
                                                    corner(mesh.positions, mesh, f, 2));
      const double dist = (q - position).norm();
      if (dist < best && (q - position).dot(towards) < 0.0) {
        best = dist;
        placement.seed_faces[1] = static_cast<std::int32_t>(f);
      }
    }
    return placement;
  }
  const Eigen::Vector3d a = corner(mesh.positions, mesh, nearest.face, 0);
  const Eigen::Vector3d normal = (corner(mesh.positions, mesh, nearest.face, 1) - a)
                                     .cross(corner(mesh.positions, mesh, nearest.face, 2) - a);
  if (normal.norm() > 0.0) {
    for (const RayHit& h : intersect_ray(mesh, mesh.positions, position, -normal)) {
      if (h.face != nearest.face) {
        placement.seed_faces[1] = h.face;
        break;
      }
    }
  }
  return placement;
}

Result<JointPlacement> place_joint_from_position(const Mesh& mesh,
                                                 const Eigen::Vector3d& position) {
  if (mesh.num_faces() == 0) return invalid_argument("the mesh has no faces");
  if (!position.allFinite()) return invalid_argument("joint position is not finite");
  return place_joint_near(mesh, position, nearest_face(mesh, position));
}

}  // namespace tp
