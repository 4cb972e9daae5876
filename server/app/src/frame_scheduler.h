// FrameScheduler: turns a session's edits into frames (protocol/README.md section 5).
//
// Edits only count themselves and mark the session dirty; one frame job at a time (worker
// pool) solves the newest target pose (PosingModel::solve_into), encodes it and hands it to the
// listeners, so a burst of edits coalesces into few frames and the I/O threads never compute.
// A job computes one frame per turn and requeues itself behind the other sessions (round robin
// over the pool's FIFO). `mutex_` guards the bookkeeping only and is never held while
// computing or sending; it is taken after the model's locks, never before.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>

#include "listener_set.h"
#include "metrics.h"
#include "posing_model.h"
#include "tensepose/protocol/frame_codec.h"
#include "worker_pool.h"

namespace tp::server {

// Totals for the WebSocket "stats" message.
struct SessionStats {
  std::uint64_t frames = 0, edits = 0, coalesced = 0;
  double solve_ms = 0, blend_ms = 0, encode_ms = 0, edit_to_frame_ms = 0;  // sums over frames
};

class FrameScheduler : public std::enable_shared_from_this<FrameScheduler> {
 public:
  FrameScheduler(std::shared_ptr<PosingModel> model, std::shared_ptr<ListenerSet> listeners,
                 protocol::FrameEncoder encoder, const Positions& rest, WorkerPool& workers,
                 Metrics& metrics);

  // An edit's position in the session's order, for wait_for_frame.
  struct EditTicket {
    std::uint32_t edit_seq = 0;
    std::uint64_t edit_counter = 0;
  };
  // Counts an edit merged into the model and schedules a frame. seq: the client's
  // (WebSocket) or none (HTTP: previous + 1).
  EditTicket note_edit(std::optional<std::uint32_t> seq);
  // Schedules a frame of the current state (no edit).
  void request_frame();
  // The first frame that reflects the edit, or nullptr after `timeout`.
  FramePtr wait_for_frame(const EditTicket& ticket, std::chrono::milliseconds timeout) const;
  FramePtr latest_frame() const;
  // Positions of the latest frame (exports read them without a lock).
  std::shared_ptr<const Positions> latest_positions() const;

  struct Counters {
    std::uint32_t frame = 0;  // number of the latest frame
    std::uint32_t edit_seq = 0;
  };
  Counters counters() const;
  SessionStats stats() const;

 private:
  void schedule_locked();  // mutex_ held
  void run_frame_job();

  const std::shared_ptr<PosingModel> model_;
  const std::shared_ptr<ListenerSet> listeners_;
  WorkerPool& workers_;
  Metrics& metrics_;

  // Owned by the running frame job (one per session at a time): no lock.
  protocol::FrameEncoder encoder_;
  std::shared_ptr<Positions> scratch_;  // the frame being computed

  mutable std::mutex mutex_;
  mutable std::condition_variable frame_ready_;
  std::uint32_t edit_seq_ = 0;
  std::uint64_t edit_counter_ = 0;
  std::uint32_t frame_number_ = 0;
  bool dirty_ = false;
  bool scheduled_ = false;
  std::uint64_t pending_edits_ = 0;
  std::chrono::steady_clock::time_point pending_since_{};
  FramePtr latest_;
  std::shared_ptr<Positions> latest_positions_;
  SessionStats stats_;
};

}  // namespace tp::server
