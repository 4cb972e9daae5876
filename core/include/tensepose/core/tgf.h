// TGF: libigl's plain-text skeleton graph ("../shared/meshes/*.tgf").
//
//   1 x y z [more columns ignored]     one line per joint (1-based index first)
//   #                                  separator
//   1 2 [more columns ignored]          one line per bone: two 1-based joint indices
//   #                                  optional end marker (what follows is ignored)
//
// Joints are named "j1", "j2", ... after their index; bones become segments.
#pragma once

#include <string>
#include <string_view>

#include "tensepose/core/skeleton.h"
#include "tensepose/core/status.h"

namespace tp {

Result<Skeleton> parse_tgf(std::string_view text);
Result<Skeleton> load_tgf_file(const std::string& path);

}  // namespace tp
