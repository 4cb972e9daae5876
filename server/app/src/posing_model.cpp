// PosingModel: skeleton binding, the weights job, pose edits and the frame's solve of one
// session (posing_model.h).
#include "posing_model.h"

#include <chrono>

#include "tensepose/bridge/error_convert.h"
#include "tensepose/bridge/pose_convert.h"
#include "tensepose/bridge/skeleton_convert.h"
#include "tensepose/core/picking.h"
#include "tensepose/core/rig.h"
#include "tensepose/core/weights.h"

namespace tp::server {
namespace {

using protocol::Error;
using protocol::ErrorCode;
using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

Error conflict(std::string message) { return Error{ErrorCode::kConflict, std::move(message), ""}; }

std::vector<JointState> joint_states_of(const Deformer& deformer) {
  std::vector<JointState> out;
  for (std::size_t j = 0; j < deformer.skeleton().joints.size(); ++j) {
    out.push_back(deformer.joint_state(static_cast<std::int32_t>(j)));
  }
  return out;
}

protocol::Branches branch_names(const Skeleton& skeleton) {
  protocol::Branches out;
  for (const Branch& branch : branches(skeleton)) {
    std::vector<std::string>& names = out.emplace_back();
    for (std::int32_t j : branch.joints) {
      names.push_back(skeleton.joints[static_cast<std::size_t>(j)].name);
    }
  }
  return out;
}

}  // namespace

PosingModel::PosingModel(std::shared_ptr<const Mesh> mesh,
                         std::shared_ptr<const MeshTopology> topology, SessionLimits limits,
                         Metrics& metrics)
    : mesh_(std::move(mesh)), topology_(std::move(topology)), limits_(limits), metrics_(metrics) {}

protocol::Result<protocol::PickResponse> PosingModel::pick(const protocol::Ray& ray) const {
  auto placed =
      place_joint_from_ray(*mesh_, bridge::to_core(ray.origin), bridge::to_core(ray.direction));
  if (!placed.is_ok()) return bridge::ray_error(placed.error());
  return protocol::PickResponse{bridge::to_wire(placed->position), placed->seed_faces,
                                placed->hits};
}

protocol::Result<protocol::SkeletonResponse> PosingModel::set_skeleton(
    const protocol::SkeletonDoc& doc) {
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
  if (!created.is_ok()) return bridge::to_error(created.error());
  const double build_ms = ms_since(start);
  auto deformer = std::make_unique<Deformer>(std::move(created.value()));
  auto bound = std::make_shared<const Skeleton>(deformer->skeleton());
  auto painted = bridge::painted_from_docs(doc.regions, *bound, mesh_->num_vertices(), "/regions");
  if (!painted) return painted.error();
  protocol::SkeletonResponse response{{}, branch_names(*bound), build_ms};
  {
    std::lock_guard state(state_mutex_);
    if (weights_running_.load()) return conflict("weights are being computed");
    std::vector<JointState> rest = joint_states_of(*deformer);
    deformer_ = std::move(deformer);
    ++skeleton_generation_;
    std::lock_guard pose(pose_mutex_);
    skeleton_ = bound;
    stiffness_ = doc.stiffness;
    gamma_ = doc.gamma;
    has_weights_ = false;
    skin_.reset();
    painted_ = std::move(painted.value());
    target_ = Pose::all_free(*skeleton_);
    history_.clear();
    current_ = std::move(rest);
    response.skeleton = skeleton_doc_locked();
  }
  return response;
}

protocol::SkeletonDoc PosingModel::skeleton_doc_locked() const {
  protocol::SkeletonDoc doc = bridge::to_doc(*skeleton_, stiffness_, gamma_);
  doc.regions = bridge::painted_docs(painted_, *skeleton_);
  return doc;
}

std::int64_t PosingModel::painted_vertices() const {
  std::lock_guard lock(pose_mutex_);
  return bridge::painted_count(painted_);
}

std::optional<protocol::SkeletonDoc> PosingModel::skeleton_doc() const {
  std::lock_guard lock(pose_mutex_);
  if (!skeleton_) return std::nullopt;
  return skeleton_doc_locked();
}

std::size_t PosingModel::joint_count() const {
  std::lock_guard lock(pose_mutex_);
  return skeleton_ ? skeleton_->joints.size() : 0;
}

protocol::Branches PosingModel::branches() const {
  std::shared_ptr<const Skeleton> skeleton;
  {
    std::lock_guard lock(pose_mutex_);
    skeleton = skeleton_;
  }
  return skeleton ? branch_names(*skeleton) : protocol::Branches{};
}

bool PosingModel::has_weights() const {
  std::lock_guard lock(pose_mutex_);
  return has_weights_;
}

std::shared_ptr<const SessionSkin> PosingModel::skin() const {
  std::lock_guard lock(pose_mutex_);
  return skin_;
}

protocol::Result<protocol::WeightsResponse> PosingModel::compute_weights(
    const protocol::WeightsRequest& request, const std::function<void(double)>& progress) {
  return run_weights(request, nullptr, progress);
}

protocol::Result<protocol::WeightsResponse> PosingModel::paint_regions(
    const protocol::RegionsRequest& request, const std::function<void(double)>& progress) {
  return run_weights({}, &request, progress);
}

protocol::Result<protocol::WeightsResponse> PosingModel::run_weights(
    const protocol::WeightsRequest& request, const protocol::RegionsRequest* paint,
    const std::function<void(double)>& progress) {
  std::vector<WeightJoint> joints;
  WeightOptions options;
  std::uint64_t generation = 0;
  Skeleton updated;
  double segment_length = 0.0;
  std::vector<protocol::Vec3> origins;  // the rest frame origins c_k of the skin basis
  {
    std::lock_guard state(state_mutex_);
    if (!deformer_) return conflict("the session has no skeleton");
    {
      std::lock_guard pose(pose_mutex_);
      updated = *skeleton_;
      options.gamma = gamma_;
      options.region_overrides = painted_;
    }
    if (paint) {
      auto next =
          bridge::painted_after(options.region_overrides, *paint, updated, mesh_->num_vertices());
      if (!next) return next.error();
      options.region_overrides = std::move(next.value());
    }
    for (std::size_t i = 0; i < request.joints.size(); ++i) {
      auto k = updated.find(request.joints[i].id);
      if (!k) {
        return Error{ErrorCode::kUnknownId, "no joint '" + request.joints[i].id + "'",
                     "/joints/" + std::to_string(i) + "/id"};
      }
      Joint& joint = updated.joints[static_cast<std::size_t>(*k)];
      if (request.joints[i].alpha) joint.alpha = *request.joints[i].alpha;
      if (request.joints[i].beta) joint.beta = *request.joints[i].beta;
    }
    if (request.gamma) options.gamma = *request.gamma;
    if (weights_running_.exchange(true)) return conflict("weights are being computed already");
    joints = deformer_->weight_joints();
    for (std::size_t k = 0; k < joints.size(); ++k) {
      joints[k].alpha = updated.joints[k].alpha;
      joints[k].beta = updated.joints[k].beta;
    }
    segment_length = deformer_->segment_length();
    for (const JointFrame& f : deformer_->rest_frames()) {
      origins.push_back({f.origin.x(), f.origin.y(), f.origin.z()});
    }
    generation = skeleton_generation_;
  }
  struct Running {
    std::atomic<bool>& flag;
    ~Running() { flag.store(false); }
  } running{weights_running_};
  options.threads = limits_.weight_threads;
  options.progress = progress;
  options.cancel = &cancelled_;
  const auto start = Clock::now();
  auto result = tp::compute_weights(*mesh_, *topology_, joints, segment_length, options);
  protocol::WeightsResponse response;
  response.ms = ms_since(start);
  if (cancelled_) return Error{ErrorCode::kNotFound, "the session was deleted meanwhile", ""};
  if (!result.is_ok()) return bridge::to_error(result.error());
  metrics_.observe(Metrics::Histogram::kWeights, response.ms / 1000.0);
  response.seeds_ms = result->timings.seeds_ms;
  response.islands_ms = result->timings.islands_ms;
  response.growth_ms = result->timings.growth_ms;
  response.smoothing_ms = result->timings.smoothing_ms;
  response.islands_removed = result->islands_removed;
  response.nonzeros = result->weights.nonzeros();
  response.painted_vertices = bridge::painted_count(options.region_overrides);
  for (std::int32_t j : result->regionless_joints) {
    response.regionless_joints.push_back(updated.joints[static_cast<std::size_t>(j)].name);
  }
  const SkinWeights& w = result->weights;
  auto skin = std::make_shared<SessionSkin>();
  skin->basis = protocol::make_skin_basis({w.offsets, w.joint, w.weight}, std::move(origins));
  skin->bytes = protocol::encode_skin_basis(skin->basis);
  std::lock_guard state(state_mutex_);
  if (generation != skeleton_generation_) return conflict("the skeleton changed meanwhile");
  if (Status s = deformer_->set_weights(std::move(result.value())); !s.is_ok()) {
    return bridge::to_error(s);
  }
  std::lock_guard pose(pose_mutex_);
  skeleton_ = std::make_shared<const Skeleton>(std::move(updated));
  gamma_ = options.gamma;
  painted_ = std::move(options.region_overrides);
  has_weights_ = true;
  skin_ = std::move(skin);
  return response;
}

protocol::Result<protocol::WeightsDump> PosingModel::weights_dump() const {
  protocol::WeightsDump dump;
  {
    std::lock_guard state(state_mutex_);
    if (!deformer_ || !deformer_->has_weights()) return conflict("the session has no weights yet");
    const WeightResult& w = *deformer_->weights();
    dump.region = w.region;
    dump.offsets = w.weights.offsets;
    dump.joint = w.weights.joint;
    dump.weight = w.weights.weight;
    for (const Joint& j : deformer_->skeleton().joints) dump.joints.push_back(j.name);
  }
  return dump;
}

protocol::Result<protocol::JointWeightsDump> PosingModel::joint_weights(
    const std::string& joint) const {
  std::lock_guard state(state_mutex_);
  if (!deformer_ || !deformer_->has_weights()) return conflict("the session has no weights yet");
  auto k = deformer_->skeleton().find(joint);
  if (!k) return Error{ErrorCode::kUnknownId, "no joint '" + joint + "'", "?joint"};
  const SkinWeights& w = deformer_->weights()->weights;
  protocol::JointWeightsDump dump{joint, std::vector<double>(mesh_->num_vertices(), 0.0)};
  for (std::size_t v = 0; v + 1 < w.offsets.size(); ++v) {
    for (auto e = w.offsets[v]; e < w.offsets[v + 1]; ++e) {
      if (w.joint[static_cast<std::size_t>(e)] == *k) {
        dump.dense[v] = w.weight[static_cast<std::size_t>(e)];
      }
    }
  }
  return dump;
}

MaybeError PosingModel::edit(const protocol::PoseDoc& doc) {
  std::lock_guard lock(pose_mutex_);
  if (!skeleton_) return conflict("the session has no skeleton");
  auto edit = bridge::to_core(doc, *skeleton_);
  if (!edit) return edit.error();
  Result<Pose> pose = Deformer::edited_pose(target_, edit.value(), *skeleton_, current_);
  if (!pose.is_ok()) return bridge::to_error(pose.error());
  if (auto e = history_.queue(doc, target_)) return *e;
  target_ = std::move(pose).value();
  return std::nullopt;
}

protocol::PoseDoc PosingModel::target_doc() const {
  std::lock_guard lock(pose_mutex_);
  if (!skeleton_) return {};
  return bridge::to_doc(target_, *skeleton_);
}

std::vector<protocol::JointStateDoc> PosingModel::joint_states() const {
  std::lock_guard lock(pose_mutex_);
  return joint_docs(current_);
}

std::vector<protocol::JointStateDoc> PosingModel::joint_docs(
    const std::vector<JointState>& states) const {
  std::vector<protocol::JointStateDoc> out;
  if (!skeleton_) return out;
  for (std::size_t j = 0; j < states.size() && j < skeleton_->joints.size(); ++j) {
    out.push_back(bridge::to_doc(states[j], skeleton_->joints[j].name));
  }
  return out;
}

FrameSolve PosingModel::solve_into(Positions& out) {
  FrameSolve solved;
  std::lock_guard state(state_mutex_);
  Pose pose;
  std::vector<PoseHistory::Op> ops;
  {
    std::lock_guard lock(pose_mutex_);
    pose = target_;
    ops = history_.take();
  }
  if (!deformer_) {
    out = mesh_->positions;
    return solved;
  }
  auto start = Clock::now();
  history_.run(ops, *deformer_);
  // The target was validated against this skeleton (skeleton changes reset it under both locks):
  // a refusal here is a bug, reported with the frame, which then shows the previous pose.
  if (Status s = deformer_->set_pose(pose); s.is_ok()) {
    deformer_->solve();
  } else {
    solved.error = bridge::to_error(s);
  }
  solved.solve_ms = ms_since(start);
  start = Clock::now();
  deformer_->deform(out);
  solved.blend_ms = ms_since(start);
  std::vector<JointState> states = joint_states_of(*deformer_);
  std::lock_guard lock(pose_mutex_);
  solved.joints = joint_docs(states);
  solved.skin = skin_;
  current_ = std::move(states);
  return solved;
}

void PosingModel::fill_document(protocol::SessionDoc& doc) const {
  std::lock_guard lock(pose_mutex_);
  if (!skeleton_) return;
  doc.skeleton = skeleton_doc_locked();
  doc.weights = has_weights_;
  doc.pose = bridge::to_doc(target_, *skeleton_);
}

protocol::Result<std::vector<std::uint8_t>> PosingModel::export_rig() const {
  std::lock_guard state(state_mutex_);
  if (!deformer_ || !deformer_->has_weights()) {
    return conflict("a rig needs a skeleton and weights: compute the weights first");
  }
  const RigKeyframe pose{0.0, deformer_->joint_frames()};
  auto rig = tp::export_rig(*deformer_, std::span(&pose, 1));
  if (!rig.is_ok()) return bridge::to_error(rig.error(), "");
  return std::move(rig.value().glb);
}

}  // namespace tp::server
