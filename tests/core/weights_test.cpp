// Weights (paper 3.3, Eqns. 3.1-3.3; STGM.md section 6 property 8) on generated tubes and
// strips, and on the shared arm mesh.
#include "tensepose/core/weights.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "tensepose/core/geodesic.h"
#include "tensepose/core/mesh_io.h"
#include "tensepose/core/mesh_topology.h"
#include "tensepose/core/picking.h"
#include "test_shapes.h"

namespace tp {
namespace {

// Tube of length 6, radius 0.5 (61 rings x 32 sides, 1,952 vertices) with 6 joints one unit
// apart on its axis (l_s = 1): small enough that the smoothing is exact per vertex.
struct TubeCase {
  Mesh mesh = test::make_tube(6.0, 0.5, 61, 32);
  MeshTopology topology = build_topology(mesh);
  std::vector<WeightJoint> joints = test::joints_along_x(mesh, 0.5, {0.5, 1.5, 2.5, 3.5, 4.5, 5.5});
  double segment_length = 1.0;
  WeightOptions options = [] {
    WeightOptions o;
    o.gamma = 1.5;
    return o;
  }();

  WeightResult run() const {
    Result<WeightResult> r = compute_weights(mesh, topology, joints, segment_length, options);
    EXPECT_TRUE(r.is_ok()) << r.error().to_string();
    return std::move(r).value();
  }
};

// Dense weight of `joint` at vertex v (0 when absent).
double weight_of(const SkinWeights& w, std::int32_t v, std::int32_t joint) {
  for (std::int32_t k = w.offsets[v]; k < w.offsets[v + 1]; ++k) {
    if (w.joint[k] == joint) return w.weight[k];
  }
  return 0.0;
}

// True when the vertices with `label[v] == value` form one edge-connected piece (or none).
bool connected(const MeshTopology& t, const std::vector<std::int32_t>& label, std::int32_t value) {
  const auto n = static_cast<std::int32_t>(label.size());
  std::vector<char> seen(n, 0);
  std::vector<std::int32_t> stack;
  for (std::int32_t v = 0; v < n && stack.empty(); ++v) {
    if (label[v] == value) stack.push_back(v), seen[v] = 1;
  }
  while (!stack.empty()) {
    const std::int32_t v = stack.back();
    stack.pop_back();
    for (std::int32_t k = t.offsets[v]; k < t.offsets[v + 1]; ++k) {
      const std::int32_t u = t.neighbors[k];
      if (!seen[u] && label[u] == value) seen[u] = 1, stack.push_back(u);
    }
  }
  for (std::int32_t v = 0; v < n; ++v) {
    if (label[v] == value && !seen[v]) return false;
  }
  return true;
}

void expect_rows_are_partitions_of_unity(const Mesh& mesh, const MeshTopology& t,
                                         const WeightResult& r) {
  const SkinWeights& w = r.weights;
  ASSERT_EQ(w.offsets.size(), static_cast<std::size_t>(mesh.num_vertices()) + 1);
  for (std::int32_t v = 0; v < mesh.num_vertices(); ++v) {
    if (t.component[v] < 0) {
      EXPECT_EQ(w.offsets[v + 1], w.offsets[v]) << "unreferenced vertex " << v << " has weights";
      continue;
    }
    ASSERT_GT(w.offsets[v + 1], w.offsets[v]) << "vertex " << v << " has no weight";
    double sum = 0.0;
    for (std::int32_t k = w.offsets[v]; k < w.offsets[v + 1]; ++k) {
      EXPECT_GT(w.weight[k], 0.0);
      sum += w.weight[k];
    }
    // 1e-12: a row is divided by its own sum once, so it sums to 1 up to a few ulps per entry.
    EXPECT_NEAR(sum, 1.0, 1e-12) << "vertex " << v;
  }
}

TEST(Weights, WeightsAreNonNegativeAndSumToOne) {
  TubeCase c;
  const WeightResult r = c.run();
  EXPECT_EQ(r.smoothing_centres, 0);  // exact smoothing on this small mesh
  expect_rows_are_partitions_of_unity(c.mesh, c.topology, r);
  EXPECT_GT(r.weights.nonzeros(), c.mesh.num_vertices());  // gamma > 0 blends somewhere
}

TEST(Weights, GammaZeroGivesExactlyOneJointPerVertex) {
  TubeCase c;
  c.options.gamma = 0.0;
  const WeightResult r = c.run();
  for (std::int32_t v = 0; v < c.mesh.num_vertices(); ++v) {
    ASSERT_EQ(r.weights.offsets[v + 1] - r.weights.offsets[v], 1);
    EXPECT_EQ(r.weights.joint[r.weights.offsets[v]], r.region[v]);
    EXPECT_EQ(r.weights.weight[r.weights.offsets[v]], 1.0);  // exact: no arithmetic at all
  }
}

TEST(Weights, InsideARegionTheWeightIsOneForItsJoint) {
  TubeCase c;
  c.options.gamma = 0.4;  // regions are ~1 long: a Gamma-ball of diameter 0.8 fits inside
  const WeightResult r = c.run();
  GeodesicSearch search(c.topology);
  const double gamma = c.options.gamma * c.segment_length;
  std::int64_t inside = 0;
  for (std::int32_t v = 0; v < c.mesh.num_vertices(); ++v) {
    bool pure = true;
    search.run(std::span(&v, 1), gamma, [&](std::int32_t u, double t) {
      pure = pure && (t >= gamma || r.region[u] == r.region[v]);
      return pure;
    });
    if (!pure) continue;
    ++inside;
    ASSERT_EQ(r.weights.offsets[v + 1] - r.weights.offsets[v], 1) << v;
    EXPECT_EQ(r.weights.joint[r.weights.offsets[v]], r.region[v]);
    EXPECT_EQ(r.weights.weight[r.weights.offsets[v]], 1.0);  // exact: x / x of one joint
  }
  EXPECT_GT(inside, 100);  // the end joints' regions are longer than Gamma: interiors exist
}

// Largest |w_k(u) - w_k(v)| * Gamma / |uv| over the edges uv and joints k.
double max_scaled_jump(const MeshTopology& t, const SkinWeights& w, std::int32_t joints,
                       double gamma) {
  double worst = 0.0;
  for (std::int32_t v = 0; v + 1 < static_cast<std::int32_t>(t.offsets.size()); ++v) {
    for (std::int32_t k = t.offsets[v]; k < t.offsets[v + 1]; ++k) {
      const std::int32_t u = t.neighbors[k];
      for (std::int32_t j = 0; j < joints; ++j) {
        const double jump = std::abs(weight_of(w, u, j) - weight_of(w, v, j));
        worst = std::max(worst, jump * gamma / t.edge_length[k]);
      }
    }
  }
  return worst;
}

TEST(Weights, WithGammaWeightsChangeSmoothlyAcrossRegionBorders) {
  TubeCase c;
  const WeightResult r = c.run();
  const double gamma = c.options.gamma * c.segment_length;
  const double smooth = max_scaled_jump(c.topology, r.weights, 6, gamma);
  std::printf("max |dw| * Gamma / |uv| = %.3f\n", smooth);
  // Eqn. 3.3 is the region indicator filtered by a cone of radius Gamma, whose slope is at most
  // ~1/Gamma (1D: exactly 1/Gamma at the border); graph distances and the discrete ball add
  // a little. Measured 1.14 here; 2.0 leaves room but fails a step (which scores Gamma/|uv|=15).
  EXPECT_LT(smooth, 2.0) << "max |dw| * Gamma / |uv| = " << smooth;
  c.options.gamma = 0.0;
  const double step = max_scaled_jump(c.topology, c.run().weights, 6, gamma);
  EXPECT_GT(step, 10.0) << "without smoothing the weights step at borders";
}

TEST(Weights, IslandRemovalLeavesOneConnectedSeedRegion) {
  // Two legs 1 wide, 1 apart (slot y in [1, 2] for x > 1); joint 0 sits on the lower leg near
  // its end with a seed ball (alpha * r_0 = 2) that also covers the upper leg across the slot.
  const Mesh m = test::make_u_strip(40, 30, 0.1, 1.0, 1.0);
  const MeshTopology t = build_topology(m);
  std::vector<WeightJoint> joints(2);
  joints[0].position = {3.5, 0.5, 0.0};
  joints[0].seed_faces = {test::closest_face(m, joints[0].position), -1};
  joints[1].position = {0.5, 1.5, 0.0};
  joints[1].seed_faces = {test::closest_face(m, joints[1].position), -1};
  const double segment_length = 3.0;
  WeightOptions o;
  // r_0 is the distance to the farthest vertex of its face (single hit: one face only).
  double r0 = 0.0;
  for (int k = 0; k < 3; ++k) {
    r0 = std::max(r0, (Eigen::Vector3d(m.positions.row(m.faces(joints[0].seed_faces[0], k))) -
                       joints[0].position)
                          .norm());
  }
  joints[0].alpha = 2.0 / r0;
  const Result<WeightResult> r = compute_weights(m, t, joints, segment_length, o);
  ASSERT_TRUE(r.is_ok()) << r.error().to_string();
  EXPECT_NEAR(r->seed_radius[0], r0, 1e-15);  // same max over the same three vertices
  std::int64_t upper_in_ball = 0;
  for (std::int32_t v = 0; v < m.num_vertices(); ++v) {
    const Eigen::Vector3d q = m.positions.row(v);
    if (q.y() > 1.95 && q.x() > 1.0 && (q - joints[0].position).norm() < 2.0) ++upper_in_ball;
    if (r->seed_region[v] == 0) {
      EXPECT_LT(q.y(), 1.05) << "joint 0 seed vertex on the upper leg";
    }
  }
  EXPECT_GT(upper_in_ball, 50);                  // the seed ball does reach the upper leg ...
  EXPECT_GE(r->islands_removed, upper_in_ball);  // ... and all of that piece was dropped
  EXPECT_TRUE(connected(t, r->seed_region, 0));
  EXPECT_TRUE(connected(t, r->seed_region, 1));
  // Growth gives each joint one connected region covering the strip.
  EXPECT_TRUE(connected(t, r->region, 0));
  EXPECT_TRUE(connected(t, r->region, 1));
}

TEST(Weights, GrowthAssignsEveryVertexOfAConnectedMeshToOneConnectedRegion) {
  TubeCase c;
  c.joints[2].beta = 3.0;  // a stronger growth power must still leave connected regions
  const WeightResult r = c.run();
  for (std::int32_t v = 0; v < c.mesh.num_vertices(); ++v) ASSERT_GE(r.region[v], 0) << v;
  for (std::int32_t j = 0; j < 6; ++j) {
    EXPECT_TRUE(connected(c.topology, r.region, j)) << "region " << j;
    EXPECT_GT(std::count(r.region.begin(), r.region.end(), j), 0) << "region " << j;
  }
  // beta = 3 grows joint 2 farther than its neighbours, whose regions shrink.
  EXPECT_GT(std::count(r.region.begin(), r.region.end(), 2),
            std::count(r.region.begin(), r.region.end(), 3));
}

TEST(Weights, ComponentWithoutJointsGoesToTheNearestJoint) {
  const Mesh tube = test::make_tube(6.0, 0.5, 31, 16);
  const Mesh m = test::append(tube, tube, {0.0, 3.0, 0.0});
  const MeshTopology t = build_topology(m);
  ASSERT_EQ(t.num_components, 2);
  const std::vector<WeightJoint> joints = test::joints_along_x(tube, 0.5, {1.0, 3.0, 5.0});
  const Result<WeightResult> r = compute_weights(m, t, joints, 2.0, WeightOptions{});
  ASSERT_TRUE(r.is_ok()) << r.error().to_string();
  for (std::int32_t v = static_cast<std::int32_t>(tube.num_vertices()); v < m.num_vertices(); ++v) {
    const Eigen::Vector3d q = m.positions.row(v);
    std::int32_t nearest = 0;
    for (std::int32_t j = 1; j < 3; ++j) {
      if ((q - joints[j].position).norm() < (q - joints[nearest].position).norm()) nearest = j;
    }
    EXPECT_EQ(r->region[v], nearest) << v;
  }
  expect_rows_are_partitions_of_unity(m, t, *r);
}

TEST(Weights, UnreferencedVerticesGetNoRegionAndNoWeights) {
  TubeCase c;
  c.mesh.positions.conservativeResize(c.mesh.num_vertices() + 1, 3);
  c.mesh.positions.bottomRows(1) << 3.0, 0.0, 0.0;  // on the axis, next to joint 2
  c.topology = build_topology(c.mesh);
  const WeightResult r = c.run();
  const std::int32_t extra = static_cast<std::int32_t>(c.mesh.num_vertices()) - 1;
  EXPECT_EQ(r.region[extra], -1);
  EXPECT_EQ(r.seed_region[extra], -1);
  EXPECT_EQ(r.weights.offsets[extra + 1], r.weights.offsets[extra]);
  expect_rows_are_partitions_of_unity(c.mesh, c.topology, r);
}

TEST(Weights, SampledSmoothingAgreesWithExact) {
  TubeCase c;
  const WeightResult exact = c.run();
  ASSERT_EQ(exact.smoothing_centres, 0);
  c.options.smoothing_spacing = 0.2;
  const WeightResult sampled = c.run();
  ASSERT_GT(sampled.smoothing_centres, 0);
  EXPECT_LT(sampled.smoothing_centres, c.mesh.num_vertices() / 5);
  expect_rows_are_partitions_of_unity(c.mesh, c.topology, sampled);
  double max_error = 0.0, sum_error = 0.0;
  std::int64_t count = 0;
  for (std::int32_t v = 0; v < c.mesh.num_vertices(); ++v) {
    for (std::int32_t j = 0; j < 6; ++j) {
      const double e = std::abs(weight_of(exact.weights, v, j) - weight_of(sampled.weights, v, j));
      max_error = std::max(max_error, e);
      sum_error += e;
      ++count;
    }
  }
  const double mean_error = sum_error / static_cast<double>(count);
  std::printf("sampled vs exact (h = 0.2 Gamma, %lld centres): max %.4f, mean %.5f\n",
              static_cast<long long>(sampled.smoothing_centres), max_error, mean_error);
  // A vertex blends centres within 2h = 0.4 Gamma, over which the weight (slope <= ~1/Gamma)
  // changes by up to 0.4; the tent blend averages that out to a small fraction. Measured over
  // all vertices and joints: max 0.042, mean 0.0076. Bounds: ~2x and ~1.6x the measured values.
  EXPECT_LT(max_error, 0.08);
  EXPECT_LT(mean_error, 0.012);
  // Region interiors are exact in the sampled method too.
  for (std::int32_t v = 0; v < c.mesh.num_vertices(); ++v) {
    if (exact.weights.offsets[v + 1] - exact.weights.offsets[v] != 1) continue;
    const double w = weight_of(sampled.weights, v, exact.weights.joint[exact.weights.offsets[v]]);
    EXPECT_GT(w, 1.0 - 0.08) << v;  // same bound as above
  }
}

TEST(Weights, MaxInfluencesKeepsTheLargestWeightsRenormalised) {
  TubeCase c;
  c.options.gamma = 3.0;  // wide blend: up to 5-6 joints per vertex
  const WeightResult wide = c.run();
  c.options.max_influences = 2;
  const WeightResult two = c.run();
  std::int32_t widest = 0;
  for (std::int32_t v = 0; v < c.mesh.num_vertices(); ++v) {
    widest = std::max(widest, wide.weights.offsets[v + 1] - wide.weights.offsets[v]);
    ASSERT_LE(two.weights.offsets[v + 1] - two.weights.offsets[v], 2);
  }
  EXPECT_GT(widest, 2);
  expect_rows_are_partitions_of_unity(c.mesh, c.topology, two);
}

TEST(Weights, ResultDoesNotDependOnTheThreadCount) {
  TubeCase c;
  for (double spacing : {0.0, 0.2}) {
    c.options.smoothing_spacing = spacing;
    c.options.threads = 1;
    const WeightResult one = c.run();
    c.options.threads = 3;
    const WeightResult three = c.run();
    EXPECT_EQ(one.region, three.region);
    EXPECT_EQ(one.weights.offsets, three.weights.offsets);
    EXPECT_EQ(one.weights.joint, three.weights.joint);
    EXPECT_EQ(one.weights.weight, three.weights.weight);  // same sums in the same order
  }
}

TEST(Weights, ProgressIsMonotoneBoundedAndEndsAtOne) {
  TubeCase c;
  for (double spacing : {0.0, 0.2}) {
    std::vector<double> calls;
    c.options.smoothing_spacing = spacing;
    c.options.progress = [&](double f) { calls.push_back(f); };
    c.run();
    ASSERT_FALSE(calls.empty());
    EXPECT_LE(calls.size(), 102u);
    EXPECT_TRUE(std::is_sorted(calls.begin(), calls.end()));
    EXPECT_EQ(calls.back(), 1.0);
  }
}

TEST(Weights, CancelReturnsCancelled) {
  TubeCase c;
  std::atomic<bool> cancel{false};
  c.options.cancel = &cancel;
  c.options.progress = [&](double f) {
    if (f > 0.3) cancel = true;
  };
  for (double spacing : {0.0, 0.2}) {
    cancel = false;
    c.options.smoothing_spacing = spacing;
    const Result<WeightResult> r =
        compute_weights(c.mesh, c.topology, c.joints, c.segment_length, c.options);
    ASSERT_FALSE(r.is_ok());
    EXPECT_EQ(r.error().code(), StatusCode::kCancelled);
    EXPECT_EQ(r.error().message(), "cancelled");
  }
}

TEST(Weights, EveryInvalidInputGivesInvalidArgument) {
  const TubeCase base;
  const auto faces = static_cast<std::int32_t>(base.mesh.num_faces());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<std::pair<std::string, std::function<void(TubeCase&)>>> cases = {
      {"no joints", [](TubeCase& c) { c.joints.clear(); }},
      {"segment_length 0", [](TubeCase& c) { c.segment_length = 0.0; }},
      {"segment_length < 0", [](TubeCase& c) { c.segment_length = -1.0; }},
      {"segment_length nan", [&](TubeCase& c) { c.segment_length = nan; }},
      {"segment_length inf", [&](TubeCase& c) { c.segment_length = inf; }},
      {"gamma < 0", [](TubeCase& c) { c.options.gamma = -0.5; }},
      {"gamma nan", [&](TubeCase& c) { c.options.gamma = nan; }},
      {"gamma inf", [&](TubeCase& c) { c.options.gamma = inf; }},
      {"alpha 0", [](TubeCase& c) { c.joints[1].alpha = 0.0; }},
      {"alpha < 0", [](TubeCase& c) { c.joints[1].alpha = -1.0; }},
      {"alpha nan", [&](TubeCase& c) { c.joints[1].alpha = nan; }},
      {"beta 0", [](TubeCase& c) { c.joints[2].beta = 0.0; }},
      {"beta inf", [&](TubeCase& c) { c.joints[2].beta = inf; }},
      {"position nan", [&](TubeCase& c) { c.joints[0].position.x() = nan; }},
      {"first seed face -1", [](TubeCase& c) { c.joints[0].seed_faces[0] = -1; }},
      {"first seed face too large", [&](TubeCase& c) { c.joints[0].seed_faces[0] = faces; }},
      {"second seed face -2", [](TubeCase& c) { c.joints[0].seed_faces[1] = -2; }},
      {"second seed face too large", [&](TubeCase& c) { c.joints[3].seed_faces[1] = faces; }},
      {"max_influences 0", [](TubeCase& c) { c.options.max_influences = 0; }},
      {"threads < 0", [](TubeCase& c) { c.options.threads = -1; }},
      {"smoothing_spacing < 0", [](TubeCase& c) { c.options.smoothing_spacing = -0.1; }},
      {"topology of another mesh", [](TubeCase& c) { c.topology.vertex_area.pop_back(); }},
  };
  for (const auto& [name, mutate] : cases) {
    TubeCase c;
    mutate(c);
    const Result<WeightResult> r =
        compute_weights(c.mesh, c.topology, c.joints, c.segment_length, c.options);
    ASSERT_FALSE(r.is_ok()) << name;
    EXPECT_EQ(r.error().code(), StatusCode::kInvalidArgument) << name;
    EXPECT_FALSE(r.error().message().empty()) << name;
  }
}

TEST(Weights, SingleSeedFaceUsesThatFaceOnly) {
  TubeCase c;
  for (auto& j : c.joints) j.seed_faces[1] = -1;
  const WeightResult r = c.run();
  for (std::size_t i = 0; i < c.joints.size(); ++i) {
    double r_face = 0.0;
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d q = c.mesh.positions.row(c.mesh.faces(c.joints[i].seed_faces[0], k));
      r_face = std::max(r_face, (q - c.joints[i].position).norm());
    }
    EXPECT_EQ(r.seed_radius[i], r_face);  // exact: the same max over the same vertices
  }
  expect_rows_are_partitions_of_unity(c.mesh, c.topology, r);
}

// The shared arm with the joints of arm.tgf (libigl), seed faces picked by position.
TEST(Weights, ArmMeshWithItsSkeleton) {
  const std::string dir = TENSEPOSE_SHARED_MESHES;
  std::ifstream tgf(dir + "/arm.tgf");
  if (!tgf) GTEST_SKIP() << "shared meshes not found at " << dir;
  Result<LoadedMesh> loaded = load_mesh_file(dir + "/arm.obj");
  ASSERT_TRUE(loaded.is_ok()) << loaded.error().to_string();
  const Mesh& mesh = loaded->mesh;
  std::vector<Eigen::Vector3d> points;
  std::string line;
  while (std::getline(tgf, line) && line[0] != '#') {
    std::istringstream in(line);
    int index = 0;
    Eigen::Vector3d p;
    in >> index >> p.x() >> p.y() >> p.z();
    points.push_back(p);
  }
  ASSERT_EQ(points.size(), 5u);
  double ls = 0.0;  // bones 1-2, 2-3, 3-4, 4-5
  for (std::size_t k = 0; k + 1 < points.size(); ++k) ls += (points[k + 1] - points[k]).norm();
  ls /= 4.0;
  std::vector<WeightJoint> joints;
  for (const Eigen::Vector3d& p : points) {
    Result<JointPlacement> placed = place_joint_from_position(mesh, p);
    ASSERT_TRUE(placed.is_ok()) << placed.error().to_string();
    WeightJoint j;
    j.position = p;
    j.seed_faces = placed->seed_faces;
    joints.push_back(j);
  }
  const MeshTopology topology = build_topology(mesh);
  const Result<WeightResult> r = compute_weights(mesh, topology, joints, ls, WeightOptions{});
  ASSERT_TRUE(r.is_ok()) << r.error().to_string();
  expect_rows_are_partitions_of_unity(mesh, topology, *r);
  for (std::int32_t j = 0; j < 5; ++j) {
    EXPECT_TRUE(connected(topology, r->seed_region, j)) << "seed region " << j;
    EXPECT_TRUE(connected(topology, r->region, j)) << "region " << j;
    EXPECT_GT(std::count(r->region.begin(), r->region.end(), j), 0) << "region " << j;
  }
  std::printf("arm: %lld faces, %.1f ms (seeds %.1f, islands %.1f, growth %.1f, smoothing %.1f)\n",
              static_cast<long long>(mesh.num_faces()), r->timings.total_ms, r->timings.seeds_ms,
              r->timings.islands_ms, r->timings.growth_ms, r->timings.smoothing_ms);
}

}  // namespace
}  // namespace tp
