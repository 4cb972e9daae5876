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

double percentile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(p * static_cast<double>(v.size())))];
}

// 30 edits per second for `edits` edits, each waited for; returns the edit-to-frame times (ms)
// of the edits that got their frame within a second.
std::vector<double> edit_at_30_per_second(Session& s, int edits) {
  std::vector<double> ms;
  for (int i = 0; i < edits; ++i) {
    const auto start = Clock::now();
    auto ticket = s.apply_edit(bar_pose(s, 0.02 * (i % 50)), std::nullopt);
    EXPECT_TRUE(ticket.is_ok());
    if (ticket && s.wait_for_frame(ticket.value(), 1s)) {
      ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - start).count());
    }
    std::this_thread::sleep_until(start + 33ms);
  }
  return ms;
}

TEST(FrameScheduling, TwoFloodingSessionsDoNotStarveAThirdEditingAt30PerSecond) {
  Metrics metrics;
  Service service(options(2), metrics);  // the default: two workers
  auto t = service.create_from_sample("bar");
  auto f1 = service.create_from_sample("bar");
  auto f2 = service.create_from_sample("bar");
  ASSERT_TRUE(t && f1 && f2);
  const int edits = 60;
  const std::vector<double> alone = edit_at_30_per_second(*t.value(), edits);
  ASSERT_EQ(alone.size(), static_cast<std::size_t>(edits));

  // Each flooder sends an edit every 0.2 ms, faster than frames can follow, so both are always
  // waiting for a worker: without turns they would hold both workers for as long as they flood.
  std::atomic<bool> flooding{true};
  std::atomic<std::uint64_t> flood_edits{0};
  std::vector<std::thread> flooders;
  for (auto* f : {&f1.value(), &f2.value()}) {
    flooders.emplace_back([&, session = *f] {
      for (int i = 0; flooding.load(); ++i) {
        if (session->apply_edit(bar_pose(*session, 0.01 * (i % 100)), std::nullopt)) ++flood_edits;
        std::this_thread::sleep_for(200us);
      }
    });
  }
  std::this_thread::sleep_for(100ms);
  const std::uint64_t flood_frames_before = f1.value()->stats().frames + f2.value()->stats().frames;
  const std::vector<double> flooded = edit_at_30_per_second(*t.value(), edits);
  const std::uint64_t flood_frames =
      f1.value()->stats().frames + f2.value()->stats().frames - flood_frames_before;
  flooding = false;
  for (auto& th : flooders) th.join();

  // Its frame rate: every one of its edits got its frame.
  EXPECT_EQ(flooded.size(), static_cast<std::size_t>(edits));
  // The flooders kept computing frames meanwhile (they were really competing).
  EXPECT_GT(flood_frames, static_cast<std::uint64_t>(edits));
  ASSERT_FALSE(flooded.empty());
  const double p99_alone = percentile(alone, 0.99), p99_flooded = percentile(flooded, 0.99);
  std::printf("p99 alone %.2f ms, with two flooders %.2f ms (%llu flooder frames, %llu edits)\n",
              p99_alone, p99_flooded, static_cast<unsigned long long>(flood_frames),
              static_cast<unsigned long long>(flood_edits.load()));
  // With turns its edit waits for at most the frame a worker is computing: 2x alone. The 5 ms
  // on top absorb the scheduling noise of a shared 2-core machine (the flood threads, and other
  // processes, compete for the same cores); starvation would be a 1 s timeout per edit.
  EXPECT_LE(p99_flooded, 2.0 * p99_alone + 5.0);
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
