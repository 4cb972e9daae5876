// Session: one mesh being posed (protocol/README.md section 1). Rest mesh + topology + quantization
// grid (immutable), the tp::Deformer, the target pose, and the frames computed from it.
//
// Concurrency: edits (HTTP or WebSocket threads) only validate and merge into the target pose
// under `pose_mutex_` and schedule a frame job; the job (worker pool) solves and blends the
// newest target under `state_mutex_`, then encodes and fans out with no lock held, so a burst of
// edits coalesces into few frames and the I/O threads never compute. A job computes one frame
// per turn and requeues itself behind the other sessions (round robin over the pool's FIFO).
// The I/O thread (welcome) and exports take only `pose_mutex_`, which is never held while
// computing. Lock order: state_mutex_ before pose_mutex_.
// Every mutating call validates everything first and changes nothing on error.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "metrics.h"
#include "pose_history.h"
#include "tensepose/core/deformer.h"
#include "tensepose/core/mesh_io.h"
#include "tensepose/protocol/error.h"
#include "tensepose/protocol/frame_codec.h"
#include "tensepose/protocol/messages.h"
#include "tensepose/protocol/session_doc.h"
#include "tensepose/protocol/skeleton_doc.h"
#include "worker_pool.h"

namespace tp::server {

template <typename T>
using Expected = protocol::Parsed<T>;
using MaybeError = std::optional<protocol::Error>;

// One computed frame, shared by every connection that sends it.
struct Frame {
  std::uint32_t number = 0;
  std::uint32_t edit_seq = 0;
  std::uint64_t edit_counter = 0;   // edits applied before this frame (server-internal order)
  std::vector<std::uint8_t> bytes;  // header + Draco payload
  std::string joints_message;       // the "joints" text message sent right before it
  std::vector<protocol::JointStateDoc> joints;
};
using FramePtr = std::shared_ptr<const Frame>;

// A WebSocket connection of the session. Called from worker and HTTP threads: implementations
// only hand the data to their own I/O context.
class SessionListener {
 public:
  virtual ~SessionListener() = default;
  virtual void on_frame(FramePtr frame) = 0;
  virtual void on_text(std::shared_ptr<const std::string> message) = 0;
  virtual void on_session_closed(const char* reason) = 0;
};

struct SessionLimits {
  std::size_t max_joints = 256;
  int quantization_bits = protocol::kDefaultQuantizationBits;
  int weight_threads = 1;
  int encode_speed = 5;
};

// Totals for the WebSocket "stats" message.
struct SessionStats {
  std::uint64_t frames = 0, edits = 0, coalesced = 0;
  double solve_ms = 0, blend_ms = 0, encode_ms = 0, edit_to_frame_ms = 0;  // sums over frames
};

class Session : public std::enable_shared_from_this<Session> {
 public:
  Session(std::string id, std::string token_hash, LoadedMesh mesh, SessionLimits limits,
          WorkerPool& workers, Metrics& metrics);
  ~Session();

  const std::string& id() const { return id_; }
  // SHA-256 of the bearer token (token_hash.h); the token itself is never kept.
  const std::string& token_hash() const { return token_hash_; }
  const Mesh& mesh() const { return *mesh_; }
  const protocol::QuantizationGrid& grid() const { return grid_; }
  const LoadReport& load_report() const { return report_; }

  nlohmann::json summary() const;
  protocol::WelcomeMessage welcome() const;
  // GET /mesh: Draco, sequential, on the session grid, with the frame order (computed at load).
  std::shared_ptr<const std::vector<std::uint8_t>> mesh_draco() const;

  Expected<nlohmann::json> pick(const protocol::Ray& ray) const;
  std::optional<protocol::SkeletonDoc> skeleton_doc() const;
  Expected<nlohmann::json> set_skeleton(const protocol::SkeletonDoc& doc);
  Expected<nlohmann::json> compute_weights(const protocol::WeightsRequest& request);
  Expected<nlohmann::json> weights_json(const std::optional<std::string>& joint) const;

