// Weights with skeletons given as joint positions (a TGF file, a skeleton JSON, PUT /skeleton
// without picks) on fat bars, the shared meshes and the creature sample (issue 9):
//
//  - every joint owns a region (paper 3.3.1: seed regions are where each joint's potential is
//    the maximum; a joint without one would get no weight and its motion would be lost);
//  - at least 95% of the vertices have as dominant joint (largest weight) one within 1.5x the
//    distance of their nearest joint: weights follow the skeleton's geometry;
//  - a 90 degree twist of a fat bar turns the ring at every interior joint linearly along the
//    bar, within 10% of the twist (the STGM frames twist linearly; a step would be the
//    candy-wrapper of weights that skip joints);
//  - a foot joint dragged by d moves its nearest vertices by at least 0.9 d (the end of a limb
//    follows its joint instead of staying behind).
//
// Skeletons for the fox and spot are written here as a user would give them: joint positions
// inside the shape. Shared meshes are read from ../shared/meshes and skipped when absent.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <numbers>
#include <string>

#include "tensepose/core/deformer.h"
#include "tensepose/core/mesh_io.h"
#include "tensepose/core/picking.h"
#include "tensepose/core/shapes.h"
#include "tensepose/core/tgf.h"

namespace tp {
namespace {

constexpr double kPi = std::numbers::pi;

struct Bound {
  std::shared_ptr<const Mesh> mesh;
  Deformer deformer;
};

Bound bind(Mesh mesh, Skeleton skeleton, WeightOptions wo = {}) {
  auto shared = std::make_shared<const Mesh>(std::move(mesh));
  auto topology = std::make_shared<const MeshTopology>(build_topology(*shared));
  Result<Deformer> d = Deformer::create(shared, topology, std::move(skeleton));
  EXPECT_TRUE(d.is_ok()) << d.error().to_string();
  const Status s = d->compute_weights(wo);
  EXPECT_TRUE(s.is_ok()) << s.to_string();
  return {shared, std::move(d).value()};
}

struct Joints {
  std::vector<const char*> names;
  std::vector<Eigen::Vector3d> positions;
  std::vector<std::pair<int, int>> segments;
};

Skeleton skeleton_of(const Joints& j) {
  Skeleton s;
  for (std::size_t k = 0; k < j.names.size(); ++k) {
    Joint joint;
    joint.name = j.names[k];
    joint.rest_position = j.positions[k];
    s.joints.push_back(joint);
  }
  for (auto [a, b] : j.segments) s.segments.push_back({a, b});
  return s;
}

// A point is inside a closed mesh when a ray from it crosses the surface an odd number of times.
bool inside(const Mesh& mesh, const Eigen::Vector3d& p) {
  const std::vector<RayHit> hits =
      intersect_ray(mesh, mesh.positions, p, Eigen::Vector3d(0.31, 0.52, 0.79));
  return hits.size() % 2 == 1;
}

struct Quality {
  int joints = 0;
  int owning = 0;     // joints with at least one vertex in their region R_i
  int dominant = 0;   // joints that are the dominant joint of at least one vertex
  double near = 0.0;  // fraction of vertices whose dominant joint is within 1.5x the nearest
  std::string missing;
};

Quality quality(const Deformer& d) {
  const WeightResult& w = *d.weights();
  const Skeleton& s = d.skeleton();
  Quality q;
  q.joints = static_cast<int>(s.joints.size());
  std::vector<char> owns(s.joints.size(), 0), dominates(s.joints.size(), 0);
  for (std::int32_t r : w.region) {
    if (r >= 0) owns[static_cast<std::size_t>(r)] = 1;
  }
  std::int64_t counted = 0, good = 0;
  for (std::size_t v = 0; v + 1 < w.weights.offsets.size(); ++v) {
    const std::int32_t b = w.weights.offsets[v], e = w.weights.offsets[v + 1];
    if (b == e) continue;
    std::int32_t top = b;
    for (std::int32_t k = b; k < e; ++k) {
      if (w.weights.weight[k] > w.weights.weight[top]) top = k;
    }
    const auto dom = static_cast<std::size_t>(w.weights.joint[top]);
    dominates[dom] = 1;
    const Eigen::Vector3d p = d.mesh().positions.row(static_cast<Eigen::Index>(v));
    double nearest = std::numeric_limits<double>::infinity();
    for (const Joint& j : s.joints) nearest = std::min(nearest, (p - j.rest_position).norm());
    ++counted;
    good += (p - s.joints[dom].rest_position).norm() <= 1.5 * nearest;
  }
  for (std::size_t j = 0; j < s.joints.size(); ++j) {
    q.owning += owns[j];
    q.dominant += dominates[j];
    if (!owns[j]) q.missing += s.joints[j].name + " ";
  }
  q.near = counted ? static_cast<double>(good) / static_cast<double>(counted) : 0.0;
  return q;
}

// The bar: at least 95% near, with every joint dominant somewhere.
void expect_every_joint_owns_a_region_near_its_vertices(const Deformer& d) {
  const Quality q = quality(d);
  std::printf("[ quality  ] %d joints, %d own a region, %d dominate a vertex, %.1f%% near\n",
              q.joints, q.owning, q.dominant, 100.0 * q.near);
  EXPECT_EQ(q.owning, q.joints) << "joints without a region: " << q.missing;
  EXPECT_EQ(q.dominant, q.joints) << "joints dominant for some vertex";
  EXPECT_GE(q.near, 0.95) << "vertices whose dominant joint is within 1.5x their nearest joint";
  EXPECT_TRUE(d.weights()->regionless_joints.empty());
  // An end joint's nearest surface follows it: weight >= 0.9 at the referenced vertex nearest
  // to every joint with one segment (issue 9; the depth cap of smoothing_radius.h makes it 1).
  const std::vector<std::vector<std::int32_t>> incident = d.skeleton().incident_segments();
  const SkinWeights& w = d.weights()->weights;
  for (std::size_t j = 0; j < incident.size(); ++j) {
    if (incident[j].size() != 1) continue;
    std::int32_t nearest = -1;
    double best = std::numeric_limits<double>::infinity();
    for (std::int32_t v = 0; v + 1 < static_cast<std::int32_t>(w.offsets.size()); ++v) {
      if (w.offsets[v] == w.offsets[v + 1]) continue;
      const double dist =
          (Eigen::Vector3d(d.mesh().positions.row(v)) - d.skeleton().joints[j].rest_position)
              .norm();
      if (dist < best) {
        best = dist;
        nearest = v;
      }
    }
    double weight = 0.0;
    for (std::int32_t k = w.offsets[nearest]; k < w.offsets[nearest + 1]; ++k) {
      if (w.joint[k] == static_cast<std::int32_t>(j)) weight = w.weight[k];
    }
    EXPECT_GE(weight, 0.9) << "end joint " << d.skeleton().joints[j].name;
  }
}

// The bar: length 10, 7 joints on the axis at x = 0.5, 2, ..., 9.5 (segments 1.5).
GeneratedShape fat_bar(double radius) {
  BarOptions o;
  o.length = 10.0;
  o.radius = radius;
  o.rings = 81;
  o.sides = 32;
  GeneratedShape bar = make_bar(o);
  Joints j;
  static const char* names[] = {"j0", "j1", "j2", "j3", "j4", "j5", "j6"};
  for (int k = 0; k < 7; ++k) {
    j.names.push_back(names[k]);
    j.positions.emplace_back(0.5 + 1.5 * k, 0.0, 0.0);
    if (k > 0) j.segments.emplace_back(k - 1, k);
  }
  bar.skeleton = skeleton_of(j);
  return bar;
}

// Mean rotation about +x of the vertices within 0.1 of the plane x = x0 (a ring).
double ring_turn_degrees(const Positions& rest, const Positions& moved, double x0) {
  double sum = 0.0;
  int n = 0;
  for (Eigen::Index v = 0; v < rest.rows(); ++v) {
    if (std::abs(rest(v, 0) - x0) > 0.1 || std::hypot(rest(v, 1), rest(v, 2)) < 1e-6) continue;
    const double a = std::atan2(rest(v, 2), rest(v, 1));
    const double b = std::atan2(moved(v, 2), moved(v, 1));
    sum += std::remainder(b - a, 2.0 * kPi);
    ++n;
  }
  return n ? sum / n * 180.0 / kPi : 0.0;
}

TEST(WeightsRealMeshes, FatBarsGiveEveryJointARegion) {
  for (double radius : {0.3, 1.0, 1.5}) {
    SCOPED_TRACE("bar radius " + std::to_string(radius));
    GeneratedShape bar = fat_bar(radius);
    Bound b = bind(bar.mesh, bar.skeleton);
    expect_every_joint_owns_a_region_near_its_vertices(b.deformer);
  }
}

TEST(WeightsRealMeshes, NinetyDegreeTwistOfAFatBarIsLinearAtEveryInteriorJoint) {
  for (double radius : {0.3, 1.0, 1.5}) {
    SCOPED_TRACE("bar radius " + std::to_string(radius));
    GeneratedShape bar = fat_bar(radius);
    Bound b = bind(bar.mesh, bar.skeleton);
    const Skeleton& s = b.deformer.skeleton();
    Pose pose = Pose::all_free(s);
    pose.targets[0] = JointTarget{s.joints[0].rest_position, Eigen::Quaterniond::Identity()};
    pose.targets[6] =
        JointTarget{s.joints[6].rest_position,
                    Eigen::Quaterniond(Eigen::AngleAxisd(kPi / 2, Eigen::Vector3d::UnitX()))};
    ASSERT_TRUE(b.deformer.set_pose(pose).is_ok());
    ASSERT_TRUE(b.deformer.solve().converged);
    Positions moved;
    b.deformer.deform(moved);
    for (int k = 1; k < 6; ++k) {
      const double x = s.joints[static_cast<std::size_t>(k)].rest_position.x();
      const double expected = 90.0 * (x - 0.5) / 9.0;
      // 10% of the 90 degree twist.
      EXPECT_NEAR(ring_turn_degrees(b.mesh->positions, moved, x), expected, 9.0) << "joint " << k;
    }
  }
}

std::optional<Mesh> shared_mesh(const std::string& file) {
  const std::string path = std::string(TENSEPOSE_SHARED_MESHES) + "/" + file;
  if (!std::filesystem::exists(path)) return std::nullopt;
  Result<LoadedMesh> m = load_mesh_file(path);
  EXPECT_TRUE(m.is_ok()) << m.error().to_string();
  if (!m) return std::nullopt;
  return std::move(m->mesh);
}

void check_tgf(const std::string& mesh_file, const std::string& tgf_file) {
  std::optional<Mesh> mesh = shared_mesh(mesh_file);
  if (!mesh) GTEST_SKIP() << "shared meshes not found at " << TENSEPOSE_SHARED_MESHES;
  Result<Skeleton> s = load_tgf_file(std::string(TENSEPOSE_SHARED_MESHES) + "/" + tgf_file);
  ASSERT_TRUE(s.is_ok()) << s.error().to_string();
  Bound b = bind(std::move(*mesh), std::move(s).value());
  expect_every_joint_owns_a_region_near_its_vertices(b.deformer);
}

TEST(WeightsRealMeshes, HandWithItsTgfSkeleton) { check_tgf("hand_surface.obj", "hand.tgf"); }

TEST(WeightsRealMeshes, ArmWithItsTgfSkeleton) { check_tgf("arm.obj", "arm.tgf"); }

TEST(WeightsRealMeshes, CreatureSample) {
  GeneratedShape c = make_creature();
  Bound b = bind(c.mesh, c.skeleton);
  expect_every_joint_owns_a_region_near_its_vertices(b.deformer);
}

// The fox (z up, head towards -y): spine, neck, head, tail and four legs of three joints.
Joints fox_joints() {
  Joints j;
  j.names = {"hips",   "chest",   "neck",    "head",   "tail",    "tail_tip",
             "fl_top", "fl_knee", "fl_foot", "fr_top", "fr_knee", "fr_foot",
             "hl_top", "hl_knee", "hl_foot", "hr_top", "hr_knee", "hr_foot"};
  j.positions = {{0, 8, 36},     {0, -17, 31},  {0, -30, 36},  {0, -42, 42},   {0, 20, 30},
                 {0, 40, 13},    {-7, -17, 26}, {-7, -22, 10}, {-7.5, -26, 3}, {7, -17, 26},
                 {7.2, -22, 10}, {7.6, -26, 3}, {-7, 9, 24},   {-7.8, 11, 15}, {-8, 8, 3},
                 {7, 9, 24},     {8, 11, 15},   {8.8, 8, 3}};
  j.segments = {{0, 1},  {1, 2},   {2, 3},  {0, 4},   {4, 5},   {1, 6},  {6, 7},   {7, 8},  {1, 9},
                {9, 10}, {10, 11}, {0, 12}, {12, 13}, {13, 14}, {0, 15}, {15, 16}, {16, 17}};
  return j;
}

// Spot (y up, head towards -z): spine, neck, head and four legs of three joints.
Joints spot_joints() {
  Joints j;
  j.names = {"hips",    "chest",   "neck",   "head",    "fl_top",  "fl_knee", "fl_foot", "fr_top",
             "fr_knee", "fr_foot", "hl_top", "hl_knee", "hl_foot", "hr_top",  "hr_knee", "hr_foot"};
  j.positions = {
      {0, 0.1, 0.75},       {0, 0.1, 0.1},       {0, 0.3, -0.25},     {0, 0.55, -0.45},
      {-0.22, -0.1, 0.05},  {-0.22, -0.4, 0.03}, {-0.23, -0.62, 0.0}, {0.22, -0.1, 0.05},
      {0.22, -0.4, 0.03},   {0.23, -0.62, 0.0},  {-0.2, -0.1, 0.75},  {-0.2, -0.4, 0.77},
      {-0.19, -0.62, 0.79}, {0.2, -0.1, 0.75},   {0.2, -0.4, 0.77},   {0.19, -0.62, 0.79}};
  j.segments = {{0, 1}, {1, 2},  {2, 3},   {1, 4},   {4, 5},  {5, 6},   {1, 7},  {7, 8},
                {8, 9}, {0, 10}, {10, 11}, {11, 12}, {0, 13}, {13, 14}, {14, 15}};
  return j;
}

void check_animal(const std::string& file, const Joints& joints,
                  const std::vector<std::string>& feet) {
  std::optional<Mesh> mesh = shared_mesh(file);
  if (!mesh) GTEST_SKIP() << "shared meshes not found at " << TENSEPOSE_SHARED_MESHES;
  for (std::size_t k = 0; k < joints.names.size(); ++k) {
    ASSERT_TRUE(inside(*mesh, joints.positions[k])) << joints.names[k] << " is outside " << file;
  }
  Bound b = bind(std::move(*mesh), skeleton_of(joints));
  expect_every_joint_owns_a_region_near_its_vertices(b.deformer);

  const Skeleton& s = b.deformer.skeleton();
  const double diagonal = bounding_box(*b.mesh).diagonal();
  for (const std::string& foot : feet) {
    SCOPED_TRACE(foot);
    const auto f = static_cast<std::size_t>(*s.find(foot));
    // Drag the foot forward and out by 5% of the diagonal; the body stays where it is.
    const Eigen::Vector3d drag = 0.05 * diagonal * Eigen::Vector3d(0.6, 0.3, -0.2).normalized();
    Pose pose = Pose::all_free(s);
    pose.targets[static_cast<std::size_t>(*s.find("hips"))] =
        JointTarget{s.joints[*s.find("hips")].rest_position, Eigen::Quaterniond::Identity()};
    pose.targets[static_cast<std::size_t>(*s.find("chest"))] =
        JointTarget{s.joints[*s.find("chest")].rest_position, Eigen::Quaterniond::Identity()};
    pose.targets[f] = JointTarget{s.joints[f].rest_position + drag, Eigen::Quaterniond::Identity()};
    ASSERT_TRUE(b.deformer.set_pose(pose).is_ok());
    b.deformer.solve();
    Positions moved;
    b.deformer.deform(moved);
    // The 3 vertices nearest the foot joint.
    std::vector<std::pair<double, Eigen::Index>> near;
    for (Eigen::Index v = 0; v < moved.rows(); ++v) {
      near.emplace_back(
          (Eigen::Vector3d(b.mesh->positions.row(v)) - s.joints[f].rest_position).norm(), v);
    }
    std::partial_sort(near.begin(), near.begin() + 3, near.end());
    for (int k = 0; k < 3; ++k) {
      const Eigen::Index v = near[static_cast<std::size_t>(k)].second;
      EXPECT_GE((moved.row(v) - b.mesh->positions.row(v)).norm(), 0.9 * drag.norm())
          << "vertex " << v;
    }
  }
}

TEST(WeightsRealMeshes, FoxFeetFollowTheirJoints) {
  check_animal("fox.ply", fox_joints(), {"fl_foot", "hr_foot"});
}

TEST(WeightsRealMeshes, SpotFeetFollowTheirJoints) {
  check_animal("spot.obj", spot_joints(), {"fr_foot", "hl_foot"});
}

}  // namespace
}  // namespace tp
