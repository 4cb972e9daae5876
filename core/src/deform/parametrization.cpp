// Joint frames, local coordinates and blended restore (Eqns. 3.4-3.8; see parametrization.h).
#include "tensepose/core/parametrization.h"

#include <Eigen/Geometry>
#include <cmath>

namespace tp {

JointFrame joint_frame(const Eigen::Vector3d& p, const Eigen::Vector3d& e1,
                       const Eigen::Vector3d& e2) {
  const Eigen::Vector3d U = (p - e1).normalized();         // Eqn. 3.5
  const Eigen::Vector3d W = U.cross(e2 - p).normalized();  // Eqn. 3.7
  const Eigen::Vector3d V = W.cross(U).normalized();       // Eqn. 3.6
  JointFrame frame;
  frame.origin = p;
  frame.axes.col(0) = U;
  frame.axes.col(1) = V;
  frame.axes.col(2) = W;
  return frame;
}

Parametrization parametrize(const Positions& rest, const SkinWeights& weights,
                            std::vector<JointFrame> rest_frames) {
  Parametrization par;
  par.offsets = weights.offsets;
  par.joint = weights.joint;
  par.weight = weights.weight;
  par.rest_frames = std::move(rest_frames);
  par.weighted.resize(weights.joint.size());
  const auto n = static_cast<Eigen::Index>(weights.offsets.size()) - 1;
  for (Eigen::Index v = 0; v < n; ++v) {
    const Eigen::Vector3d q = rest.row(v).transpose();
    const auto begin = static_cast<std::size_t>(weights.offsets[static_cast<std::size_t>(v)]);
    const auto end = static_cast<std::size_t>(weights.offsets[static_cast<std::size_t>(v) + 1]);
    double total = 0.0;
    for (std::size_t e = begin; e < end; ++e) total += weights.weight[e];
    for (std::size_t e = begin; e < end; ++e) {
      const JointFrame& f = par.rest_frames[static_cast<std::size_t>(weights.joint[e])];
      const double w = weights.weight[e] / total;
      const Eigen::Vector3d local = f.axes.transpose() * (q - f.origin);  // (u, v, w), Eqn. 3.4
      par.weighted[e] << (w * local).cast<float>(), static_cast<float>(w);
    }
  }
  return par;
}

namespace {

// Rigid motion of a joint from its rest frame to its deformed frame, as a unit dual
// quaternion (real part r, dual part d): x' = R x + t.
struct DualQuaternion {
  Eigen::Quaterniond r, d;
};

DualQuaternion motion(const JointFrame& rest, const JointFrame& now) {
  const Eigen::Matrix3d R = now.axes * rest.axes.transpose();
  const Eigen::Vector3d t = now.origin - R * rest.origin;
  DualQuaternion q;
  q.r = Eigen::Quaterniond(R).normalized();
  const Eigen::Quaterniond tq(0.0, t.x(), t.y(), t.z());
  q.d.coeffs() = 0.5 * (tq * q.r).coeffs();
  return q;
}

}  // namespace

void restore(const Parametrization& par, const std::vector<JointFrame>& frames, BlendMode mode,
             const Positions& rest, Positions& out) {
  const auto n = static_cast<Eigen::Index>(par.offsets.size()) - 1;
  out.resize(n, 3);
  std::vector<DualQuaternion> dq;
  // [U' V' W' | p' - c] per joint, a zero last row (parametrization.h).
  std::vector<Eigen::Matrix4f> affine;
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  if (mode == BlendMode::kLinear) {
    for (const JointFrame& f : frames) c += f.origin / static_cast<double>(frames.size());
    affine.resize(frames.size());
    for (std::size_t k = 0; k < frames.size(); ++k) {
      affine[k].setZero();
      affine[k].topLeftCorner<3, 3>() = frames[k].axes.cast<float>();
      affine[k].topRightCorner<3, 1>() = (frames[k].origin - c).cast<float>();
    }
  } else {
    dq.reserve(frames.size());
    for (std::size_t k = 0; k < frames.size(); ++k)
      dq.push_back(motion(par.rest_frames[k], frames[k]));
  }
  for (Eigen::Index v = 0; v < n; ++v) {
    const auto begin = static_cast<std::size_t>(par.offsets[static_cast<std::size_t>(v)]);
    const auto end = static_cast<std::size_t>(par.offsets[static_cast<std::size_t>(v) + 1]);
    if (begin == end) {
      out.row(v) = rest.row(v);
      continue;
    }
    if (mode == BlendMode::kLinear) {
      Eigen::Vector4f sum = Eigen::Vector4f::Zero();
      for (std::size_t e = begin; e < end; ++e) {
        // w_k (q'_k - c) (Eqn. 3.4 reversed), summed: Eqn. 3.8.
        sum.noalias() += affine[static_cast<std::size_t>(par.joint[e])] * par.weighted[e];
      }
      out.row(v) = (c + sum.head<3>().cast<double>()).transpose();
      continue;
    }
    // Dual-quaternion blend of the joints' rigid motions, antipodality resolved against the
    // first influence.
    const DualQuaternion& pivot = dq[static_cast<std::size_t>(par.joint[begin])];
    Eigen::Vector4d r = Eigen::Vector4d::Zero(), d = Eigen::Vector4d::Zero();
    for (std::size_t e = begin; e < end; ++e) {
      const DualQuaternion& q = dq[static_cast<std::size_t>(par.joint[e])];
      const double w = q.r.coeffs().dot(pivot.r.coeffs()) < 0 ? -par.weight[e] : par.weight[e];
      r += w * q.r.coeffs();
      d += w * q.d.coeffs();
    }
    const double norm = r.norm();
    const Eigen::Quaterniond qr(Eigen::Vector4d(r / norm)), qd(Eigen::Vector4d(d / norm));
    const Eigen::Quaterniond tq = qd * qr.conjugate();
    const Eigen::Vector3d t = 2.0 * tq.vec();
    out.row(v) = (qr * Eigen::Vector3d(rest.row(v).transpose()) + t).transpose();
  }
}

}  // namespace tp
