// RiggedMesh: what `deform`, `weights` and `rig` start from: the mesh file, its skeleton (a .tgf
// file, the skin of a skinned .glb or a skeleton document) bound by a tp::Deformer, and the
// weights computed (Eqns. 3.1-3.3; on the document's painted regions, as the server does), with
// the times the binding and the weights took.
#pragma once

#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "command_line.h"
#include "tensepose/core/deformer.h"

namespace tp::cli {

struct RiggedMesh {
  std::shared_ptr<const Mesh> mesh;
  std::optional<Deformer> deformer;
  double weights_ms = 0, build_ms = 0;
};

// Reads MESH and --skeleton, applies --gamma, --stiffness, --blend and --smoothing; warns on
// stderr about joints that own no region. On failure `error` says why.
std::optional<RiggedMesh> open_rigged_mesh(const CommandLine& p, std::string& error);

// Names of the joints whose region is empty (weights.h, WeightResult::regionless_joints).
nlohmann::json regionless_names(const Deformer& d);

}  // namespace tp::cli
