// The mesh load report (core mesh_io.h) as JSON: what `tensepose info` prints and what
// POST /sessions returns as `load_report`, so both say the same with the same names.
#pragma once

#include <nlohmann/json.hpp>

#include "tensepose/core/mesh_io.h"

namespace tp::bridge {

nlohmann::json to_json(const LoadReport& report);

}  // namespace tp::bridge
