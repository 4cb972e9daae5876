// Session: one mesh being posed (protocol/README.md section 1). The immutable part (id, token
// hash, rest mesh, topology, quantization grid, the served and saved encodings of the mesh)
// and the three parts that change, each with its own file:
//   PosingModel     (posing_model.h)    skeleton, weights, target pose, history, the solve;
//   FrameScheduler  (frame_scheduler.h) edit coalescing and the frame job;
//   ListenerSet     (listener_set.h)    the WebSocket connections and the fan-out to them.
// The session is what the transports and the service hold; its calls compose the parts (an
// edit is merged into the model, then counted by the scheduler) and bump the versions the
// store saves by. Every mutating call validates everything first and changes nothing on error.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "frame_scheduler.h"
#include "listener_set.h"
#include "metrics.h"
#include "posing_model.h"
#include "tensepose/core/mesh_io.h"
#include "tensepose/protocol/messages.h"
#include "tensepose/protocol/responses.h"
#include "tensepose/protocol/session_doc.h"
#include "worker_pool.h"

namespace tp::server {

class Session {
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

  protocol::SessionSummary summary() const;
  protocol::WelcomeMessage welcome() const;
  // GET /mesh: Draco, sequential, on the session grid, with the frame order (computed at load).
  std::shared_ptr<const std::vector<std::uint8_t>> mesh_draco() const { return mesh_draco_; }

  protocol::Result<protocol::PickResponse> pick(const protocol::Ray& ray) const;
  std::optional<protocol::SkeletonDoc> skeleton_doc() const;
  protocol::Result<protocol::SkeletonResponse> set_skeleton(const protocol::SkeletonDoc& doc);
  protocol::Result<protocol::WeightsResponse> compute_weights(
      const protocol::WeightsRequest& request);
  // PUT /regions: the painted regions edited and the weights recomputed with them.
  protocol::Result<protocol::WeightsResponse> paint_regions(
      const protocol::RegionsRequest& request);
  protocol::Result<protocol::WeightsDump> weights() const;
  // GET /skin: the skin basis of the current weights (frames name its version); null without.
  std::shared_ptr<const SessionSkin> skin() const { return model_->skin(); }
  protocol::Result<protocol::JointWeightsDump> joint_weights(const std::string& joint) const;

  // A pose edit: validated, merged into the target pose, frame scheduled. seq: the client's
  // (WebSocket) or none (HTTP: previous + 1). Returns the edit's position for wait_for_frame.
  using EditTicket = FrameScheduler::EditTicket;
  protocol::Result<EditTicket> apply_edit(const protocol::PoseDoc& doc,
                                          std::optional<std::uint32_t> seq);
  // The first frame that reflects the edit, or nullptr after `timeout`.
  FramePtr wait_for_frame(const EditTicket& ticket, std::chrono::milliseconds timeout) const;
  protocol::PoseResponse pose() const;
  FramePtr latest_frame() const;

  protocol::Result<std::vector<std::uint8_t>> export_mesh(MeshFormat format) const;
  // GET /rig: the skinned GLB of the latest frame's joint frames (tensepose/core/rig.h);
  // conflict without a skeleton or weights.
  protocol::Result<std::vector<std::uint8_t>> export_rig() const;
  protocol::SessionDoc document() const;
  // Skeleton, weights and pose of a document (mesh excluded: it is this session's). Errors carry
  // paths into the document.
  MaybeError load_document_state(const protocol::SessionDoc& doc);

  // Schedules a frame of the current state (e.g. after construction).
  void request_frame();

  void add_listener(std::weak_ptr<SessionListener> listener);
  void remove_listener(const SessionListener* listener);
  std::size_t listener_count() const { return listeners_->count(); }
  void broadcast_text(const nlohmann::json& message);
  void close_listeners(const char* reason, bool going_away = false) const {
    listeners_->close(reason, going_away);
  }
  // Abandons a running weights computation for good (the session was deleted): it answers
  // not_found and changes nothing.
  void cancel() { model_->cancel(); }

  SessionStats stats() const { return scheduler_->stats(); }
  void touch();
  void touch_at(std::chrono::steady_clock::time_point at);  // a restored session's last activity
  std::chrono::steady_clock::time_point last_active() const;
  // Persistence: versions bump on every change of the pose / of anything else.
  std::uint64_t pose_version() const { return pose_version_.load(); }
  std::uint64_t structure_version() const { return structure_version_.load(); }
  const std::vector<std::uint8_t>& mesh_lossless() const { return mesh_lossless_; }

 private:
  // Progress messages around a weights job, then a frame of its weights.
  protocol::Result<protocol::WeightsResponse> weights_job(
      const std::function<
          protocol::Result<protocol::WeightsResponse>(const std::function<void(double)>&)>& job);

  const std::string id_;
  const std::string token_hash_;
  const std::shared_ptr<const Mesh> mesh_;
  const LoadReport report_;
  const protocol::QuantizationGrid grid_;
  const std::vector<std::uint8_t> mesh_lossless_;
  const std::shared_ptr<const std::vector<std::uint8_t>> mesh_draco_;

  const std::shared_ptr<PosingModel> model_;
  const std::shared_ptr<ListenerSet> listeners_;
  const std::shared_ptr<FrameScheduler> scheduler_;
  // Serialises edits, so that the order they merge in is the order their seqs are counted in.
  std::mutex edit_mutex_;

  std::atomic<std::int64_t> last_active_ns_{0};
  std::atomic<std::uint64_t> pose_version_{0};
  std::atomic<std::uint64_t> structure_version_{0};
};

}  // namespace tp::server
