// FrameScheduler: edit coalescing and the frame job (frame_scheduler.h).
#include "frame_scheduler.h"

#include <utility>

#include "log.h"

namespace tp::server {
namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

std::span<const double> flat(const Positions& p) {
  return {p.data(), static_cast<std::size_t>(p.size())};
}

}  // namespace

FrameScheduler::FrameScheduler(std::shared_ptr<PosingModel> model,
                               std::shared_ptr<ListenerSet> listeners,
                               protocol::FrameEncoder encoder, const Positions& rest,
                               WorkerPool& workers, Metrics& metrics)
    : model_(std::move(model)),
      listeners_(std::move(listeners)),
      workers_(workers),
      metrics_(metrics),
      encoder_(std::move(encoder)),
      scratch_(std::make_shared<Positions>(rest)),
      latest_positions_(std::make_shared<Positions>(rest)) {}

FrameScheduler::EditTicket FrameScheduler::note_edit(std::optional<std::uint32_t> seq) {
  std::lock_guard lock(mutex_);
  edit_seq_ = seq ? *seq : edit_seq_ + 1;
  ++edit_counter_;
  // Edit-to-frame counts from the oldest edit the next frame will serve (a frame requested
  // without an edit may already be pending: dirty_ alone does not say an edit started it).
  if (pending_edits_ == 0) pending_since_ = Clock::now();
  dirty_ = true;
  ++pending_edits_;
  ++stats_.edits;
  metrics_.add(Metrics::Counter::kEdits);
  schedule_locked();
  return EditTicket{edit_seq_, edit_counter_};
}

void FrameScheduler::request_frame() {
  std::lock_guard lock(mutex_);
  dirty_ = true;
  schedule_locked();
}

FramePtr FrameScheduler::wait_for_frame(const EditTicket& ticket,
                                        std::chrono::milliseconds timeout) const {
  std::unique_lock lock(mutex_);
  frame_ready_.wait_for(lock, timeout,
                        [&] { return latest_ && latest_->edit_counter >= ticket.edit_counter; });
  return latest_ && latest_->edit_counter >= ticket.edit_counter ? latest_ : nullptr;
}

FramePtr FrameScheduler::latest_frame() const {
  std::lock_guard lock(mutex_);
  return latest_;
}

std::shared_ptr<const Positions> FrameScheduler::latest_positions() const {
  std::lock_guard lock(mutex_);
  return latest_positions_;
}

FrameScheduler::Counters FrameScheduler::counters() const {
  std::lock_guard lock(mutex_);
  return {frame_number_, edit_seq_};
}

SessionStats FrameScheduler::stats() const {
  std::lock_guard lock(mutex_);
  return stats_;
}

void FrameScheduler::schedule_locked() {
  if (scheduled_) return;
  scheduled_ = true;
  workers_.submit([self = shared_from_this()] { self->run_frame_job(); });
}

// One frame per turn: the job computes a single frame and, if edits arrived meanwhile, queues
// itself again at the back of the pool, behind every other session waiting (round robin; a
// session is queued at most once, so it never holds more than one worker). Encoding and fan-out
// touch only what the job owns (scratch_, encoder_) or what is published under mutex_. The
// bookkeeping is read before the model's target: an edit merges its pose before it counts
// itself, so the frame reflects at least the edits it claims.
void FrameScheduler::run_frame_job() {
  auto frame = std::make_shared<Frame>();
  std::uint64_t edits = 0;
  Clock::time_point since{};
  {
    std::lock_guard lock(mutex_);
    if (!dirty_) {
      scheduled_ = false;
      return;
    }
    dirty_ = false;
    frame->edit_seq = edit_seq_;
    frame->edit_counter = edit_counter_;
    edits = std::exchange(pending_edits_, 0);
    since = pending_since_;
  }
  const FrameSolve solved = model_->solve_into(*scratch_);
  auto start = Clock::now();
  {
    std::lock_guard lock(mutex_);
    frame->number = ++frame_number_;
  }
  std::vector<protocol::FrameJoint> joints;
  joints.reserve(solved.joints.size());
  for (const auto& joint : solved.joints) {
    joints.push_back({joint.position, joint.rotation, joint.fixed});
  }
  frame->bytes = encoder_.encode(frame->number, frame->edit_seq, flat(*scratch_), joints,
                                 solved.skin ? &solved.skin->basis : nullptr);
  frame->joints = solved.joints;
  const double encode_ms = ms_since(start);
  bool again = false;
  {
    std::lock_guard lock(mutex_);
    latest_ = frame;
    // Publish the positions; reuse the previous buffer unless an export still reads it.
    std::shared_ptr<Positions> previous = std::exchange(latest_positions_, std::move(scratch_));
    scratch_ = previous.use_count() == 1 ? std::move(previous) : std::make_shared<Positions>();
    ++stats_.frames;
    if (edits > 1) stats_.coalesced += edits - 1;
    stats_.solve_ms += solved.solve_ms;
    stats_.blend_ms += solved.blend_ms;
    stats_.encode_ms += encode_ms;
    if (edits > 0) stats_.edit_to_frame_ms += ms_since(since);
    again = dirty_;
    if (!again) scheduled_ = false;
  }
  frame_ready_.notify_all();
  metrics_.add(Metrics::Counter::kFrames);
  metrics_.add(Metrics::Counter::kFrameBytes, frame->bytes.size());
  if (edits > 1) metrics_.add(Metrics::Counter::kEditsCoalesced, edits - 1);
  metrics_.observe(Metrics::Histogram::kSolve, solved.solve_ms / 1000.0);
  metrics_.observe(Metrics::Histogram::kBlend, solved.blend_ms / 1000.0);
  metrics_.observe(Metrics::Histogram::kEncode, encode_ms / 1000.0);
  if (edits > 0) metrics_.observe(Metrics::Histogram::kEditToFrame, ms_since(since) / 1000.0);
  if (solved.error) {
    log_event("error", "pose_refused", {{"message", solved.error->message}});
    listeners_->send_text(std::make_shared<const std::string>(
        protocol::error_message(*solved.error, frame->edit_seq).dump()));
  }
  listeners_->send_frame(frame);
  if (again) workers_.submit([self = shared_from_this()] { self->run_frame_job(); });
}

}  // namespace tp::server
