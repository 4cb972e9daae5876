// Tests of the rig export and import (rig.h): the joint tree of any skeleton graph, the file's
// skin as read back, and the round trip a user makes: export a rig, load it as a new mesh with
// its skeleton, recompute the weights. The linear-skinning check of the file in three.js and the
// Khronos validator run in the web end-to-end suite (web_client/e2e/rig.e2e.test.js).
#include "tensepose/core/rig.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <memory>
#include <set>
#include <utility>

#include "../../core/src/deform/rig_tree.h"
#include "tensepose/core/mesh_io.h"
#include "tensepose/core/shapes.h"
#include "tensepose/core/tgf.h"

namespace tp {
namespace {

// Positions rounded to float32, as every mesh file stores them, so the mesh read back from the
// GLB is the same mesh bit for bit.
Mesh float_mesh(Mesh mesh) {
  mesh.positions = mesh.positions.cast<float>().cast<double>();
  return mesh;
}

Deformer posed_deformer(const Mesh& mesh, Skeleton skeleton) {
  auto shared = std::make_shared<const Mesh>(mesh);
  auto topology = std::make_shared<const MeshTopology>(build_topology(*shared));
  Result<Deformer> d = Deformer::create(shared, topology, std::move(skeleton));
  EXPECT_TRUE(d) << d.error().to_string();
  EXPECT_TRUE(d->compute_weights({}));
  return std::move(d).value();
}

// Joint 0 fixed where it is, the last joint moved by a tenth of the diagonal and turned.
Pose bend(const Deformer& d) {
  Pose pose = Pose::all_free(d.skeleton());
  const double diagonal = bounding_box(d.mesh()).diagonal();
  pose.targets.front() = JointTarget{d.skeleton().joints.front().rest_position};
  JointTarget end{
      d.skeleton().joints.back().rest_position + Eigen::Vector3d(0, 0.1, 0.05) * diagonal,
      Eigen::Quaterniond(Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ()))};
  pose.targets.back() = end;
  return pose;
}

// A bar skeleton with a cycle (a-b-c-d-a), a tail (c-e) and an isolated joint f: two components.
Skeleton cycle_skeleton() {
  Skeleton s;
  const std::pair<const char*, Eigen::Vector3d> joints[] = {
      {"a", {1.0, 0.0, 0.0}},   {"b", {2.0, 0.25, 0.0}}, {"c", {3.0, 0.0, 0.0}},
      {"d", {2.0, -0.25, 0.0}}, {"e", {5.0, 0.0, 0.0}},  {"f", {4.2, 0.0, 0.0}}};
  for (const auto& [name, p] : joints) {
    Joint j;
    j.name = name;
    j.rest_position = p;
    s.joints.push_back(j);
  }
  s.segments = {{0, 1}, {1, 2}, {2, 3}, {3, 0}, {2, 4}};
  return s;
}

std::set<std::pair<std::string, std::string>> segment_names(const Skeleton& s) {
  std::set<std::pair<std::string, std::string>> out;
  for (const Segment& seg : s.segments) {
    std::string a = s.joints[static_cast<std::size_t>(seg.a)].name;
    std::string b = s.joints[static_cast<std::size_t>(seg.b)].name;
    out.insert(a < b ? std::pair(a, b) : std::pair(b, a));
  }
  return out;
}

// Exports `d` posed by bend(), reads the GLB back as a mesh and a skeleton, recomputes the
// weights, and compares: same joints (names, positions to 1e-6 of the diagonal: the exact rest
// positions are kept in extras), same segments, same weights (the mesh comes back in the same
// vertex order, unreferenced vertices included, and the weights are a function of mesh and
// skeleton; tolerance 1e-12 for summation order).
void expect_round_trip(Deformer& d, const char* what) {
  ASSERT_TRUE(d.set_pose(bend(d)));
  d.solve();
  const RigKeyframe key{0.0, d.joint_frames()};
  const Result<RigExport> rig = export_rig(d, std::span(&key, 1));
  ASSERT_TRUE(rig) << what << ": " << rig.error().to_string();

  const Result<LoadedMesh> mesh = load_mesh_bytes(rig->glb, MeshFormat::kGlb);
  ASSERT_TRUE(mesh) << what << ": " << mesh.error().to_string();
  const Result<Skeleton> skeleton = read_rig_skeleton(rig->glb);
  ASSERT_TRUE(skeleton) << what << ": " << skeleton.error().to_string();
  const Skeleton& original = d.skeleton();
  ASSERT_EQ(skeleton->joints.size(), original.joints.size()) << what;
  const double tolerance = 1e-6 * bounding_box(d.mesh()).diagonal();
  for (std::size_t j = 0; j < original.joints.size(); ++j) {
    EXPECT_EQ(skeleton->joints[j].name, original.joints[j].name) << what;
    EXPECT_LE((skeleton->joints[j].rest_position - original.joints[j].rest_position).norm(),
              tolerance)
        << what << " joint " << original.joints[j].name;
  }
  EXPECT_EQ(segment_names(*skeleton), segment_names(original)) << what;

  // Vertex v of the loaded mesh is vertex v of the original (the GLB walk keeps unreferenced
  // vertices and welds only equal positions, which these meshes do not repeat).
  ASSERT_EQ(mesh->mesh.num_vertices(), d.mesh().num_vertices()) << what;
  Deformer again = posed_deformer(mesh->mesh, *skeleton);
  const SkinWeights& w0 = d.weights()->weights;
  const SkinWeights& w1 = again.weights()->weights;
  double worst = 0;
  for (Eigen::Index v = 0; v < d.mesh().num_vertices(); ++v) {
    const auto o = static_cast<std::size_t>(v);
    EXPECT_EQ(mesh->mesh.positions.row(v), d.mesh().positions.row(v));
    std::map<std::int32_t, double> a, b;
    for (auto e = w0.offsets[o]; e < w0.offsets[o + 1]; ++e) a[w0.joint[e]] = w0.weight[e];
    for (auto e = w1.offsets[o]; e < w1.offsets[o + 1]; ++e) b[w1.joint[e]] = w1.weight[e];
    for (const auto& [j, x] : a) worst = std::max(worst, std::abs(x - (b.count(j) ? b[j] : 0.0)));
    for (const auto& [j, x] : b) worst = std::max(worst, std::abs(x - (a.count(j) ? a[j] : 0.0)));
  }
  EXPECT_LE(worst, 1e-12) << what << ": weights after the round trip";
}

TEST(RigTree, SpansEveryComponentAndKeepsTheCycleClosingSegments) {
  const Skeleton s = cycle_skeleton();
  const detail::JointTree tree = detail::spanning_tree(s);
  // Two components (a..e and the isolated f): J - C tree edges, the rest extra.
  EXPECT_EQ(tree.roots.size(), 2u);
  EXPECT_EQ(tree.extra_segments.size(), s.segments.size() - (s.joints.size() - 2));
  EXPECT_EQ(tree.order.size(), s.joints.size());
  std::set<std::int32_t> roots(tree.roots.begin(), tree.roots.end());
  for (std::size_t j = 0; j < s.joints.size(); ++j) {
    std::int32_t up = static_cast<std::int32_t>(j);
    for (std::size_t steps = 0; tree.parent[static_cast<std::size_t>(up)] >= 0; ++steps) {
      ASSERT_LT(steps, s.joints.size()) << "the parent links of joint " << j << " loop";
      up = tree.parent[static_cast<std::size_t>(up)];
    }
    EXPECT_TRUE(roots.count(up)) << "joint " << j;
  }
  // The root of a..e is a centre: b, c and d reach every joint in 2 hops, a needs 3 (to e);
  // the lowest index among the centres is b.
  EXPECT_EQ(tree.parent[1], -1);
  EXPECT_NE(tree.parent[0], -1);
}

TEST(Rig, RoundTripOfTheCreatureKeepsJointsSegmentsAndWeights) {
  GeneratedShape shape = make_creature();
  Deformer d = posed_deformer(float_mesh(shape.mesh), shape.skeleton);
  expect_round_trip(d, "creature");
}

TEST(Rig, RoundTripOfACycleAndAnIsolatedJointKeepsEverySegment) {
  Deformer d = posed_deformer(float_mesh(make_bar().mesh), cycle_skeleton());
  expect_round_trip(d, "bar with a cycle");
}

TEST(Rig, RoundTripOfTheHandWithUnreferencedVertices) {
  const std::filesystem::path dir = TENSEPOSE_SHARED_MESHES;
  if (!std::filesystem::exists(dir / "hand_surface.obj")) {
    GTEST_SKIP() << "no " << (dir / "hand_surface.obj") << " (shared meshes absent)";
  }
  Result<LoadedMesh> mesh = load_mesh_file((dir / "hand_surface.obj").string());
  Result<Skeleton> skeleton = load_tgf_file((dir / "hand.tgf").string());
  ASSERT_TRUE(mesh && skeleton);
  Deformer d = posed_deformer(mesh->mesh, *skeleton);
  expect_round_trip(d, "hand");
}

TEST(Rig, ExportRefusesMissingWeightsAndBadKeyframes) {
  GeneratedShape shape = make_bar();
  auto mesh = std::make_shared<const Mesh>(shape.mesh);
  auto topology = std::make_shared<const MeshTopology>(build_topology(*mesh));
  Result<Deformer> d = Deformer::create(mesh, topology, shape.skeleton);
  ASSERT_TRUE(d);
  const RigKeyframe key{0.0, d->joint_frames()};
  EXPECT_EQ(export_rig(*d, std::span(&key, 1)).error().code(), StatusCode::kInvalidArgument);
  ASSERT_TRUE(d->compute_weights({}));
  EXPECT_EQ(export_rig(*d, {}).error().code(), StatusCode::kInvalidArgument);
  const RigKeyframe backwards[] = {{1.0, d->joint_frames()}, {0.5, d->joint_frames()}};
  EXPECT_EQ(export_rig(*d, backwards).error().code(), StatusCode::kInvalidArgument);
  RigKeyframe short_key{0.0, d->joint_frames()};
  short_key.frames.pop_back();
  EXPECT_EQ(export_rig(*d, std::span(&short_key, 1)).error().code(), StatusCode::kInvalidArgument);
}

TEST(Rig, ReadingASkeletonFromAGlbWithoutSkinIsNotFound) {
  GeneratedShape shape = make_bar();
  const Result<std::vector<std::uint8_t>> glb =
      save_mesh_bytes(shape.mesh, shape.mesh.positions, MeshFormat::kGlb);
  ASSERT_TRUE(glb);
  EXPECT_EQ(read_rig_skeleton(*glb).error().code(), StatusCode::kNotFound);
  const std::vector<std::uint8_t> junk = {'g', 'l', 'T', 'F', 1, 2, 3};
  EXPECT_EQ(read_rig_skeleton(junk).error().code(), StatusCode::kParseError);
}

}  // namespace
}  // namespace tp
