// Frames of a real mesh with its weights (hand_surface.obj and hand.tgf from ../shared/meshes):
// decoded with GET /mesh and GET /skin as a client does, within the grid's max_error of the
// core's own deformation, under 1.5 payload bytes per vertex, and the skin basis follows the
// weights (a skeleton without weights frames with skin version 0).
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iterator>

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

  // The core's blend of the same pose, from its own deformer.
  auto mesh = std::make_shared<const Mesh>(s.mesh());
  auto topology = std::make_shared<const MeshTopology>(build_topology(*mesh));
  auto deformer = Deformer::create(mesh, topology, bridge::to_core(doc, *mesh).value());
  ASSERT_TRUE(deformer.is_ok());
  WeightOptions w;
  w.gamma = doc.gamma;
  w.threads = 1;
  ASSERT_TRUE(deformer->compute_weights(w).is_ok());
  ASSERT_TRUE(deformer->apply(bridge::to_core(pose, deformer->skeleton()).value()).is_ok());
  deformer->solve();
  Positions expected;
  deformer->deform(expected);
  double worst = 0.0;
  for (Eigen::Index v = 0; v < expected.rows(); ++v) {
    for (int a = 0; a < 3; ++a) {
      worst = std::max(worst, std::abs(decoded->positions[3 * v + a] - expected(v, a)));
    }
  }
  // Half a grid step, plus float32 rounding of the decoded coordinates (|x| < 2: 2.4e-7).
  EXPECT_LE(worst, s.grid().max_error() + 3e-7);
}

}  // namespace
}  // namespace tp::server
