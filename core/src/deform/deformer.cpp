// The Deformer facade: binding, weights, pose, solve, restore (see deformer.h).
#include "tensepose/core/deformer.h"

#include <string>

#include "tensepose/core/picking.h"

namespace tp {

Deformer::Deformer(Deformer&&) noexcept = default;
Deformer& Deformer::operator=(Deformer&&) noexcept = default;
Deformer::~Deformer() = default;

Result<Deformer> Deformer::create(std::shared_ptr<const Mesh> mesh,
                                  std::shared_ptr<const MeshTopology> topology, Skeleton skeleton,
                                  const DeformerOptions& options) {
  if (!mesh || !topology || mesh->num_faces() == 0)
    return invalid_argument("the mesh has no faces");
  if (skeleton.joints.empty()) return invalid_argument("the skeleton has no joints");
  if (skeleton.joints.size() > options.max_joints) {
    return limit_exceeded("the skeleton has " + std::to_string(skeleton.joints.size()) +
                          " joints; at most " + std::to_string(options.max_joints) +
                          " are allowed");
  }
  if (Status s = validate_skeleton(skeleton); !s) return s;
  const double diagonal = bounding_box(*mesh).diagonal();
  for (Joint& joint : skeleton.joints) {
    const std::string where = "joint \"" + joint.name + "\"";
    for (std::int32_t f : joint.seed_faces) {
      if (f < -1 || f >= mesh->num_faces())
        return invalid_argument(where + ": seed face out of range");
    }
    const NearestFace nearest = nearest_face(*mesh, joint.rest_position);
    if (nearest.distance > options.max_joint_distance * diagonal) {
      return invalid_argument(
          where + " is far outside the mesh (" + std::to_string(nearest.distance) +
          " from the surface, bounding box diagonal " + std::to_string(diagonal) + ")");
    }
    if (joint.seed_faces[0] < 0) {
      joint.seed_faces = place_joint_near(*mesh, joint.rest_position, nearest).seed_faces;
    }
  }
  Result<StgmStructure> structure = build_stgm(skeleton, options.stiffness);
  if (!structure) return structure.error();

  Deformer d;
  d.mesh_ = std::move(mesh);
  d.topology_ = std::move(topology);
  d.skeleton_ = std::move(skeleton);
  d.options_ = options;
  d.structure_ = std::make_shared<const StgmStructure>(std::move(structure).value());
  d.solver_ = std::make_unique<StgmSolver>(d.structure_, options.solver);
  d.state_ = StgmState::rest(*d.structure_);
  d.pose_ = Pose::all_free(d.skeleton_);
  return d;
}

std::vector<WeightJoint> Deformer::weight_joints() const {
  // Each joint's smoothing scale is the mean length of its segments; degree-1 joints are limb
  // ends (core/src/smoothing_radius.h).
  std::vector<WeightJoint> joints;
  const std::vector<std::vector<std::int32_t>> incident = skeleton_.incident_segments();
  for (std::size_t k = 0; k < skeleton_.joints.size(); ++k) {
    const Joint& j = skeleton_.joints[k];
    double length = 0.0;
    for (std::int32_t s : incident[k]) {
      const Segment& seg = skeleton_.segments[static_cast<std::size_t>(s)];
      length += (skeleton_.joints[static_cast<std::size_t>(seg.a)].rest_position -
                 skeleton_.joints[static_cast<std::size_t>(seg.b)].rest_position)
                    .norm();
    }
    if (!incident[k].empty()) length /= static_cast<double>(incident[k].size());
    joints.push_back(
        {j.rest_position, j.alpha, j.beta, j.seed_faces, length, incident[k].size() == 1});
  }
  return joints;
}

double Deformer::segment_length() const {
  const double ls = skeleton_.mean_segment_length();
  return ls > 0 ? ls : 0.25 * bounding_box(*mesh_).diagonal();
}

Status Deformer::compute_weights(WeightOptions options) {
  Result<WeightResult> result =
      tp::compute_weights(*mesh_, *topology_, weight_joints(), segment_length(), options);
  if (!result) return result.error();
  return set_weights(std::move(result).value());
}

Status Deformer::set_weights(WeightResult weights) {
  const auto nv = static_cast<std::size_t>(mesh_->num_vertices());
  const SkinWeights& w = weights.weights;
  if (w.offsets.size() != nv + 1 || w.joint.size() != w.weight.size() ||
      static_cast<std::size_t>(w.offsets.back()) != w.joint.size()) {
    return invalid_argument("weights do not match the mesh");
  }
  for (std::int32_t j : w.joint) {
    if (j < 0 || static_cast<std::size_t>(j) >= skeleton_.joints.size()) {
      return invalid_argument("weights refer to a joint that does not exist");
    }
  }
  parametrization_ = parametrize(mesh_->positions, w, rest_frames());
  weights_ = std::move(weights);
  return Status::ok();
}

Status Deformer::set_pose(const Pose& pose) {
  if (Status s = validate_pose(pose, skeleton_); !s) return s;
  pose_ = pose;
  for (auto& target : pose_.targets) {
    if (target) target->rotation.normalize();
  }
  return Status::ok();
}

Status Deformer::apply(const PoseEdit& edit) {
  std::vector<JointState> current;
  current.reserve(skeleton_.joints.size());
  for (std::size_t j = 0; j < skeleton_.joints.size(); ++j) {
    current.push_back(joint_state(static_cast<std::int32_t>(j)));
  }
  Result<Pose> pose = edited_pose(pose_, edit, skeleton_, current);
  if (!pose.is_ok()) return pose.error();
  pose_ = std::move(pose).value();
  for (auto& target : pose_.targets) {
    if (target) target->rotation.normalize();
  }
  return Status::ok();
}

Result<Pose> Deformer::edited_pose(const Pose& base, const PoseEdit& edit, const Skeleton& skeleton,
                                   std::span<const JointState> current) {
  Pose pose = edit.replace ? Pose::all_free(skeleton) : base;
  pose.targets.resize(skeleton.joints.size());
  for (const JointEdit& in : edit.joints) {
    if (in.joint < 0 || static_cast<std::size_t>(in.joint) >= skeleton.joints.size()) {
      return invalid_argument("pose edit of joint " + std::to_string(in.joint) + ", skeleton has " +
                              std::to_string(skeleton.joints.size()));
    }
    const auto k = static_cast<std::size_t>(in.joint);
    if (!in.fixed) {
      pose.targets[k].reset();
      continue;
    }
    JointTarget target;
    if (k < base.targets.size() && base.targets[k] && !edit.replace) {
      target = *base.targets[k];
    } else if (k < current.size()) {
      target.position = current[k].position;
      target.rotation = current[k].rotation;
    } else {
      target.position = skeleton.joints[k].rest_position;
    }
    if (in.position) target.position = *in.position;
    if (in.rotation) target.rotation = *in.rotation;
    pose.targets[k] = target;
  }
  if (Status s = validate_pose(pose, skeleton); !s) return s;
  return pose;
}

namespace {

bool same_pose(const Pose& a, const Pose& b) {
  if (a.targets.size() != b.targets.size()) return false;
  for (std::size_t j = 0; j < a.targets.size(); ++j) {
    const auto &ta = a.targets[j], &tb = b.targets[j];
    if (ta.has_value() != tb.has_value()) return false;
    if (ta && (ta->position != tb->position || ta->rotation.coeffs() != tb->rotation.coeffs()))
      return false;
  }
  return true;
}

}  // namespace

StgmSolveReport Deformer::solve() {
  if (solved_for_ && same_pose(*solved_for_, pose_)) {
    StgmSolveReport report = last_report_;
    report.substeps = report.iterations = 0;
    report.solve_ms = 0.0;
    return report;
  }
  last_report_ = solver_->solve(state_, pose_);
  if (last_report_.converged) {
    solved_for_ = pose_;
  } else {
    solved_for_.reset();
  }
  return last_report_;
}

void Deformer::reset_state() {
  state_ = StgmState::rest(*structure_);
  solved_for_.reset();
}

DeformerSnapshot Deformer::snapshot() const {
  return {state_, solved_for_ ? *solved_for_ : pose_, solved_for_.has_value(), last_report_};
}

Status Deformer::restore_snapshot(const DeformerSnapshot& snapshot) {
  const StgmState& s = snapshot.state;
  if (s.hub_position.size() != structure_->hubs.size() ||
      s.hub_rotation.size() != structure_->hubs.size() ||
      s.interior.size() != static_cast<std::size_t>(structure_->num_interior)) {
    return invalid_argument("the snapshot is of another structure");
  }
  if (snapshot.solved) {
    if (Status v = validate_pose(snapshot.pose, skeleton_); !v) return v;
  }
  state_ = s;
  last_report_ = snapshot.report;
  solved_for_.reset();
  if (snapshot.solved) solved_for_ = snapshot.pose;
  return Status::ok();
}

JointState Deformer::joint_state(std::int32_t joint) const {
  const auto j = static_cast<std::size_t>(joint);
  return {state_.hub_position[j], state_.hub_rotation[j], pose_.targets[j].has_value()};
}

std::vector<JointFrame> Deformer::joint_frames() const {
  std::vector<JointFrame> frames;
  frames.reserve(structure_->hubs.size());
  for (std::size_t j = 0; j < structure_->hubs.size(); ++j) {
    const StgmHub& hub = structure_->hubs[j];
    const Eigen::Vector3d& p = state_.hub_position[j];
    const Eigen::Quaterniond& q = state_.hub_rotation[j];
    frames.push_back(joint_frame(p, p + q * (hub.rest_frame_end1 - hub.rest_center),
                                 p + q * (hub.rest_frame_end2 - hub.rest_center)));
  }
  return frames;
}

std::vector<JointFrame> Deformer::rest_frames() const {
  std::vector<JointFrame> frames;
  frames.reserve(structure_->hubs.size());
  for (const StgmHub& hub : structure_->hubs) {
    frames.push_back(joint_frame(hub.rest_center, hub.rest_frame_end1, hub.rest_frame_end2));
  }
  return frames;
}

void Deformer::deform(Positions& out) const {
  if (!parametrization_) {
    out = mesh_->positions;
    return;
  }
  restore(*parametrization_, joint_frames(), options_.blend, mesh_->positions, out);
}

}  // namespace tp
