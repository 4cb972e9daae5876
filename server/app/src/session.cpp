// Session: the immutable mesh data of one posable mesh and the composition of its model,
// frame scheduler and listeners (session.h).
#include "session.h"

#include "tensepose/bridge/error_convert.h"
#include "tensepose/bridge/pose_convert.h"
#include "tensepose/protocol/frame_order.h"
#include "tensepose/protocol/mesh_codec.h"

namespace tp::server {
namespace {

using protocol::Error;
using protocol::ErrorCode;
using Clock = std::chrono::steady_clock;

protocol::Box box_of(const Mesh& mesh) {
  BoundingBox b = bounding_box(mesh);
  return {bridge::to_wire(b.min), bridge::to_wire(b.max)};
}

std::span<const double> flat(const Positions& p) {
  return {p.data(), static_cast<std::size_t>(p.size())};
}

std::span<const std::int32_t> flat(const Faces& f) {
  return {f.data(), static_cast<std::size_t>(f.size())};
}

// GET /mesh: quantized on the grid, with the frame order computed once here.
std::shared_ptr<const std::vector<std::uint8_t>> served_mesh(
    const Mesh& mesh, const protocol::QuantizationGrid& grid) {
  const auto order = protocol::coherent_vertex_order(
      flat(mesh.faces), static_cast<std::uint32_t>(mesh.num_vertices()));
  return std::make_shared<const std::vector<std::uint8_t>>(
      protocol::encode_draco_mesh(flat(mesh.positions), flat(mesh.faces), &grid, order));
}

// The frame encoder's reference is the served mesh as a client decodes it, so displacements are
// counted from exactly the positions the client holds.
protocol::FrameEncoder encoder_of(const protocol::QuantizationGrid& grid,
                                  const std::vector<std::uint8_t>& served, int speed) {
  auto basis = protocol::read_frame_basis(served);
  if (!basis) throw std::logic_error("the served mesh does not decode: " + basis.error().message);
  return protocol::FrameEncoder(grid, std::move(basis.value()), speed);
}

}  // namespace

Session::Session(std::string id, std::string token_hash, LoadedMesh loaded, SessionLimits limits,
                 WorkerPool& workers, Metrics& metrics)
    : id_(std::move(id)),
      token_hash_(std::move(token_hash)),
      mesh_(std::make_shared<const Mesh>(std::move(loaded.mesh))),
      report_(std::move(loaded.report)),
      grid_(protocol::QuantizationGrid::around(box_of(*mesh_), limits.quantization_bits)),
      mesh_lossless_(
          protocol::encode_draco_mesh(flat(mesh_->positions), flat(mesh_->faces), nullptr)),
      mesh_draco_(served_mesh(*mesh_, grid_)),
      model_(std::make_shared<PosingModel>(
          mesh_, std::make_shared<const MeshTopology>(build_topology(*mesh_)), limits, metrics)),
      listeners_(std::make_shared<ListenerSet>()),
      scheduler_(std::make_shared<FrameScheduler>(
          model_, listeners_, encoder_of(grid_, *mesh_draco_, limits.encode_speed),
          mesh_->positions, workers, metrics)) {
  touch();
}

Session::~Session() = default;

void Session::touch() { touch_at(Clock::now()); }

void Session::touch_at(Clock::time_point at) {
  last_active_ns_.store(at.time_since_epoch().count());
}

Clock::time_point Session::last_active() const {
  return Clock::time_point(Clock::duration(last_active_ns_.load()));
}

protocol::SessionSummary Session::summary() const {
  protocol::SessionSummary s;
  s.id = id_;
  s.vertices = static_cast<std::uint64_t>(mesh_->num_vertices());
  s.faces = static_cast<std::uint64_t>(mesh_->num_faces());
  s.bbox = box_of(*mesh_);
  s.joints = model_->joint_count();
  s.branches = model_->branches();
  s.skeleton = s.joints > 0;
  s.weights = model_->has_weights();
  s.weights_running = model_->weights_running();
  const auto counters = scheduler_->counters();
  s.frame = counters.frame;
  s.edit_seq = counters.edit_seq;
  s.clients = listeners_->count();
  s.quantization = grid_;
  return s;
}

// Runs on the WebSocket I/O thread: reads only what is never held while computing.
protocol::WelcomeMessage Session::welcome() const {
  protocol::WelcomeMessage w;
  w.session = id_;
  w.vertices = static_cast<std::uint32_t>(mesh_->num_vertices());
  w.faces = static_cast<std::uint32_t>(mesh_->num_faces());
  w.grid = grid_;
  w.skeleton = model_->joint_count() > 0;
  w.weights = model_->has_weights();
  const auto counters = scheduler_->counters();
  w.frame = counters.frame;
  w.edit_seq = counters.edit_seq;
  return w;
}

protocol::Result<protocol::PickResponse> Session::pick(const protocol::Ray& ray) const {
  return model_->pick(ray);
}

std::optional<protocol::SkeletonDoc> Session::skeleton_doc() const {
  return model_->skeleton_doc();
}

protocol::Result<protocol::SkeletonResponse> Session::set_skeleton(
    const protocol::SkeletonDoc& doc) {
  auto bound = model_->set_skeleton(doc);
  if (!bound) return bound;
  scheduler_->request_frame();
  ++structure_version_;
  broadcast_text(protocol::skeleton_message(protocol::to_json(bound->skeleton)));
  return bound;
}

protocol::Result<protocol::WeightsResponse> Session::compute_weights(
    const protocol::WeightsRequest& request) {
  return weights_job([&](const std::function<void(double)>& progress) {
    return model_->compute_weights(request, progress);
  });
}

protocol::Result<protocol::WeightsResponse> Session::paint_regions(
    const protocol::RegionsRequest& request) {
  return weights_job([&](const std::function<void(double)>& progress) {
    return model_->paint_regions(request, progress);
  });
}

protocol::Result<protocol::WeightsResponse> Session::weights_job(
    const std::function<
        protocol::Result<protocol::WeightsResponse>(const std::function<void(double)>&)>& job) {
  auto computed = job(
      [this](double fraction) { broadcast_text(protocol::progress_message("weights", fraction)); });
  if (!computed) return computed;
  const auto counters = scheduler_->counters();
  scheduler_->request_frame();
  computed->frame = counters.frame + 1;
  computed->edit_seq = counters.edit_seq;
  ++structure_version_;
  broadcast_text(protocol::progress_message("weights", 1.0));
  return computed;
}

protocol::Result<protocol::WeightsDump> Session::weights() const { return model_->weights_dump(); }

protocol::Result<protocol::JointWeightsDump> Session::joint_weights(
    const std::string& joint) const {
  return model_->joint_weights(joint);
}

protocol::Result<Session::EditTicket> Session::apply_edit(const protocol::PoseDoc& doc,
                                                          std::optional<std::uint32_t> seq) {
  touch();
  std::lock_guard lock(edit_mutex_);
  if (auto error = model_->edit(doc)) return *error;
  ++pose_version_;
  return scheduler_->note_edit(seq);
}

FramePtr Session::wait_for_frame(const EditTicket& ticket,
                                 std::chrono::milliseconds timeout) const {
  return scheduler_->wait_for_frame(ticket, timeout);
}

protocol::PoseResponse Session::pose() const {
  const auto counters = scheduler_->counters();
  return {counters.frame, counters.edit_seq, model_->target_doc(), model_->joint_states()};
}

FramePtr Session::latest_frame() const { return scheduler_->latest_frame(); }

void Session::request_frame() { scheduler_->request_frame(); }

protocol::Result<std::vector<std::uint8_t>> Session::export_mesh(MeshFormat format) const {
  // Serialised without any lock: a long export delays no frame.
  auto bytes = save_mesh_bytes(*mesh_, *scheduler_->latest_positions(), format);
  if (!bytes.is_ok()) return bridge::to_error(bytes.error(), "?format");
  return std::move(bytes.value());
}

protocol::Result<std::vector<std::uint8_t>> Session::export_rig() const {
  return model_->export_rig();
}

protocol::SessionDoc Session::document() const {
  protocol::SessionDoc doc;
  doc.mesh_drc = mesh_lossless_;
  model_->fill_document(doc);
  return doc;
}

MaybeError Session::load_document_state(const protocol::SessionDoc& doc) {
  auto prefixed = [](Error e, const char* prefix) {
    if (e.path.empty() || e.path[0] == '/') e.path = prefix + e.path;
    return e;
  };
  if (!doc.skeleton) {
    if (!doc.pose.joints.empty()) {
      return Error{ErrorCode::kConflict, "a pose needs a skeleton", "/pose"};
    }
    return std::nullopt;
  }
  auto skeleton = set_skeleton(*doc.skeleton);
  if (!skeleton) return prefixed(skeleton.error(), "/skeleton");
  if (doc.weights) {
    auto weights = compute_weights({});
    if (!weights) return weights.error();
  }
  protocol::PoseDoc pose = doc.pose;
  pose.replace = true;
  auto edit = apply_edit(pose, std::nullopt);
  if (!edit) return prefixed(edit.error(), "/pose");
  return std::nullopt;
}

void Session::add_listener(std::weak_ptr<SessionListener> listener) {
  listeners_->add(std::move(listener));
}

void Session::remove_listener(const SessionListener* listener) {
  listeners_->remove(listener);
  touch();
}

void Session::broadcast_text(const nlohmann::json& message) {
  listeners_->send_text(std::make_shared<const std::string>(message.dump()));
}

}  // namespace tp::server
