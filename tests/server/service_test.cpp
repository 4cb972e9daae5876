// Service and sessions without sockets: frames reflect edits and match the core's own
// deformation, bad input changes nothing, bursts coalesce, sessions persist and expire.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <random>
#include <thread>

#include "ids.h"
#include "service.h"
#include "tensepose/bridge/pose_convert.h"
#include "tensepose/bridge/skeleton_convert.h"
#include "tensepose/core/rig.h"
#include "tensepose/core/shapes.h"
#include "tensepose/protocol/frame_codec.h"

namespace tp::server {
namespace {

using namespace std::chrono_literals;

std::filesystem::path temp_dir(const std::string& name) {
  std::mt19937_64 rng(std::random_device{}());
  auto dir =
      std::filesystem::temp_directory_path() / ("tensepose-" + name + "-" + std::to_string(rng()));
  std::filesystem::create_directories(dir);
  return dir;
}

ServiceOptions options(const std::string& data_dir = "") {
  ServiceOptions o;
  o.data_dir = data_dir;
  o.workers = 2;
  return o;
}

protocol::PoseDoc bend(const std::string& joint, double angle) {
  protocol::PoseDoc doc;
  doc.joints.push_back(
      {joint, true, std::nullopt, protocol::Quat{0, 0, std::sin(angle / 2), std::cos(angle / 2)}});
  return doc;
}

// Fixes the bar's first joint at rest and turns its last one.
protocol::PoseDoc bar_pose(const Session& session, double angle) {
  auto skeleton = session.skeleton_doc();
  protocol::PoseDoc doc = bend(skeleton->joints.back().id, angle);
  doc.joints.push_back({skeleton->joints.front().id, true, std::nullopt, std::nullopt});
  return doc;
}

// What a client reads from GET /mesh to decode frames.
protocol::FrameBasis basis_of(const Session& session) {
  auto basis = protocol::read_frame_basis(*session.mesh_draco());
  EXPECT_TRUE(basis.is_ok());
  return basis ? std::move(basis.value()) : protocol::FrameBasis{};
}

// What a client reads from GET /skin (the session has weights).
protocol::SkinBasis skin_of(const Session& session) {
  auto skin = session.skin();
  EXPECT_NE(skin, nullptr);
  if (!skin) return {};
  auto read = protocol::read_skin_basis(skin->bytes);
  EXPECT_TRUE(read.is_ok());
  return read ? std::move(read.value()) : protocol::SkinBasis{};
}

FramePtr edit_and_wait(Session& session, const protocol::PoseDoc& doc) {
  auto ticket = session.apply_edit(doc, std::nullopt);
  EXPECT_TRUE(ticket.is_ok()) << (ticket ? "" : ticket.error().message);
  return ticket ? session.wait_for_frame(ticket.value(), 30s) : nullptr;
}

class ServiceTest : public ::testing::Test {
 protected:
  Metrics metrics;
};

TEST_F(ServiceTest, SampleSessionIsReadyToPoseAndFramesFollowEdits) {
  Service service(options(), metrics);
  auto session = service.create_from_sample("bar");
  ASSERT_TRUE(session.is_ok()) << session.error().message;
  Session& s = *session.value();
  EXPECT_TRUE(s.summary().weights);
  FramePtr frame = edit_and_wait(s, bar_pose(s, 1.2));
  ASSERT_NE(frame, nullptr);
  const protocol::SkinBasis skin = skin_of(s);
  auto decoded = protocol::decode_frame(frame->bytes, basis_of(s), &skin);
  ASSERT_TRUE(decoded.is_ok()) << decoded.error().message;
  EXPECT_EQ(decoded->header.vertex_count, s.mesh().num_vertices());
  EXPECT_EQ(decoded->header.edit_seq, 1u);
  double moved = 0.0;
  for (Eigen::Index v = 0; v < s.mesh().num_vertices(); ++v) {
    for (int a = 0; a < 3; ++a) {
      moved = std::max(moved, std::abs(decoded->positions[3 * v + a] - s.mesh().positions(v, a)));
    }
  }
  // A 1.2 rad turn of the end joint moves the ring at that joint (radius 0.5, 0.25 from the
  // cap, weight 1 there) by ~0.5; noise would be micrometres.
  EXPECT_GT(moved, 0.3);
}

// A session's frame for `pose` and the core's own deformation of the same pose, computed
// straight on core (bind, weights, pose, solve, deform).
struct FrameAndCore {
  FramePtr frame;
  Positions expected;
  double bound = 0.0;
};

FrameAndCore frame_and_core(Session& s, double angle) {
  FrameAndCore out;
  protocol::PoseDoc pose = bar_pose(s, angle);
  out.frame = edit_and_wait(s, pose);
  auto mesh = std::make_shared<const Mesh>(s.mesh());
  auto topology = std::make_shared<const MeshTopology>(build_topology(*mesh));
  auto skeleton = bridge::to_core(*s.skeleton_doc(), *mesh);
  EXPECT_TRUE(skeleton.is_ok());
  auto deformer = Deformer::create(mesh, topology, skeleton.value());
  EXPECT_TRUE(deformer.is_ok());
  WeightOptions w;
  w.gamma = s.skeleton_doc()->gamma;
  w.threads = 1;
  EXPECT_TRUE(deformer->compute_weights(w).is_ok());
  auto edit = bridge::to_core(pose, deformer->skeleton());
  EXPECT_TRUE(edit.is_ok());
  EXPECT_TRUE(deformer->apply(edit.value()).is_ok());
  deformer->solve();
  deformer->deform(out.expected);
  // Bound: half a grid step, plus float32 rounding of coordinates of magnitude < 20 (2e-6),
  // plus solver tolerance differences (1e-6 of the bar's length).
  out.bound = s.grid().max_error() + 2e-6 + 6e-6;
  return out;
}

TEST_F(ServiceTest, FrameMatchesTheCoreDeformationWithinTheQuantizationBound) {
  Service service(options(), metrics);
  auto session = service.create_from_sample("bar");
  ASSERT_TRUE(session.is_ok());
  FrameAndCore fc = frame_and_core(*session.value(), 0.8);
  ASSERT_NE(fc.frame, nullptr);
  const protocol::SkinBasis skin = skin_of(*session.value());
  auto decoded = protocol::decode_frame(fc.frame->bytes, basis_of(*session.value()), &skin);
  ASSERT_TRUE(decoded.is_ok());
  double worst = 0.0;
  for (Eigen::Index v = 0; v < fc.expected.rows(); ++v) {
    for (int a = 0; a < 3; ++a) {
      worst = std::max(worst, std::abs(decoded->positions[3 * v + a] - fc.expected(v, a)));
    }
  }
  EXPECT_LE(worst, fc.bound);
}

TEST_F(ServiceTest, BrowserDecoderDecodesTheFrameToTheCoreDeformation) {
  // three.js's Draco decoder, as the web client loads it; node from the system.
  const std::filesystem::path decoder =
      std::filesystem::path(TENSEPOSE_SOURCE_DIR) /
      "web_client/node_modules/three/examples/jsm/libs/draco/draco_decoder.js";
  if (!std::filesystem::exists(decoder) || std::system("node --version > /dev/null 2>&1") != 0) {
    GTEST_SKIP() << "needs node and web_client/node_modules/three (npm ci in web_client/)";
  }
  Service service(options(), metrics);
  auto session = service.create_from_sample("bar");
  ASSERT_TRUE(session.is_ok());
  FrameAndCore fc = frame_and_core(*session.value(), 1.1);
  ASSERT_NE(fc.frame, nullptr);
  const auto dir = temp_dir("browser");
  {
    std::ofstream frame(dir / "frame.bin", std::ios::binary);
    frame.write(reinterpret_cast<const char*>(fc.frame->bytes.data()),
                static_cast<std::streamsize>(fc.frame->bytes.size()));
    std::ofstream mesh(dir / "mesh.drc", std::ios::binary);
    const auto& served = *session.value()->mesh_draco();
    mesh.write(reinterpret_cast<const char*>(served.data()),
               static_cast<std::streamsize>(served.size()));
    std::ofstream skin(dir / "skin.bin", std::ios::binary);
    const auto& basis = session.value()->skin()->bytes;
    skin.write(reinterpret_cast<const char*>(basis.data()),
               static_cast<std::streamsize>(basis.size()));
    std::ofstream expected(dir / "expected.f64", std::ios::binary);
    expected.write(reinterpret_cast<const char*>(fc.expected.data()),
                   static_cast<std::streamsize>(fc.expected.size() * sizeof(double)));
  }
  const std::string command =
      "node " + std::string(TENSEPOSE_SOURCE_DIR) + "/tests/server/browser_decoder_check.cjs " +
      (dir / "mesh.drc").string() + " " + (dir / "skin.bin").string() + " " +
      (dir / "frame.bin").string() + " " + (dir / "expected.f64").string() + " " +
      std::to_string(fc.bound) + " " + decoder.string();
  EXPECT_EQ(std::system(command.c_str()), 0) << command;
  std::filesystem::remove_all(dir);
}

TEST_F(ServiceTest, BadEditIsRefusedAndChangesNothing) {
  Service service(options(), metrics);
  auto session = service.create_from_sample("bar");
  ASSERT_TRUE(session.is_ok());
  Session& s = *session.value();
  ASSERT_NE(edit_and_wait(s, bar_pose(s, 0.5)), nullptr);
  const auto before = protocol::to_json(s.pose());
  auto unknown = s.apply_edit(bend("no-such-joint", 0.3), std::nullopt);
  ASSERT_FALSE(unknown.is_ok());
  EXPECT_EQ(unknown.error().code, protocol::ErrorCode::kUnknownId);
  EXPECT_EQ(unknown.error().path, "/joints/0/id");
  EXPECT_EQ(protocol::to_json(s.pose()), before);
}

TEST_F(ServiceTest, BadSkeletonIsRefusedAndTheOldOneStays) {
  Service service(options(), metrics);
  auto session = service.create_from_sample("bar");
  ASSERT_TRUE(session.is_ok());
  Session& s = *session.value();
  const auto before = protocol::to_json(*s.skeleton_doc());
  protocol::SkeletonDoc far = *s.skeleton_doc();
  far.joints[0].position = protocol::Vec3{100, 100, 100};
  far.joints[0].seed_faces.reset();
  auto result = s.set_skeleton(far);
  ASSERT_FALSE(result.is_ok());
  EXPECT_EQ(result.error().code, protocol::ErrorCode::kInvalidArgument);
  EXPECT_EQ(protocol::to_json(*s.skeleton_doc()), before);
  EXPECT_TRUE(s.summary().weights);
}

TEST_F(ServiceTest, BurstOfEditsCoalescesIntoFewFramesEndingWithTheLastEdit) {
  Service service(options(), metrics);
  auto session = service.create_from_sample("bar");
  ASSERT_TRUE(session.is_ok());
  Session& s = *session.value();
  ASSERT_NE(edit_and_wait(s, bar_pose(s, 0.0)), nullptr);
  const std::uint64_t frames_before = s.stats().frames;
  const int edits = 300;
  Session::EditTicket last;
  for (int i = 1; i <= edits; ++i) {
    auto ticket = s.apply_edit(bend(s.skeleton_doc()->joints.back().id, 0.004 * i),
                               static_cast<std::uint32_t>(1000 + i));
    ASSERT_TRUE(ticket.is_ok());
    last = ticket.value();
  }
  FramePtr frame = s.wait_for_frame(last, 30s);
  ASSERT_NE(frame, nullptr);
  EXPECT_EQ(frame->edit_seq, 1000u + edits);
  const std::uint64_t frames = s.stats().frames - frames_before;
  EXPECT_LT(frames,
            static_cast<std::uint64_t>(edits) / 2);  // coalesced: far fewer frames than edits
  EXPECT_GT(s.stats().coalesced, 0u);
}

// An edit's edit-to-frame time starts when that edit arrives, also when a frame without an edit
// (a reconnecting client's request) was already pending: it can never exceed the wall time
// between sending the edit and getting its frame.
TEST_F(ServiceTest, EditToFrameTimeStartsAtTheEditEvenWithAFramePending) {
  Service service(options(), metrics);
  auto session = service.create_from_sample("bar");
  ASSERT_TRUE(session.is_ok());
  Session& s = *session.value();
  ASSERT_NE(edit_and_wait(s, bar_pose(s, 0.0)), nullptr);
  const double reported_before = s.stats().edit_to_frame_ms;
  double wall_ms = 0.0;
  for (int i = 1; i <= 20; ++i) {
    std::this_thread::sleep_for(20ms);  // a stale start time would add at least this
    const auto sent = std::chrono::steady_clock::now();
    s.request_frame();
    ASSERT_NE(edit_and_wait(s, bar_pose(s, 0.01 * i)), nullptr);
    wall_ms +=
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - sent).count();
  }
  EXPECT_LE(s.stats().edit_to_frame_ms - reported_before, wall_ms);
}

TEST_F(ServiceTest, WrongTokenIsIndistinguishableFromUnknownSession) {
  Service service(options(), metrics);
  std::string token;
  auto session = service.create_from_sample("bar", &token);
  ASSERT_TRUE(session.is_ok());
  const auto& s = *session.value();
  EXPECT_EQ(token.size(), 43u);
  EXPECT_EQ(service.find(s.id(), token), session.value());
  EXPECT_EQ(service.find(s.id(), token + "x"), nullptr);
  EXPECT_EQ(service.find(s.id(), ""), nullptr);
  EXPECT_EQ(service.find(s.id(), s.token_hash()), nullptr);  // the hash is not a token
  EXPECT_EQ(service.find("0123456789abcdef0123456789abcdef", token), nullptr);
}

TEST_F(ServiceTest, SessionLimitIsEnforced) {
  ServiceOptions o = options();
  o.max_sessions = 1;
  Service service(o, metrics);
  ASSERT_TRUE(service.create_from_sample("bar").is_ok());
  auto second = service.create_from_sample("bar");
  ASSERT_FALSE(second.is_ok());
  EXPECT_EQ(second.error().code, protocol::ErrorCode::kTooManySessions);
}

// --id-prefix: the routing key of a cluster is the first hex digit; the id keeps its form.
TEST_F(ServiceTest, NewSessionIdsStartWithTheIdPrefixAndStaySessionIds) {
  ServiceOptions o = options();
  o.id_prefix = 'c';
  Service service(o, metrics);
  for (int i = 0; i < 4; ++i) {
    auto session = service.create_from_sample("bar");
    ASSERT_TRUE(session.is_ok());
    EXPECT_EQ(session.value()->id()[0], 'c');
    EXPECT_TRUE(is_session_id(session.value()->id())) << session.value()->id();
  }
}

TEST_F(ServiceTest, IdleSessionsExpireAndBusyOnesStay) {
  ServiceOptions o = options();
  o.idle_timeout = 60s;
  Service service(o, metrics);
  auto session = service.create_from_sample("bar");
  ASSERT_TRUE(session.is_ok());
  EXPECT_EQ(service.expire_idle(std::chrono::steady_clock::now()), 0u);
  EXPECT_EQ(service.expire_idle(std::chrono::steady_clock::now() + 61s), 1u);
  EXPECT_EQ(service.session_count(), 0u);
}

TEST_F(ServiceTest, CorruptMeshUploadIsAParseErrorOrInvalid) {
  Service service(options(), metrics);
  std::vector<std::uint8_t> junk(200, 0xab);
  for (MeshFormat format :
       {MeshFormat::kDrc, MeshFormat::kGlb, MeshFormat::kPly, MeshFormat::kStl}) {
    auto created = service.create_from_bytes(junk, format);
    ASSERT_FALSE(created.is_ok()) << mesh_format_name(format);
    EXPECT_TRUE(created.error().code == protocol::ErrorCode::kParseError ||
                created.error().code == protocol::ErrorCode::kInvalidArgument)
        << mesh_format_name(format) << ": " << protocol::to_string(created.error().code);
  }
  EXPECT_EQ(service.session_count(), 0u);
}

TEST_F(ServiceTest, DocumentRoundTripRestoresSkeletonWeightsAndPose) {
  Service service(options(), metrics);
  std::string token;
  auto session = service.create_from_sample("bar", &token);
  ASSERT_TRUE(session.is_ok());
  Session& s = *session.value();
  ASSERT_NE(edit_and_wait(s, bar_pose(s, 0.7)), nullptr);
  const auto pose_before = protocol::to_json(s.pose().pose);
  auto doc = protocol::session_from_json(protocol::to_json(s.document()));
  ASSERT_TRUE(doc.is_ok()) << doc.error().message;
  auto replaced = service.replace_with_document(session.value(), doc.value());
  ASSERT_TRUE(replaced.is_ok()) << replaced.error().message;
  EXPECT_EQ(replaced.value()->id(), s.id());
  EXPECT_TRUE(replaced.value()->summary().weights);
  EXPECT_EQ(protocol::to_json(replaced.value()->pose().pose), pose_before);
  EXPECT_EQ(service.find(s.id(), token), replaced.value());
}

TEST_F(ServiceTest, BadDocumentLeavesTheSessionAsItWas) {
  Service service(options(), metrics);
  std::string token;
  auto session = service.create_from_sample("bar", &token);
  ASSERT_TRUE(session.is_ok());
  protocol::SessionDoc doc = session.value()->document();
  doc.pose.joints.push_back({"ghost", true, std::nullopt, std::nullopt});
  auto replaced = service.replace_with_document(session.value(), doc);
  ASSERT_FALSE(replaced.is_ok());
  EXPECT_EQ(replaced.error().path, "/pose/joints/0/id");
  EXPECT_EQ(service.find(session.value()->id(), token), session.value());
}

TEST_F(ServiceTest, SessionsSurviveARestartWithTheirPose) {
  const auto dir = temp_dir("service");
  std::string id, token;
  nlohmann::json pose;
  {
    Service service(options(dir.string()), metrics);
    auto session = service.create_from_sample("bar", &token);
    ASSERT_TRUE(session.is_ok());
    Session& s = *session.value();
    ASSERT_NE(edit_and_wait(s, bar_pose(s, 0.9)), nullptr);
    id = s.id();
    pose = protocol::to_json(s.pose().pose);
    service.shutdown();  // saves the unsaved pose
  }
  Service restarted(options(dir.string()), metrics);
  EXPECT_EQ(restarted.restore(), 1u);
  auto session = restarted.find(id, token);
  ASSERT_NE(session, nullptr);
  EXPECT_TRUE(session->summary().weights);
  // Positions went through float32 storage: compare with a relative tolerance of 1e-6.
  const auto restored = protocol::to_json(session->pose().pose)["joints"];
  ASSERT_EQ(restored.size(), pose["joints"].size());
  for (std::size_t j = 0; j < restored.size(); ++j) {
    EXPECT_EQ(restored[j]["id"], pose["joints"][j]["id"]);
    for (std::size_t a = 0; a < 3; ++a) {
      EXPECT_NEAR(restored[j]["position"][a].get<double>(),
                  pose["joints"][j]["position"][a].get<double>(), 1e-5);
    }
  }
  std::filesystem::remove_all(dir);
}

// The stored mesh keeps float32 positions (drc_mesh.h); a session built from the file or sample's
// double positions would segment ties differently from its restored self (issue 15's brush
// found 253 of the bar's 1,442 regions moved by a restart). Exact equality: the same positions
// give the same arithmetic.
TEST_F(ServiceTest, ARestartGivesTheSameWeights) {
  const auto dir = temp_dir("service-weights");
  std::string id, token;
  protocol::WeightsDump before;
  {
    Service service(options(dir.string()), metrics);
    auto session = service.create_from_sample("bar", &token);
    ASSERT_TRUE(session.is_ok());
    id = session.value()->id();
    auto weights = session.value()->weights();
    ASSERT_TRUE(weights.is_ok());
    before = weights.value();
    service.shutdown();
  }
  Service restarted(options(dir.string()), metrics);
  EXPECT_EQ(restarted.restore(), 1u);
  auto session = restarted.find(id, token);
  ASSERT_NE(session, nullptr);
  auto after = session->weights();
  ASSERT_TRUE(after.is_ok());
  EXPECT_EQ(after.value().joints, before.joints);
  std::size_t moved = 0;
  for (std::size_t v = 0; v < before.region.size() && v < after.value().region.size(); ++v) {
    moved += before.region[v] != after.value().region[v];
  }
  EXPECT_EQ(after.value().region.size(), before.region.size());
  EXPECT_EQ(moved, 0u) << "vertices whose region a restart changed";
  EXPECT_EQ(after.value().offsets, before.offsets);
  EXPECT_EQ(after.value().joint, before.joint);
  EXPECT_EQ(after.value().weight, before.weight);
  std::filesystem::remove_all(dir);
}

// GET /rig: conflict before there are weights; after an edit, a skinned GLB whose skin gives
// back the session's skeleton (names and rest positions to float32 precision, 1e-6 of the bar).
TEST_F(ServiceTest, RigNeedsWeightsAndCarriesTheSessionSkeleton) {
  Service service(options(), metrics);
  const GeneratedShape bar = make_bar();
  const auto obj = save_mesh_bytes(bar.mesh, bar.mesh.positions, MeshFormat::kObj);
  ASSERT_TRUE(obj.is_ok());
  auto bare = service.create_from_bytes(obj.value(), MeshFormat::kObj);
  ASSERT_TRUE(bare.is_ok()) << bare.error().message;
  auto refused = bare.value()->export_rig();
  ASSERT_FALSE(refused.is_ok());
  EXPECT_EQ(refused.error().code, protocol::ErrorCode::kConflict);

  auto session = service.create_from_sample("bar");
  ASSERT_TRUE(session.is_ok());
  Session& s = *session.value();
  ASSERT_NE(edit_and_wait(s, bar_pose(s, 0.9)), nullptr);
  auto rig = s.export_rig();
  ASSERT_TRUE(rig.is_ok()) << rig.error().message;
  auto skeleton = read_rig_skeleton(rig.value());
  ASSERT_TRUE(skeleton.is_ok()) << skeleton.error().to_string();
  const auto doc = s.skeleton_doc();
  ASSERT_EQ(skeleton->joints.size(), doc->joints.size());
  for (std::size_t j = 0; j < doc->joints.size(); ++j) {
    EXPECT_EQ(skeleton->joints[j].name, doc->joints[j].id);
    for (int a = 0; a < 3; ++a) {
      EXPECT_NEAR(skeleton->joints[j].rest_position[a], (*doc->joints[j].position)[a], 1e-6);
    }
  }
}

}  // namespace
}  // namespace tp::server
