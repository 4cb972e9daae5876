// Frames of real meshes with their weights (../shared/meshes): decoded with GET /mesh and GET
// /skin as a client does, within the grid's max_error of the core's own deformation, under 1.5
// payload bytes per vertex. The hand with its TGF skeleton, where the skin basis also follows
// the weights (a skeleton without weights frames with skin version 0); and every other mesh of
// the folder with joints placed by clicks, as the page places them.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>

#include "service.h"
#include "tensepose/bridge/pose_convert.h"
#include "tensepose/bridge/skeleton_convert.h"
#include "tensepose/core/tgf.h"
#include "tensepose/protocol/frame_codec.h"

namespace tp::server {
namespace {

using namespace std::chrono_literals;

std::filesystem::path shared(const std::string& name) {
  return std::filesystem::path(TENSEPOSE_SHARED_MESHES) / name;
}

// The largest coordinate difference between a decoded frame and the core's blend of the same
// pose, computed by a deformer of its own from the session's mesh and bound skeleton.
double worst_error(const Session& s, const protocol::SkeletonDoc& doc,
                   const protocol::PoseDoc& pose, const protocol::DecodedFrame& decoded) {
  auto mesh = std::make_shared<const Mesh>(s.mesh());
  auto topology = std::make_shared<const MeshTopology>(build_topology(*mesh));
  auto deformer = Deformer::create(mesh, topology, bridge::to_core(doc, *mesh).value());
  EXPECT_TRUE(deformer.is_ok());
  if (!deformer.is_ok()) return std::numeric_limits<double>::infinity();
  WeightOptions w;
  w.gamma = doc.gamma;
  w.threads = 1;
  EXPECT_TRUE(deformer->compute_weights(w).is_ok());
  EXPECT_TRUE(deformer->apply(bridge::to_core(pose, deformer->skeleton()).value()).is_ok());
  deformer->solve();
  Positions expected;
  deformer->deform(expected);
  double worst = 0.0;
  for (Eigen::Index v = 0; v < expected.rows(); ++v) {
    for (int a = 0; a < 3; ++a) {
      worst = std::max(worst, std::abs(decoded.positions[3 * v + a] - expected(v, a)));
    }
  }
  return worst;
}

TEST(SkinFrames, HandFrameDecodesWithinTheGridBoundOfTheCoreBlendAndIsSmall) {
  std::ifstream in(shared("hand_surface.obj"), std::ios::binary);
  auto tgf = load_tgf_file(shared("hand.tgf").string());
  if (!in || !tgf.is_ok()) GTEST_SKIP() << "needs ../shared/meshes/hand_surface.obj, hand.tgf";
  const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)), {});
  Metrics metrics;
  ServiceOptions options;
  options.workers = 1;
  Service service(options, metrics);
  auto created = service.create_from_bytes(bytes, MeshFormat::kObj);
  ASSERT_TRUE(created.is_ok()) << created.error().message;
  Session& s = *created.value();
  ASSERT_TRUE(s.set_skeleton(bridge::to_doc(tgf.value(), 1.0, 1.5)).is_ok());
  EXPECT_EQ(s.skin(), nullptr);  // no weights yet: no skin
  ASSERT_TRUE(s.compute_weights({}).is_ok());
  ASSERT_NE(s.skin(), nullptr);
  auto skin = protocol::read_skin_basis(s.skin()->bytes);
  ASSERT_TRUE(skin.is_ok()) << skin.error().message;
  auto basis = protocol::read_frame_basis(*s.mesh_draco());
  ASSERT_TRUE(basis.is_ok());

  const auto doc = s.skeleton_doc().value();
  protocol::PoseDoc pose;
  pose.joints.push_back({doc.joints.front().id, true, std::nullopt, std::nullopt});
  pose.joints.push_back({doc.joints.back().id, true, std::nullopt,
                         protocol::Quat{0, 0, std::sin(0.35), std::cos(0.35)}});
  auto ticket = s.apply_edit(pose, std::nullopt);
  ASSERT_TRUE(ticket.is_ok());
  FramePtr frame = s.wait_for_frame(ticket.value(), 60s);
  ASSERT_NE(frame, nullptr);
  auto decoded = protocol::decode_frame(frame->bytes, basis.value(), &skin.value());
  ASSERT_TRUE(decoded.is_ok()) << decoded.error().message;
  EXPECT_EQ(decoded->header.skin_version, skin->version);
  EXPECT_LE(static_cast<double>(decoded->header.payload_bytes),
            1.5 * static_cast<double>(s.mesh().num_vertices()));

  // Half a grid step, plus float32 rounding of the decoded coordinates (|x| < 2: 2.4e-7).
  EXPECT_LE(worst_error(s, doc, pose, decoded.value()), s.grid().max_error() + 3e-7);
}

