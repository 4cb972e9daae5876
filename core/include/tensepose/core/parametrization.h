// Parametrization and restore (paper section 3.4, Eqns. 3.4-3.8).
//
// Each joint k has a Cartesian frame Sigma_k with origin p_k built from two ends e_1, e_2 of a
// loop of its hub:  U = (p - e_1)/|p - e_1|  (3.5),  W = U x (e_2 - p)/|U x (e_2 - p)|  (3.7),
// V = W x U  (3.6). A vertex q stores, for every joint k with a nonzero weight, its local
// coordinates (u, v, w) in Sigma_k (3.4). After deformation q'_k = p'_k + u U' + v V' + w W'
// and q' = sum_k wt_k q'_k / sum_k wt_k (3.8): linear blending of joint frames.
// BlendMode::kDualQuaternion blends the joints' rigid motions as dual quaternions instead
// (no volume collapse under strong twist); linear is the paper's method and the default.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "tensepose/core/mesh.h"
#include "tensepose/core/weights.h"

namespace tp {

enum class BlendMode { kLinear, kDualQuaternion };

struct JointFrame {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();  // columns U, V, W
};

// Eqns. 3.5-3.7. The three points must not be collinear.
JointFrame joint_frame(const Eigen::Vector3d& p, const Eigen::Vector3d& e1,
                       const Eigen::Vector3d& e2);

// Per (vertex, joint) entry, contiguous per vertex. The linear blend (3.8) is taken apart as
//     q' = sum_k wt_k (p'_k + [U' V' W'] (u, v, w)_k) / sum_k wt_k
//        = c + sum_k [U' V' W' | p'_k - c] t_k
// with t_k = w_k ((u, v, w)_k, 1), w_k = wt_k / sum wt the vertex's normalised weight and c the
// mean of the joints' origins: one 4 x 4 float product per entry, no division per vertex. t and
// the products are single precision (half the memory the blend streams through; it is bound by
// that): |(u, v, w)| and |p'_k - c| are within the mesh's extent, so the error is a few 1e-7 of
// the bounding-box diagonal, a hundredth of the frames' quantization step (2^-14 of the box).
struct Parametrization {
  std::vector<std::int32_t> offsets;  // #V+1, same rows as the weights
  std::vector<std::int32_t> joint;
  std::vector<double> weight;             // the weights as given (the dual-quaternion blend)
  std::vector<Eigen::Vector4f> weighted;  // t = w (u, v, w, 1) per entry (3.4, 3.8)
  std::vector<JointFrame> rest_frames;    // per joint
};

// rest_frames: one per joint. Vertices without weights keep their rest position on restore.
Parametrization parametrize(const Positions& rest, const SkinWeights& weights,
                            std::vector<JointFrame> rest_frames);

// out (#V by 3) = restored and blended positions for the deformed frames (one per joint).
// `rest` supplies vertices that have no weights.
void restore(const Parametrization& parametrization, const std::vector<JointFrame>& frames,
             BlendMode mode, const Positions& rest, Positions& out);

}  // namespace tp
