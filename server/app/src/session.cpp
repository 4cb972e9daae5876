// Session: edits, frame jobs, skeleton and weights of one posable mesh.
#include "session.h"

#include <algorithm>

#include "tensepose/bridge/error_convert.h"
#include "tensepose/bridge/pose_convert.h"
#include "tensepose/bridge/skeleton_convert.h"
#include "tensepose/core/picking.h"
#include "tensepose/core/rig.h"
#include "tensepose/core/weights.h"
#include "tensepose/protocol/frame_order.h"
#include "tensepose/protocol/mesh_codec.h"

namespace tp::server {
namespace {

using protocol::Error;
using protocol::ErrorCode;
using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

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

Error conflict(std::string message) { return Error{ErrorCode::kConflict, std::move(message), ""}; }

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
protocol::FrameBasis basis_of(const std::vector<std::uint8_t>& served) {
  auto basis = protocol::read_frame_basis(served);
  if (!basis) throw std::logic_error("the served mesh does not decode: " + basis.error().message);
  return std::move(basis.value());
}

}  // namespace

Session::Session(std::string id, std::string token_hash, LoadedMesh loaded, SessionLimits limits,
                 WorkerPool& workers, Metrics& metrics)
    : id_(std::move(id)),
      token_hash_(std::move(token_hash)),
      mesh_(std::make_shared<const Mesh>(std::move(loaded.mesh))),
      topology_(std::make_shared<const MeshTopology>(build_topology(*mesh_))),
      report_(std::move(loaded.report)),
      grid_(protocol::QuantizationGrid::around(box_of(*mesh_), limits.quantization_bits)),
      limits_(limits),
      mesh_lossless_(
          protocol::encode_draco_mesh(flat(mesh_->positions), flat(mesh_->faces), nullptr)),
      mesh_draco_(served_mesh(*mesh_, grid_)),
      workers_(workers),
      metrics_(metrics),
      encoder_(grid_, basis_of(*mesh_draco_), limits.encode_speed),
      scratch_(std::make_shared<Positions>(mesh_->positions)),
      latest_positions_(std::make_shared<Positions>(mesh_->positions)) {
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

nlohmann::json Session::summary() const {
  protocol::Box box = box_of(*mesh_);
  std::lock_guard lock(pose_mutex_);
  const std::size_t joints = skeleton_ ? skeleton_->joints.size() : 0;
  return {{"id", id_},
          {"vertices", mesh_->num_vertices()},
          {"faces", mesh_->num_faces()},
          {"bbox", {{"min", box.min}, {"max", box.max}}},
          {"skeleton", joints > 0},
          {"joints", joints},
          {"weights", has_weights_},
          {"weights_running", weights_running_.load()},
          {"frame", frame_number_},
          {"edit_seq", edit_seq_},
          {"clients", listener_count()},
          {"quantization", protocol::to_json(grid_)}};
}

protocol::WelcomeMessage Session::welcome() const {
  protocol::WelcomeMessage w;
  w.session = id_;
  w.vertices = static_cast<std::uint32_t>(mesh_->num_vertices());
  w.faces = static_cast<std::uint32_t>(mesh_->num_faces());
  w.grid = grid_;
  std::lock_guard lock(pose_mutex_);  // never state_mutex_: this runs on the WebSocket I/O thread
  w.skeleton = skeleton_ != nullptr;
  w.weights = has_weights_;
  w.frame = frame_number_;
  w.edit_seq = edit_seq_;
  return w;
}

std::shared_ptr<const std::vector<std::uint8_t>> Session::mesh_draco() const { return mesh_draco_; }

Expected<nlohmann::json> Session::pick(const protocol::Ray& ray) const {
  auto placed =
      place_joint_from_ray(*mesh_, bridge::to_core(ray.origin), bridge::to_core(ray.direction));
  if (!placed.is_ok()) {
    Error e = bridge::to_error(placed.status());
    if (placed.status().code() == StatusCode::kNotFound) e.code = ErrorCode::kRayMiss;
    return e;
  }
  return nlohmann::json{{"position", bridge::to_wire(placed->position)},
                        {"seed_faces", placed->seed_faces},
                        {"hits", placed->hits}};
}

std::optional<protocol::SkeletonDoc> Session::skeleton_doc() const {
  std::lock_guard lock(state_mutex_);
  return skeleton_doc_;
}

Expected<nlohmann::json> Session::set_skeleton(const protocol::SkeletonDoc& doc) {
  if (weights_running_.load()) return conflict("weights are being computed");
  if (doc.joints.size() > limits_.max_joints) {
    return Error{ErrorCode::kLimitExceeded,
                 "at most " + std::to_string(limits_.max_joints) + " joints are allowed",
                 "/joints"};
  }
  auto skeleton = bridge::to_core(doc, *mesh_);
  if (!skeleton) return skeleton.error();
  DeformerOptions options;
  options.stiffness = doc.stiffness;
  options.max_joints = limits_.max_joints;
  const auto start = Clock::now();
  auto created = Deformer::create(mesh_, topology_, std::move(skeleton.value()), options);
  if (!created.is_ok()) return bridge::to_error(created.status());
  const double build_ms = ms_since(start);
  auto deformer = std::make_unique<Deformer>(std::move(created.value()));
  protocol::SkeletonDoc bound = bridge::to_doc(deformer->skeleton(), doc.stiffness, doc.gamma);
  {
    std::lock_guard state(state_mutex_);
    if (weights_running_.load()) return conflict("weights are being computed");
    std::vector<JointState> rest;
    for (std::size_t j = 0; j < deformer->skeleton().joints.size(); ++j) {
      rest.push_back(deformer->joint_state(static_cast<std::int32_t>(j)));
    }
    deformer_ = std::move(deformer);
    skeleton_doc_ = bound;
    ++skeleton_generation_;
    std::lock_guard pose(pose_mutex_);
    skeleton_ = std::make_shared<const Skeleton>(deformer_->skeleton());
    has_weights_ = false;
    target_ = Pose::all_free(*skeleton_);
    history_.clear();
    current_ = std::move(rest);
    dirty_ = true;
    schedule_locked();
  }
  ++structure_version_;
  nlohmann::json bound_json = protocol::to_json(bound);
  broadcast_text(protocol::skeleton_message(bound_json));
  return nlohmann::json{{"skeleton", std::move(bound_json)},
                        {"joints", bound.joints.size()},
                        {"segments", bound.segments.size()},
                        {"build_ms", build_ms}};
}

Expected<nlohmann::json> Session::compute_weights(const protocol::WeightsRequest& request) {
  std::vector<WeightJoint> joints;
  WeightOptions options;
  double segment_length = 0.0;
  std::uint64_t generation = 0;
  protocol::SkeletonDoc updated;
  {
    std::lock_guard state(state_mutex_);
    if (!deformer_) return conflict("the session has no skeleton");
    updated = *skeleton_doc_;
    for (std::size_t i = 0; i < request.joints.size(); ++i) {
      std::int32_t k = protocol::find_joint(updated, request.joints[i].id);
      if (k < 0) {
        return Error{ErrorCode::kUnknownId, "no joint '" + request.joints[i].id + "'",
                     "/joints/" + std::to_string(i) + "/id"};
      }
      auto& joint = updated.joints[static_cast<std::size_t>(k)];
      if (request.joints[i].alpha) joint.alpha = *request.joints[i].alpha;
      if (request.joints[i].beta) joint.beta = *request.joints[i].beta;
    }
    if (request.gamma) updated.gamma = *request.gamma;
    if (weights_running_.exchange(true)) return conflict("weights are being computed already");
    joints = deformer_->weight_joints();
    for (std::size_t k = 0; k < joints.size(); ++k) {
      joints[k].alpha = updated.joints[k].alpha;
      joints[k].beta = updated.joints[k].beta;
    }
    segment_length = deformer_->segment_length();
    generation = skeleton_generation_;
  }
  struct Running {
    std::atomic<bool>& flag;
    ~Running() { flag.store(false); }
  } running{weights_running_};
  options.gamma = updated.gamma;
  options.threads = limits_.weight_threads;
  options.progress = [this](double fraction) {
    broadcast_text(protocol::progress_message("weights", fraction));
  };
  const auto start = Clock::now();
  auto result = tp::compute_weights(*mesh_, *topology_, joints, segment_length, options);
  const double ms = ms_since(start);
  if (!result.is_ok()) return bridge::to_error(result.status());
  metrics_.observe(Metrics::Histogram::kWeights, ms / 1000.0);
  const WeightTimings timings = result->timings;
  const std::int64_t islands = result->islands_removed;
  const std::int64_t nonzeros = result->weights.nonzeros();
  nlohmann::json regionless = nlohmann::json::array();
  for (std::int32_t j : result->regionless_joints)
    regionless.push_back(updated.joints[static_cast<std::size_t>(j)].id);
  std::uint32_t frame = 0, edit_seq = 0;
  {
    std::lock_guard state(state_mutex_);
    if (generation != skeleton_generation_) return conflict("the skeleton changed meanwhile");
    if (Status s = deformer_->set_weights(std::move(result.value())); !s.is_ok()) {
      return bridge::to_error(s);
    }
    skeleton_doc_ = updated;
    std::lock_guard pose(pose_mutex_);
    has_weights_ = true;
    dirty_ = true;
    schedule_locked();
    frame = frame_number_ + 1;
    edit_seq = edit_seq_;
  }
  ++structure_version_;
  broadcast_text(protocol::progress_message("weights", 1.0));
  return nlohmann::json{{"ms", ms},
                        {"seeds_ms", timings.seeds_ms},
                        {"islands_ms", timings.islands_ms},
                        {"growth_ms", timings.growth_ms},
                        {"smoothing_ms", timings.smoothing_ms},
                        {"islands_removed", islands},
                        {"nonzeros", nonzeros},
                        {"regionless_joints", regionless},
                        {"edit_seq", edit_seq},
                        {"frame", frame}};
}

Expected<nlohmann::json> Session::weights_json(const std::optional<std::string>& joint) const {
  // Copied under the lock, serialised outside it: a frame job waits for the copy only.
  std::optional<WeightResult> copy;
  Skeleton skeleton;
  {
    std::lock_guard state(state_mutex_);
    if (!deformer_ || !deformer_->has_weights()) return conflict("the session has no weights yet");
    copy = *deformer_->weights();
    skeleton = deformer_->skeleton();
  }
  const WeightResult& w = *copy;
  if (joint) {
    auto k = skeleton.find(*joint);
    if (!k) return Error{ErrorCode::kUnknownId, "no joint '" + *joint + "'", "?joint"};
    std::vector<double> dense(static_cast<std::size_t>(mesh_->num_vertices()), 0.0);
    for (std::size_t v = 0; v + 1 < w.weights.offsets.size(); ++v) {
      for (auto e = w.weights.offsets[v]; e < w.weights.offsets[v + 1]; ++e) {
        if (w.weights.joint[static_cast<std::size_t>(e)] == *k) {
          dense[v] = w.weights.weight[static_cast<std::size_t>(e)];
        }
      }
    }
    return nlohmann::json{{"joint", *joint}, {"weights", std::move(dense)}};
  }
  nlohmann::json names = nlohmann::json::array();
  for (const Joint& j : skeleton.joints) names.push_back(j.name);
  return nlohmann::json{{"joints", std::move(names)},
                        {"region", w.region},
                        {"offsets", w.weights.offsets},
                        {"joint", w.weights.joint},
                        {"weight", w.weights.weight}};
}

Expected<Session::EditTicket> Session::apply_edit(const protocol::PoseDoc& doc,
                                                  std::optional<std::uint32_t> seq) {
  touch();
  std::lock_guard lock(pose_mutex_);
  if (!skeleton_) return conflict("the session has no skeleton");
  auto pose = bridge::to_core(doc, *skeleton_, target_, current_);
  if (!pose) return pose.error();
  if (Status s = validate_pose(pose.value(), *skeleton_); !s.is_ok()) return bridge::to_error(s);
  if (auto e = history_.queue(doc, target_)) return *e;
  target_ = std::move(pose.value());
  edit_seq_ = seq ? *seq : edit_seq_ + 1;
  ++edit_counter_;
  // Edit-to-frame counts from the oldest edit the next frame will serve (a frame requested
  // without an edit may already be pending: dirty_ alone does not say an edit started it).
  if (pending_edits_ == 0) pending_since_ = Clock::now();
  dirty_ = true;
  ++pending_edits_;
  ++stats_.edits;
  metrics_.add(Metrics::Counter::kEdits);
  ++pose_version_;
  schedule_locked();
  return EditTicket{edit_seq_, edit_counter_};
}

FramePtr Session::wait_for_frame(const EditTicket& ticket,
                                 std::chrono::milliseconds timeout) const {
  std::unique_lock lock(pose_mutex_);
  frame_ready_.wait_for(lock, timeout,
                        [&] { return latest_ && latest_->edit_counter >= ticket.edit_counter; });
  return latest_ && latest_->edit_counter >= ticket.edit_counter ? latest_ : nullptr;
}

nlohmann::json Session::pose_json() const {
  std::lock_guard lock(pose_mutex_);
  nlohmann::json out = {{"frame", frame_number_}, {"edit_seq", edit_seq_}};
  if (!skeleton_) {
    out["pose"] = protocol::to_json(protocol::PoseDoc{});
    out["joints"] = nlohmann::json::array();
    return out;
  }
  out["pose"] = protocol::to_json(bridge::to_doc(target_, *skeleton_));
  out["joints"] = protocol::to_json(joint_docs(current_));
  return out;
}

FramePtr Session::latest_frame() const {
  std::lock_guard lock(pose_mutex_);
  return latest_;
}

void Session::request_frame() {
  std::lock_guard lock(pose_mutex_);
  dirty_ = true;
  schedule_locked();
}

void Session::schedule_locked() {
  if (scheduled_) return;
  scheduled_ = true;
  workers_.submit([self = shared_from_this()] { self->run_frame_job(); });
}

std::vector<protocol::JointStateDoc> Session::joint_docs(
    const std::vector<JointState>& states) const {
  std::vector<protocol::JointStateDoc> out;
  if (!skeleton_) return out;
  for (std::size_t j = 0; j < states.size() && j < skeleton_->joints.size(); ++j) {
    out.push_back(bridge::to_doc(states[j], skeleton_->joints[j].name));
  }
  return out;
}

// One frame per turn: the job computes a single frame and, if edits arrived meanwhile, queues
// itself again at the back of the pool, behind every other session waiting (round robin; a
// session is queued at most once, so it never holds more than one worker). The state lock is held
// for solve and blend only; encoding and fan-out touch only what the job owns (scratch_, encoder_:
// one job of a session runs at a time) or what is published under pose_mutex_.
void Session::run_frame_job() {
  Pose pose;
  std::vector<PoseHistory::Op> ops;
  std::uint32_t edit_seq = 0;
  std::uint64_t edit_counter = 0, edits = 0;
  Clock::time_point since{};
  std::vector<JointState> states;
  double solve_ms = 0.0, blend_ms = 0.0;
  {
    std::lock_guard state(state_mutex_);
    {
      std::lock_guard lock(pose_mutex_);
      if (!dirty_) {
        scheduled_ = false;
        return;
      }
      dirty_ = false;
      pose = target_;
      ops = history_.take();
      edit_seq = edit_seq_;
      edit_counter = edit_counter_;
      edits = pending_edits_;
      pending_edits_ = 0;
      since = pending_since_;
    }
    if (deformer_) {
      auto start = Clock::now();
      history_.run(ops, *deformer_);
      // The target was validated against this skeleton (skeleton changes reset it under both
      // locks).
      if (deformer_->set_pose(pose).is_ok()) deformer_->solve();
      solve_ms = ms_since(start);
      start = Clock::now();
      deformer_->deform(*scratch_);
      blend_ms = ms_since(start);
      for (std::size_t j = 0; j < deformer_->skeleton().joints.size(); ++j) {
        states.push_back(deformer_->joint_state(static_cast<std::int32_t>(j)));
      }
    } else {
      *scratch_ = mesh_->positions;
    }
  }
  auto start = Clock::now();
  auto frame = std::make_shared<Frame>();
  frame->edit_seq = edit_seq;
  frame->edit_counter = edit_counter;
  {
    std::lock_guard lock(pose_mutex_);
    frame->number = ++frame_number_;
  }
  frame->bytes = encoder_.encode(frame->number, edit_seq, flat(*scratch_));
  const double encode_ms = ms_since(start);
  bool again = false;
  {
    std::lock_guard lock(pose_mutex_);
    if (!states.empty()) current_ = states;
    frame->joints = joint_docs(states);
    frame->joints_message =
        protocol::to_json(protocol::JointsMessage{frame->number, edit_seq, frame->joints}).dump();
    latest_ = frame;
    // Publish the positions; reuse the previous buffer unless an export still reads it.
    std::shared_ptr<Positions> previous = std::exchange(latest_positions_, std::move(scratch_));
    scratch_ = previous.use_count() == 1 ? std::move(previous) : std::make_shared<Positions>();
    ++stats_.frames;
    if (edits > 1) stats_.coalesced += edits - 1;
    stats_.solve_ms += solve_ms;
    stats_.blend_ms += blend_ms;
    stats_.encode_ms += encode_ms;
    if (edits > 0) stats_.edit_to_frame_ms += ms_since(since);
    again = dirty_;
    if (!again) scheduled_ = false;
  }
  frame_ready_.notify_all();
  metrics_.add(Metrics::Counter::kFrames);
  metrics_.add(Metrics::Counter::kFrameBytes, frame->bytes.size());
  if (edits > 1) metrics_.add(Metrics::Counter::kEditsCoalesced, edits - 1);
  metrics_.observe(Metrics::Histogram::kSolve, solve_ms / 1000.0);
  metrics_.observe(Metrics::Histogram::kBlend, blend_ms / 1000.0);
  metrics_.observe(Metrics::Histogram::kEncode, encode_ms / 1000.0);
  if (edits > 0) metrics_.observe(Metrics::Histogram::kEditToFrame, ms_since(since) / 1000.0);
  std::vector<std::shared_ptr<SessionListener>> targets;
  {
    std::lock_guard lock(listeners_mutex_);
    for (auto& weak : listeners_) {
      if (auto l = weak.lock()) targets.push_back(std::move(l));
    }
  }
  for (auto& l : targets) l->on_frame(frame);
  if (again) workers_.submit([self = shared_from_this()] { self->run_frame_job(); });
}

Expected<std::vector<std::uint8_t>> Session::export_mesh(MeshFormat format) const {
  std::shared_ptr<const Positions> positions;
  {
    std::lock_guard lock(pose_mutex_);
    positions = latest_positions_;
  }
  // Serialised without any lock: a long export delays no frame.
  auto bytes = save_mesh_bytes(*mesh_, *positions, format);
  if (!bytes.is_ok()) return bridge::to_error(bytes.status(), "?format");
  return std::move(bytes.value());
}

Expected<std::vector<std::uint8_t>> Session::export_rig() const {
  std::lock_guard state(state_mutex_);
  if (!deformer_ || !deformer_->has_weights()) {
    return conflict("a rig needs a skeleton and weights: compute the weights first");
  }
  const RigKeyframe pose{0.0, deformer_->joint_frames()};
  auto rig = tp::export_rig(*deformer_, std::span(&pose, 1));
  if (!rig.is_ok()) return bridge::to_error(rig.status(), "");
  return std::move(rig.value().glb);
}

protocol::SessionDoc Session::document() const {
  protocol::SessionDoc doc;
  doc.mesh_drc = mesh_lossless_;
  std::lock_guard state(state_mutex_);
  doc.skeleton = skeleton_doc_;
  doc.weights = deformer_ && deformer_->has_weights();
  std::lock_guard pose(pose_mutex_);
  if (skeleton_) doc.pose = bridge::to_doc(target_, *skeleton_);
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
  std::lock_guard lock(listeners_mutex_);
  listeners_.push_back(std::move(listener));
}

void Session::remove_listener(const SessionListener* listener) {
  std::lock_guard lock(listeners_mutex_);
  std::erase_if(listeners_, [&](const std::weak_ptr<SessionListener>& weak) {
    auto l = weak.lock();
    return !l || l.get() == listener;
  });
  touch();
}

std::size_t Session::listener_count() const {
  std::lock_guard lock(listeners_mutex_);
  return static_cast<std::size_t>(std::count_if(listeners_.begin(), listeners_.end(),
                                                [](const auto& w) { return !w.expired(); }));
}

void Session::broadcast_text(const nlohmann::json& message) {
  auto text = std::make_shared<const std::string>(message.dump());
  std::vector<std::shared_ptr<SessionListener>> targets;
  {
    std::lock_guard lock(listeners_mutex_);
    for (auto& weak : listeners_) {
      if (auto l = weak.lock()) targets.push_back(std::move(l));
    }
  }
  for (auto& l : targets) l->on_text(text);
}

void Session::close_listeners(const char* reason) {
  std::vector<std::shared_ptr<SessionListener>> targets;
  {
    std::lock_guard lock(listeners_mutex_);
    for (auto& weak : listeners_) {
      if (auto l = weak.lock()) targets.push_back(std::move(l));
    }
    listeners_.clear();
  }
  for (auto& l : targets) l->on_session_closed(reason);
}

SessionStats Session::stats() const {
  std::lock_guard lock(pose_mutex_);
  return stats_;
}

}  // namespace tp::server