  // A pose edit: validated, merged into the target pose, frame scheduled. seq: the client's
  // (WebSocket) or none (HTTP: previous + 1). Returns the edit's position for wait_for_frame.
  struct EditTicket {
    std::uint32_t edit_seq = 0;
    std::uint64_t edit_counter = 0;
  };
  Expected<EditTicket> apply_edit(const protocol::PoseDoc& doc, std::optional<std::uint32_t> seq);
  // The first frame that reflects the edit, or nullptr after `timeout`.
  FramePtr wait_for_frame(const EditTicket& ticket, std::chrono::milliseconds timeout) const;
  nlohmann::json pose_json() const;
  FramePtr latest_frame() const;

  Expected<std::vector<std::uint8_t>> export_mesh(MeshFormat format) const;
  // GET /rig: the skinned GLB of the latest frame's joint frames (tensepose/core/rig.h);
  // conflict without a skeleton or weights.
  Expected<std::vector<std::uint8_t>> export_rig() const;
  protocol::SessionDoc document() const;
  // Skeleton, weights and pose of a document (mesh excluded: it is this session's). Errors carry
  // paths into the document.
  MaybeError load_document_state(const protocol::SessionDoc& doc);

  // Schedules a frame of the current state (e.g. after construction).
  void request_frame();

  void add_listener(std::weak_ptr<SessionListener> listener);
  void remove_listener(const SessionListener* listener);
  std::size_t listener_count() const;
  void broadcast_text(const nlohmann::json& message);
  void close_listeners(const char* reason);
  // Abandons a running weights computation for good (the session was deleted): it answers
  // not_found and changes nothing.
  void cancel() { cancelled_ = true; }

  SessionStats stats() const;
  void touch();
  void touch_at(std::chrono::steady_clock::time_point at);  // a restored session's last activity
  std::chrono::steady_clock::time_point last_active() const;
  // Persistence: versions bump on every change of the pose / of anything else.
  std::uint64_t pose_version() const { return pose_version_.load(); }
  std::uint64_t structure_version() const { return structure_version_.load(); }
  const std::vector<std::uint8_t>& mesh_lossless() const { return mesh_lossless_; }

 private:
  void schedule_locked();  // pose_mutex_ held
  void run_frame_job();
  std::vector<protocol::JointStateDoc> joint_docs(const std::vector<JointState>& states) const;

  const std::string id_;
  const std::string token_hash_;
  const std::shared_ptr<const Mesh> mesh_;
  const std::shared_ptr<const MeshTopology> topology_;
  const LoadReport report_;
  const protocol::QuantizationGrid grid_;
  const SessionLimits limits_;
  const std::vector<std::uint8_t> mesh_lossless_;
  const std::shared_ptr<const std::vector<std::uint8_t>> mesh_draco_;
  WorkerPool& workers_;
  Metrics& metrics_;

  // The deformer and what describes it.
  mutable std::mutex state_mutex_;
  std::unique_ptr<Deformer> deformer_;
  std::optional<protocol::SkeletonDoc> skeleton_doc_;  // bound; source of alpha/beta/gamma
  std::uint64_t skeleton_generation_ = 0;
  std::atomic<bool> weights_running_{false};
  std::atomic<bool> cancelled_{false};

  // Owned by the running frame job (one per session at a time): no lock.
  protocol::FrameEncoder encoder_;
  std::shared_ptr<Positions> scratch_;  // the frame being computed

  // The target pose and frame bookkeeping: held briefly, never while computing.
  mutable std::mutex pose_mutex_;
  mutable std::condition_variable frame_ready_;
  std::shared_ptr<const Skeleton> skeleton_;
  bool has_weights_ = false;  // mirrors the deformer, for callers that must not wait for it
  Pose target_;
  std::vector<JointState> current_;  // solved states of the latest frame
  std::uint32_t edit_seq_ = 0;
  std::uint64_t edit_counter_ = 0;
  std::uint32_t frame_number_ = 0;
  bool dirty_ = false;
  bool scheduled_ = false;
  std::uint64_t pending_edits_ = 0;
  std::chrono::steady_clock::time_point pending_since_{};
  FramePtr latest_;
  std::shared_ptr<Positions> latest_positions_;  // of latest_ (exports read it)
  SessionStats stats_;
  PoseHistory history_;  // saved states for undo / redo / reset (leaf lock)

  mutable std::mutex listeners_mutex_;
  std::vector<std::weak_ptr<SessionListener>> listeners_;

  std::atomic<std::int64_t> last_active_ns_{0};
  std::atomic<std::uint64_t> pose_version_{0};
  std::atomic<std::uint64_t> structure_version_{0};
};

}  // namespace tp::server
