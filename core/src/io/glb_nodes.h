// A glTF node's local transform (glTF 2.0 section 3.5.3), for the mesh walk (which places each
// mesh by its node's world matrix) and the rig reader (which takes joints' rest positions from
// theirs).
#pragma once

#include <Eigen/Core>
#include <string>

#include "io/json_reader.h"
#include "tensepose/core/status.h"

namespace tp::detail {

// The node's "matrix" (16 numbers, column-major), else T * R * S from its "translation",
// "rotation" (a quaternion x, y, z, w, normalised here) and "scale", each the identity when
// absent; kParseError naming `what` for a member that is not the right count of numbers.
Result<Eigen::Matrix4d> local_matrix(const JsonValue& node, const std::string& what);

}  // namespace tp::detail
