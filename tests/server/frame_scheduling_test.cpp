// Frame scheduling across sessions (session.h, worker_pool.h): sessions that flood edits take
// turns with the others instead of holding the workers, and a long export of one session's mesh
// does not hold up any other session's frames.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <thread>
#include <vector>

#include "service.h"
#include "tensepose/core/shapes.h"
#include "tensepose/protocol/mesh_codec.h"

namespace tp::server {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

ServiceOptions options(int workers) {
  ServiceOptions o;
  o.workers = workers;
  return o;
}

// The bar sample's last joint turned by `angle`, its first fixed at rest.
protocol::PoseDoc bar_pose(const Session& session, double angle) {
  auto skeleton = session.skeleton_doc();
  protocol::PoseDoc doc;
  doc.joints.push_back({skeleton->joints.back().id, true, std::nullopt,
                        protocol::Quat{0, 0, std::sin(angle / 2), std::cos(angle / 2)}});
  doc.joints.push_back({skeleton->joints.front().id, true, std::nullopt, std::nullopt});
  return doc;
}

// The frames other sessions completed while one edit of `s` waited for its frame, for each of
// `edits` edits sent at 30 per second; an edit whose frame never came (within the hang guard)
// leaves no entry. `others` counts the competing sessions' frames.
template <class CountOthers>
std::vector<std::uint64_t> frames_of_others_per_edit(Session& s, int edits, CountOthers others) {
  std::vector<std::uint64_t> counts;
  for (int i = 0; i < edits; ++i) {
    const auto start = Clock::now();
    const std::uint64_t before = others();
    auto ticket = s.apply_edit(bar_pose(s, 0.02 * (i % 50)), std::nullopt);
    EXPECT_TRUE(ticket.is_ok());
    // A hang guard, not a timing bound: a starved session would wait for as long as the flood.
    if (ticket && s.wait_for_frame(ticket.value(), 30s)) counts.push_back(others() - before);
    std::this_thread::sleep_until(start + 33ms);
  }
  return counts;
}

TEST(FrameScheduling, TwoFloodingSessionsDoNotStarveAThirdEditingAt30PerSecond) {
  Metrics metrics;
  Service service(options(2), metrics);  // the default: two workers
  auto t = service.create_from_sample("bar");
  auto f1 = service.create_from_sample("bar");
  auto f2 = service.create_from_sample("bar");
  ASSERT_TRUE(t && f1 && f2);
  const int edits = 60;

  // Each flooder sends an edit every 0.2 ms, faster than frames can follow, so both are always
  // waiting for a worker: without turns they would hold both workers for as long as they flood.
  std::atomic<bool> flooding{true};
  std::vector<std::thread> flooders;
  for (auto* f : {&f1.value(), &f2.value()}) {
    flooders.emplace_back([&, session = *f] {
      for (int i = 0; flooding.load(); ++i) {
        (void)session->apply_edit(bar_pose(*session, 0.01 * (i % 100)), std::nullopt);
        std::this_thread::sleep_for(200us);
      }
    });
  }
  std::this_thread::sleep_for(100ms);
  const auto flood_frames = [&] { return f1.value()->stats().frames + f2.value()->stats().frames; };
  const std::uint64_t total_before = flood_frames();
  std::vector<std::uint64_t> waits = frames_of_others_per_edit(*t.value(), edits, flood_frames);
  const std::uint64_t total = flood_frames() - total_before;
  flooding = false;
  for (auto& th : flooders) th.join();

  // Every one of its edits got its frame while the flood went on.
  ASSERT_EQ(waits.size(), static_cast<std::size_t>(edits));
  // The flooders kept computing frames meanwhile (they were really competing).
  EXPECT_GT(total, static_cast<std::uint64_t>(edits));
  std::sort(waits.begin(), waits.end());
  const std::uint64_t median = waits[waits.size() / 2], worst = waits.back();
  std::printf("flooder frames during one edit's wait: median %llu, max %llu (%llu in all)\n",
              static_cast<unsigned long long>(median), static_cast<unsigned long long>(worst),
              static_cast<unsigned long long>(total));
  // Counted in frames, not milliseconds, so a slow build or a busy machine does not change it.
  // With turns (FIFO, one queued job per session) an edit waits behind at most the two flooder
  // frames already queued or running, while the other worker may finish one more during its own
  // frame: 3. One more absorbs a flooder frame that completes between the count and the edit.
  // Without turns the flooders would loop on both workers and the edit would wait out the flood.
  EXPECT_LE(median, 4u);
}

TEST(FrameScheduling, ExportOfALargeMeshDoesNotHoldUpOtherSessionsFrames) {
  Metrics metrics;
  Service service(options(1), metrics);  // one worker: any frame job that waits blocks all
  GeneratedShape big = make_bar({.rings = 500, .sides = 400});  // 200k vertices
  const auto& m = big.mesh;
  auto drc = protocol::encode_draco_mesh(
      {m.positions.data(), static_cast<std::size_t>(m.positions.size())},
      {m.faces.data(), static_cast<std::size_t>(m.faces.size())}, nullptr);
  auto large = service.create_from_bytes(drc, MeshFormat::kDrc);
  auto small = service.create_from_sample("bar");
  ASSERT_TRUE(large && small);
  // While the export runs: a frame of the large session is requested (its job runs first), then
  // an edit of the small one. Its frame must not wait for the export to finish. A few attempts:
  // one is enough to show the frame does not depend on the export; an export that held a lock the
  // frame job needs could never let the small frame through first.
  bool frame_during_export = false;
  for (int attempt = 0; attempt < 5 && !frame_during_export; ++attempt) {
    std::atomic<bool> exporting{true};
    std::thread exporter([&] {
      auto bytes = large.value()->export_mesh(MeshFormat::kObj);
      EXPECT_TRUE(bytes.is_ok());
      exporting = false;
    });
    std::this_thread::sleep_for(20ms);  // the export is under way (it takes far longer)
    large.value()->request_frame();
    auto ticket =
        small.value()->apply_edit(bar_pose(*small.value(), 0.5 + 0.1 * attempt), std::nullopt);
    ASSERT_TRUE(ticket.is_ok());
    FramePtr frame = small.value()->wait_for_frame(ticket.value(), 30s);
    ASSERT_NE(frame, nullptr);
    frame_during_export = exporting.load();
    exporter.join();
  }
  EXPECT_TRUE(frame_during_export);
}

}  // namespace
}  // namespace tp::server