// A click from below the thinnest axis at a fraction of the longest one, through the middle of
// the third: the page's way of placing a joint, which lands between the first two faces hit.
protocol::Ray click(const Mesh& mesh, double fraction) {
  const Eigen::RowVector3d lo = mesh.positions.colwise().minCoeff();
  const Eigen::RowVector3d hi = mesh.positions.colwise().maxCoeff();
  const Eigen::RowVector3d extent = hi - lo;
  std::array<int, 3> axes{0, 1, 2};  // longest, middle, thinnest
  std::sort(axes.begin(), axes.end(), [&](int a, int b) { return extent[a] > extent[b]; });
  const auto [along, across, through] = axes;
  protocol::Ray ray;
  ray.origin[along] = lo[along] + fraction * extent[along];
  ray.origin[across] = 0.5 * (lo[across] + hi[across]);
  ray.origin[through] = lo[through] - extent[through];
  ray.direction[through] = 1.0;
  return ray;
}

// Every other mesh of ../shared/meshes (fat, branching, genus 4, open, many components), with a
// chain of up to 7 joints clicked along its longest axis (the clicks that miss the shape are
// left out, as a user would retry them) and weights computed: every joint gets a region, and
// frames of the last joint swung about the first decode within the grid's max_error of the
// core's blend at under 1.5 payload bytes per vertex.
TEST(SkinFrames, ClickedSkeletonsOnEveryRealMeshFrameSmallAndTrue) {
  const char* names[] = {
      "fox.ply",      "decimated-knight.off", "cow.off", "spot.obj", "fertility.off",
      "cylinder.off", "cactus.off",           "bar.off", "arm.obj",  "horse.ply",
      "ogre.obj"};
  Metrics metrics;
  ServiceOptions options;
  options.workers = 1;
  Service service(options, metrics);
  int meshes = 0;
  for (const std::string name : names) {
    std::ifstream in(shared(name), std::ios::binary);
    if (!in) continue;
    SCOPED_TRACE(name);
    ++meshes;
    const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)), {});
    auto created = service.create_from_bytes(
        bytes, mesh_format_from_name(name.substr(name.rfind('.') + 1)).value());
    ASSERT_TRUE(created.is_ok()) << created.error().message;
    Session& s = *created.value();
    protocol::SkeletonDoc skeleton;
    for (int k = 0; k < 7; ++k) {
      protocol::SkeletonDoc tried = skeleton;
      tried.joints.push_back({"j" + std::to_string(k), std::nullopt,
                              click(s.mesh(), 0.1 + 0.8 * k / 6.0), 1.0, 1.0, std::nullopt});
      if (s.set_skeleton(tried).is_ok()) skeleton = tried;
    }
    ASSERT_GE(skeleton.joints.size(), 2u);
    for (std::size_t j = 0; j + 1 < skeleton.joints.size(); ++j) {
      skeleton.segments.push_back({skeleton.joints[j].id, skeleton.joints[j + 1].id});
    }
    ASSERT_TRUE(s.set_skeleton(skeleton).is_ok());
    auto weights = s.compute_weights({});
    ASSERT_TRUE(weights.is_ok()) << weights.error().message;
    EXPECT_TRUE(weights->regionless_joints.empty()) << weights->regionless_joints.front();
    auto skin = protocol::read_skin_basis(s.skin()->bytes);
    auto basis = protocol::read_frame_basis(*s.mesh_draco());
    ASSERT_TRUE(skin.is_ok() && basis.is_ok());

    const auto doc = s.skeleton_doc().value();
    const auto at = [](const protocol::JointDoc& j) {
      const protocol::Vec3 p = j.position.value();
      return Eigen::Vector3d(p[0], p[1], p[2]);
    };
    const Eigen::Vector3d first = at(doc.joints.front()), last = at(doc.joints.back());
    for (const double angle : {0.3, 0.9}) {
      // The last joint swung about the first, about an axis across the chain.
      const Eigen::Vector3d arm = last - first;
      const Eigen::Vector3d swung =
          first + Eigen::AngleAxisd(angle, arm.unitOrthogonal()).toRotationMatrix() * arm;
      protocol::PoseDoc pose;
      pose.joints.push_back({doc.joints.front().id, true, std::nullopt, std::nullopt});
      pose.joints.push_back({doc.joints.back().id, true,
                             protocol::Vec3{swung.x(), swung.y(), swung.z()}, std::nullopt});
      auto ticket = s.apply_edit(pose, std::nullopt);
      ASSERT_TRUE(ticket.is_ok()) << ticket.error().message;
      FramePtr frame = s.wait_for_frame(ticket.value(), 60s);
      ASSERT_NE(frame, nullptr);
      auto decoded = protocol::decode_frame(frame->bytes, basis.value(), &skin.value());
      ASSERT_TRUE(decoded.is_ok()) << decoded.error().message;
      EXPECT_LE(static_cast<double>(decoded->header.payload_bytes),
                1.5 * static_cast<double>(s.mesh().num_vertices()))
          << "angle " << angle;
      // Half a grid step, plus float32 rounding of the decoded coordinates (2^-24 of the
      // largest one, doubled for the rest position the decoder adds to).
      const double largest = s.mesh().positions.cwiseAbs().maxCoeff() + arm.norm();
      EXPECT_LE(worst_error(s, doc, pose, decoded.value()),
                s.grid().max_error() + largest * std::ldexp(1.0, -23))
          << "angle " << angle;
    }
  }
  if (meshes == 0) GTEST_SKIP() << "needs ../shared/meshes";
}

}  // namespace
}  // namespace tp::server
