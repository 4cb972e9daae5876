// What the service tests share (service_test.cpp, service_restart_test.cpp): temporary data
// directories, service options, the bar sample's poses, what a client reads to decode frames,
// one edit waited for, and the fixture that holds the metrics.
#pragma once

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <random>
#include <string>

#include "service.h"
#include "tensepose/protocol/frame_codec.h"

namespace tp::server {

inline std::filesystem::path temp_dir(const std::string& name) {
  std::mt19937_64 rng(std::random_device{}());
  auto dir =
      std::filesystem::temp_directory_path() / ("tensepose-" + name + "-" + std::to_string(rng()));
  std::filesystem::create_directories(dir);
  return dir;
}

inline ServiceOptions options(const std::string& data_dir = "") {
  ServiceOptions o;
  o.data_dir = data_dir;
  o.workers = 2;
  return o;
}

inline protocol::PoseDoc bend(const std::string& joint, double angle) {
  protocol::PoseDoc doc;
  doc.joints.push_back(
      {joint, true, std::nullopt, protocol::Quat{0, 0, std::sin(angle / 2), std::cos(angle / 2)}});
  return doc;
}

// Fixes the bar's first joint at rest and turns its last one.
inline protocol::PoseDoc bar_pose(const Session& session, double angle) {
  auto skeleton = session.skeleton_doc();
  protocol::PoseDoc doc = bend(skeleton->joints.back().id, angle);
  doc.joints.push_back({skeleton->joints.front().id, true, std::nullopt, std::nullopt});
  return doc;
}

// What a client reads from GET /mesh to decode frames.
inline protocol::FrameBasis basis_of(const Session& session) {
  auto basis = protocol::read_frame_basis(*session.mesh_draco());
  EXPECT_TRUE(basis.is_ok());
  return basis ? std::move(basis.value()) : protocol::FrameBasis{};
}

// What a client reads from GET /skin (the session has weights).
inline protocol::SkinBasis skin_of(const Session& session) {
  auto skin = session.skin();
  EXPECT_NE(skin, nullptr);
  if (!skin) return {};
  auto read = protocol::read_skin_basis(skin->bytes);
  EXPECT_TRUE(read.is_ok());
  return read ? std::move(read.value()) : protocol::SkinBasis{};
}

inline FramePtr edit_and_wait(Session& session, const protocol::PoseDoc& doc) {
  auto ticket = session.apply_edit(doc, std::nullopt);
  EXPECT_TRUE(ticket.is_ok()) << (ticket ? "" : ticket.error().message);
  return ticket ? session.wait_for_frame(ticket.value(), std::chrono::seconds(30)) : nullptr;
}

class ServiceTest : public ::testing::Test {
 protected:
  Metrics metrics;
};

}  // namespace tp::server
