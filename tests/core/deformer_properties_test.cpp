// The properties of STGM.md section 6 on whole meshes: rest is identity, rigid invariance,
// no drift, stability under large edits, bending without inverted faces, pulling; on the
// generated bar and creature and on the shared meshes (../shared/meshes, skipped if absent).
#include <gtest/gtest.h>

#include <filesystem>
#include <numbers>
#include <random>

#include "tensepose/core/deformer.h"
#include "tensepose/core/mesh_io.h"
#include "tensepose/core/shapes.h"
#include "tensepose/core/tgf.h"

namespace tp {
namespace {

constexpr double kPi = std::numbers::pi;

struct Posable {
  std::shared_ptr<const Mesh> mesh;
  Deformer deformer;
  double diagonal;
};

Posable make_posable(Mesh mesh, Skeleton skeleton, double gamma = 1.5,
                     BlendMode blend = BlendMode::kLinear) {
  auto shared = std::make_shared<const Mesh>(std::move(mesh));
  auto topology = std::make_shared<const MeshTopology>(build_topology(*shared));
  DeformerOptions options;
  options.blend = blend;
  Result<Deformer> d = Deformer::create(shared, topology, std::move(skeleton), options);
  EXPECT_TRUE(d.is_ok()) << d.error().to_string();
  WeightOptions wo;
  wo.gamma = gamma;
  EXPECT_TRUE(d->compute_weights(wo).is_ok());
  return {shared, std::move(d).value(), bounding_box(*shared).diagonal()};
}

// Over the vertices that faces use: unreferenced vertices (hand_surface.obj has 2,454) carry
// no weights and keep their rest position by design (weights.h).
double max_deviation(const Positions& a, const Positions& b, const Faces& faces) {
  double worst = 0.0;
  for (Eigen::Index f = 0; f < faces.rows(); ++f) {
    for (int c = 0; c < 3; ++c)
      worst = std::max(worst, (a.row(faces(f, c)) - b.row(faces(f, c))).norm());
  }
  return worst;
}

Positions deform(Deformer& d) {
  Positions out;
  d.deform(out);
  return out;
}

// Moves every listed joint by one rigid transform and checks the mesh moved by it too.
void expect_rigid_invariance(Posable& p, const std::vector<std::int32_t>& fixed) {
  const Eigen::Quaterniond q(Eigen::AngleAxisd(2.0, Eigen::Vector3d(0.2, 0.9, -0.4).normalized()));
  const Eigen::Vector3d t = Eigen::Vector3d(0.7, -0.3, 0.5) * p.diagonal;
  Pose pose = Pose::all_free(p.deformer.skeleton());
  for (std::int32_t j : fixed) {
    pose.targets[static_cast<std::size_t>(j)] = JointTarget{
        q * p.deformer.skeleton().joints[static_cast<std::size_t>(j)].rest_position + t, q};
  }
  ASSERT_TRUE(p.deformer.set_pose(pose).is_ok());
  ASSERT_TRUE(p.deformer.solve().converged);
  const Positions moved = deform(p.deformer);
  Positions expected = p.mesh->positions;
  for (Eigen::Index v = 0; v < expected.rows(); ++v) {
    expected.row(v) = (q * Eigen::Vector3d(expected.row(v).transpose()) + t).transpose();
  }
  // Property 2: 1e-4 of the bounding-box diagonal.
  EXPECT_LT(max_deviation(moved, expected, p.mesh->faces), 1e-4 * p.diagonal);
}

void expect_rest_is_identity(Posable& p) {
  Pose pose = Pose::all_free(p.deformer.skeleton());
  pose.targets[0] =
      JointTarget{p.deformer.skeleton().joints[0].rest_position, Eigen::Quaterniond::Identity()};
  ASSERT_TRUE(p.deformer.set_pose(pose).is_ok());
  p.deformer.solve();
  // Property 1: 1e-6 of the bounding-box diagonal.
  EXPECT_LT(max_deviation(deform(p.deformer), p.mesh->positions, p.mesh->faces), 1e-6 * p.diagonal);
}

TEST(DeformerProperties, RestPoseReproducesTheRestMesh) {
  GeneratedShape bar = make_bar();
  Posable p = make_posable(bar.mesh, bar.skeleton);
  expect_rest_is_identity(p);
  GeneratedShape creature = make_creature();
  Posable c = make_posable(creature.mesh, creature.skeleton);
  expect_rest_is_identity(c);
}

TEST(DeformerProperties, RigidMotionOfAFewFixedJointsMovesTheWholeMesh) {
  GeneratedShape creature = make_creature();
  Posable p = make_posable(creature.mesh, creature.skeleton);
  const Skeleton& s = p.deformer.skeleton();
  expect_rigid_invariance(p, {*s.find("pelvis"), *s.find("head"), *s.find("front_left_foot")});
}

TEST(DeformerProperties, DualQuaternionBlendKeepsRestAndRigidMotionExact) {
  GeneratedShape creature = make_creature();
  Posable p = make_posable(creature.mesh, creature.skeleton, 1.5, BlendMode::kDualQuaternion);
  expect_rest_is_identity(p);
  const Skeleton& s = p.deformer.skeleton();
  expect_rigid_invariance(p, {*s.find("pelvis"), *s.find("head")});
}

TEST(DeformerProperties, DualQuaternionBlendKeepsVolumeUnderTwist) {
  // Linear blending collapses a twisted bar towards its axis ("candy wrapper"); dual
  // quaternions keep the cross-section. Compare the mean distance from the x axis of the
  // vertices in the middle third after a 150 degree twist of one end, where the structure
  // twists linearly along the axis and stays on it (StgmTwist in stgm_solver_test.cpp).
  GeneratedShape bar = make_bar();
  auto twisted_radius = [&](BlendMode mode) {
    Posable p = make_posable(bar.mesh, bar.skeleton, 1.5, mode);
    const Skeleton& s = p.deformer.skeleton();
    const std::size_t last = s.joints.size() - 1;
    Pose pose = Pose::all_free(s);
    pose.targets[0] = JointTarget{s.joints[0].rest_position, Eigen::Quaterniond::Identity()};
    pose.targets[last] =
        JointTarget{s.joints[last].rest_position,
                    Eigen::Quaterniond(Eigen::AngleAxisd(5 * kPi / 6, Eigen::Vector3d::UnitX()))};
    EXPECT_TRUE(p.deformer.set_pose(pose).is_ok());
    EXPECT_TRUE(p.deformer.solve().converged);
    const Positions x = deform(p.deformer);
    double sum = 0;
    int n = 0;
    for (Eigen::Index v = 0; v < x.rows(); ++v) {
      if (x(v, 0) < 2.0 || x(v, 0) > 4.0) continue;
      sum += std::hypot(x(v, 1), x(v, 2));
      ++n;
    }
    return sum / n;
  };
  const double linear = twisted_radius(BlendMode::kLinear),
               dq = twisted_radius(BlendMode::kDualQuaternion);
  EXPECT_GT(dq, linear);       // the point of the mode
  EXPECT_NEAR(dq, 0.5, 0.05);  // the bar's radius, within the polygon's and blend's error
}

TEST(DeformerProperties, ThousandRandomEditsThenRestGivesRest) {
  GeneratedShape bar = make_bar({.rings = 30, .sides = 12});
  Posable p = make_posable(bar.mesh, bar.skeleton);
  const Skeleton& s = p.deformer.skeleton();
  const double ls = s.mean_segment_length();
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Pose pose = Pose::all_free(s);
  const std::size_t last = s.joints.size() - 1;
  for (int edit = 0; edit < 1000; ++edit) {
    for (std::size_t j : {std::size_t{0}, last}) {
      const Eigen::Vector3d axis = Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
      pose.targets[j] =
          JointTarget{s.joints[j].rest_position + ls * Eigen::Vector3d(u(rng), u(rng), u(rng)),
                      Eigen::Quaterniond(Eigen::AngleAxisd(0.5 * kPi * u(rng), axis))};
    }
    // Now and then a free joint in the middle is fixed where it is, or freed again.
    if (edit % 50 == 25)
      pose.targets[3] =
          JointTarget{p.deformer.joint_state(3).position, p.deformer.joint_state(3).rotation};
    if (edit % 50 == 0) pose.targets[3].reset();
    ASSERT_TRUE(p.deformer.set_pose(pose).is_ok());
    ASSERT_TRUE(p.deformer.solve().converged) << "edit " << edit;
  }
  pose = Pose::all_free(s);
  for (std::size_t j : {std::size_t{0}, last})
    pose.targets[j] = JointTarget{s.joints[j].rest_position, Eigen::Quaterniond::Identity()};
  ASSERT_TRUE(p.deformer.set_pose(pose).is_ok());
  ASSERT_TRUE(p.deformer.solve().converged);
  // Property 3: back at rest within 1e-5 of the diagonal.
  EXPECT_LT(max_deviation(deform(p.deformer), p.mesh->positions, p.mesh->faces), 1e-5 * p.diagonal);
}

TEST(DeformerProperties, LargeEditsGiveFiniteMeshes) {
  GeneratedShape creature = make_creature();
  Posable p = make_posable(creature.mesh, creature.skeleton);
  const Skeleton& s = p.deformer.skeleton();
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 10; ++trial) {
    Pose pose = Pose::all_free(s);
    for (const char* name : {"head", "back_left_foot", "tail_tip"}) {
      const auto j = static_cast<std::size_t>(*s.find(name));
      const Eigen::Vector3d axis = Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
      pose.targets[j] = JointTarget{
          s.joints[j].rest_position +
              2.0 * p.diagonal * Eigen::Vector3d(u(rng), u(rng), u(rng)) / std::sqrt(3.0),
          Eigen::Quaterniond(Eigen::AngleAxisd(kPi * u(rng), axis))};
    }
    ASSERT_TRUE(p.deformer.set_pose(pose).is_ok());
    const StgmSolveReport report = p.deformer.solve();
    EXPECT_TRUE(report.converged) << "trial " << trial;
    EXPECT_TRUE(deform(p.deformer).allFinite()) << "trial " << trial;
  }
}

TEST(DeformerProperties, BendingABarInvertsNoFaces) {
  GeneratedShape bar = make_bar();
  Posable p = make_posable(bar.mesh, bar.skeleton);
  const Skeleton& s = p.deformer.skeleton();
  const std::size_t last = s.joints.size() - 1;
  Pose pose = Pose::all_free(s);
  pose.targets[0] = JointTarget{s.joints[0].rest_position, Eigen::Quaterniond::Identity()};
  pose.targets[last] = JointTarget{s.joints[last].rest_position + Eigen::Vector3d(0, 2.0, 0),
                                   Eigen::Quaterniond::Identity()};
  ASSERT_TRUE(p.deformer.set_pose(pose).is_ok());
  ASSERT_TRUE(p.deformer.solve().converged);
  const Positions bent = deform(p.deformer);
  // A face is inverted when its deformed normal turns more than 90 degrees away from its rest
  // normal carried by the rotation of its vertices' main joint.
  const WeightResult& w = *p.deformer.weights();
  int inverted = 0;
  for (Eigen::Index f = 0; f < p.mesh->num_faces(); ++f) {
    auto normal = [&](const Positions& x) {
      const Eigen::Vector3d a = x.row(p.mesh->faces(f, 0)), b = x.row(p.mesh->faces(f, 1)),
                            c = x.row(p.mesh->faces(f, 2));
      return (b - a).cross(c - a).normalized().eval();
    };
    const auto joint = w.region[static_cast<std::size_t>(p.mesh->faces(f, 0))];
    const Eigen::Vector3d expected =
        p.deformer.joint_state(joint).rotation * normal(p.mesh->positions);
    if (normal(bent).dot(expected) < 0) ++inverted;
  }
  EXPECT_EQ(inverted, 0);
}

TEST(DeformerProperties, PullingTwoJointsApartLeavesAFreeBranchInShape) {
  GeneratedShape creature = make_creature();
  Posable p = make_posable(creature.mesh, creature.skeleton);
  const Skeleton& s = p.deformer.skeleton();
  const auto pelvis = static_cast<std::size_t>(*s.find("pelvis"));
  const auto chest = static_cast<std::size_t>(*s.find("chest"));
  Pose pose = Pose::all_free(s);
  pose.targets[pelvis] = JointTarget{s.joints[pelvis].rest_position - Eigen::Vector3d(0.4, 0, 0),
                                     Eigen::Quaterniond::Identity()};
  pose.targets[chest] = JointTarget{s.joints[chest].rest_position + Eigen::Vector3d(0.4, 0, 0),
                                    Eigen::Quaterniond::Identity()};
  ASSERT_TRUE(p.deformer.set_pose(pose).is_ok());
  ASSERT_TRUE(p.deformer.solve().converged);
  auto now = [&](const char* a, const char* b) {
    return (p.deformer.joint_state(*s.find(a)).position -
            p.deformer.joint_state(*s.find(b)).position)
        .norm();
  };
  auto rest = [&](const char* a, const char* b) {
    return (s.joints[static_cast<std::size_t>(*s.find(a))].rest_position -
            s.joints[static_cast<std::size_t>(*s.find(b))].rest_position)
        .norm();
  };
  EXPECT_GT(now("pelvis", "spine") + now("spine", "chest"),
            rest("pelvis", "spine") + rest("spine", "chest") + 0.6);
  // Property 7: the free neck-head branch keeps its segment lengths within 5%.
  EXPECT_NEAR(now("chest", "neck"), rest("chest", "neck"), 0.05 * rest("chest", "neck"));
  EXPECT_NEAR(now("neck", "head"), rest("neck", "head"), 0.05 * rest("neck", "head"));
}

// ---- shared meshes ----

std::filesystem::path shared(const char* name) {
  return std::filesystem::path(TENSEPOSE_SHARED_MESHES) / name;
}

class SharedMeshes : public ::testing::TestWithParam<const char*> {};

TEST_P(SharedMeshes, RestIsIdentityAndRigidMotionIsReproduced) {
  const std::filesystem::path path = shared(GetParam());
  if (!std::filesystem::exists(path))
    GTEST_SKIP() << path << " is absent (shared meshes not available)";
  Result<LoadedMesh> loaded = load_mesh_file(path.string());
  ASSERT_TRUE(loaded.is_ok()) << loaded.error().to_string();
  Skeleton skeleton;
  std::filesystem::path tgf = path;
  tgf.replace_extension(".tgf");
  if (std::string(GetParam()) == "hand_surface.obj") tgf = shared("hand.tgf");
  if (std::filesystem::exists(tgf)) {
    Result<Skeleton> s = load_tgf_file(tgf.string());
    ASSERT_TRUE(s.is_ok()) << s.error().to_string();
    skeleton = std::move(s).value();
  } else {
    skeleton = principal_axis_skeleton(loaded->mesh, 5);
  }
  Posable p = make_posable(loaded->mesh, skeleton);
  expect_rest_is_identity(p);
  std::vector<std::int32_t> fixed = {
      0, static_cast<std::int32_t>(p.deformer.skeleton().joints.size() - 1)};
  expect_rigid_invariance(p, fixed);
}

INSTANTIATE_TEST_SUITE_P(Meshes, SharedMeshes,
                         ::testing::Values("arm.obj", "hand_surface.obj", "cylinder.off",
                                           "cactus.off", "fertility.off", "decimated-knight.off",
                                           "spot.obj"),
                         [](const auto& param_info) {
                           std::string name = param_info.param;
                           for (char& c : name)
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           return name;
                         });

}  // namespace
}  // namespace tp
