// The background threads yield to request threads (thread_priority.h): frame workers and the
// heavy-work gate's threads run at their nice value, the threads they start inherit it, and the
// thread that hands heavy work over (an HTTP thread) keeps its own priority.
#include <gtest/gtest.h>

#include <algorithm>
#include <future>
#include <stdexcept>
#include <thread>

#include "thread_priority.h"
#include "work_gate.h"
#include "worker_pool.h"

namespace tp::server {
namespace {

using namespace std::chrono_literals;

// A nice value above the test process's own (so the change is visible), at most 19.
int background_nice() { return std::min(19, this_thread_nice() + 5); }

TEST(ThreadPriority, FrameWorkersRunAtTheirNiceValue) {
  const int caller = this_thread_nice();
  if (caller >= 19) GTEST_SKIP() << "the test process already runs at nice 19";
  const int nice = background_nice();
  WorkerPool pool(1, nice);
  std::promise<int> seen;
  pool.submit([&seen] { seen.set_value(this_thread_nice()); });
  auto result = seen.get_future();
  ASSERT_EQ(result.wait_for(10s), std::future_status::ready);
  EXPECT_EQ(result.get(), nice);
  EXPECT_EQ(this_thread_nice(), caller);
}

TEST(ThreadPriority, HeavyWorkRunsNicedWithItsThreadsWhileTheRequestThreadKeepsItsPriority) {
  const int caller = this_thread_nice();
  if (caller >= 19) GTEST_SKIP() << "the test process already runs at nice 19";
  const int nice = background_nice();
  WorkGate gate(1, 0, nice);
  int work_nice = -1, chunk_nice = -1;
  std::thread::id work_thread;
  ASSERT_TRUE(gate.run([&] {
    work_nice = this_thread_nice();
    work_thread = std::this_thread::get_id();
    // The weights computation's chunk threads are started from the heavy-work thread.
    std::thread chunk([&chunk_nice] { chunk_nice = this_thread_nice(); });
    chunk.join();
  }));
  EXPECT_EQ(work_nice, nice);
  EXPECT_EQ(chunk_nice, nice);
  EXPECT_NE(work_thread, std::this_thread::get_id());
  EXPECT_EQ(this_thread_nice(), caller);
  EXPECT_EQ(gate.running(), 0u);
}

TEST(ThreadPriority, HeavyWorkThatThrowsFailsItsRequestAndFreesTheSlot) {
  WorkGate gate(1, 0, background_nice());
  EXPECT_THROW(gate.run([] { throw std::runtime_error("bad mesh"); }), std::runtime_error);
  EXPECT_EQ(gate.running(), 0u);
  bool ran = false;
  EXPECT_TRUE(gate.run([&ran] { ran = true; }));
  EXPECT_TRUE(ran);
}

}  // namespace
}  // namespace tp::server
