// The linear blend (core/src/deform/parametrization.cpp, Eqns. 3.4 and 3.8) in single precision
// stays within 1e-6 of the mesh's bounding-box diagonal of the double-precision formula, also
// for a mesh far from the origin (the frames' quantization step is 2^-14 of the box: the blend's
// error must stay far below half of it).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

#include "tensepose/core/parametrization.h"

namespace tp {
namespace {

TEST(Parametrization, LinearBlendMatchesTheDoubleFormulaFarFromTheOrigin) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> unit(-0.5, 0.5);
  auto random_vector = [&] { return Eigen::Vector3d(unit(rng), unit(rng), unit(rng)); };
  // A unit box 1000 diagonals away from the origin, 5 joints inside it.
  const Eigen::Vector3d centre(1000.0, -500.0, 2000.0);
  const int joints = 5, vertices = 2000;
  std::vector<JointFrame> rest_frames, frames;
  for (int k = 0; k < joints; ++k) {
    const Eigen::Vector3d p = centre + 0.5 * random_vector();
    rest_frames.push_back(joint_frame(p, p + random_vector(), p + random_vector()));
    // Deformed: turned by up to 2 rad about a random axis and moved by up to one box.
    const Eigen::Matrix3d R =
        Eigen::AngleAxisd(4.0 * unit(rng), random_vector().normalized()).toRotationMatrix();
    frames.push_back({p + random_vector(), R * rest_frames.back().axes});
  }
  Positions rest(vertices, 3);
  SkinWeights weights;
  weights.offsets.push_back(0);
  std::uniform_int_distribution<int> count(1, 4), joint(0, joints - 1);
  for (int v = 0; v < vertices; ++v) {
    rest.row(v) = (centre + random_vector()).transpose();
    for (int e = count(rng); e > 0; --e) {
      weights.joint.push_back(joint(rng));
      weights.weight.push_back(0.5 + unit(rng));
    }
    weights.offsets.push_back(static_cast<std::int32_t>(weights.joint.size()));
  }
  const Parametrization par = parametrize(rest, weights, rest_frames);
  Positions out;
  restore(par, frames, BlendMode::kLinear, rest, out);

  double worst = 0.0;
  for (int v = 0; v < vertices; ++v) {
    const Eigen::Vector3d q = rest.row(v).transpose();
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    double total = 0.0;
    for (auto e = static_cast<std::size_t>(weights.offsets[static_cast<std::size_t>(v)]);
         e < static_cast<std::size_t>(weights.offsets[static_cast<std::size_t>(v) + 1]); ++e) {
      const auto k = static_cast<std::size_t>(weights.joint[e]);
      const Eigen::Vector3d local = rest_frames[k].axes.transpose() * (q - rest_frames[k].origin);
      sum += weights.weight[e] * (frames[k].origin + frames[k].axes * local);
      total += weights.weight[e];
    }
    worst = std::max(worst, (out.row(v).transpose() - sum / total).norm());
  }
  const double diagonal = std::sqrt(3.0);
  EXPECT_LT(worst, 1e-6 * diagonal);
}

}  // namespace
}  // namespace tp
