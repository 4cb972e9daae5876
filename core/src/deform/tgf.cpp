// TGF skeleton reader (see tgf.h).
#include "tensepose/core/tgf.h"

#include <fstream>
#include <sstream>

namespace tp {

Result<Skeleton> parse_tgf(std::string_view text) {
  Skeleton skeleton;
  std::istringstream in{std::string(text)};
  std::string line;
  bool bones = false;
  int line_number = 0;
  while (std::getline(in, line)) {
    ++line_number;
    const std::string where = "TGF line " + std::to_string(line_number);
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    if (line.find('#') != std::string::npos) {
      if (bones) break;  // libigl writes a closing '#' after the bones
      bones = true;
      continue;
    }
    std::istringstream fields(line);
    if (!bones) {
      long index = 0;
      double x = 0, y = 0, z = 0;
      if (!(fields >> index >> x >> y >> z)) return parse_error(where + ": expected 'index x y z'");
      if (index != static_cast<long>(skeleton.joints.size()) + 1) {
        return parse_error(where + ": joint indices must run 1, 2, 3, ...");
      }
      Joint joint;
      joint.name = "j";
      joint.name += std::to_string(index);
      joint.rest_position = {x, y, z};
      skeleton.joints.push_back(joint);
    } else {
      long a = 0, b = 0;
      if (!(fields >> a >> b)) return parse_error(where + ": expected two joint indices");
      const auto n = static_cast<long>(skeleton.joints.size());
      if (a < 1 || a > n || b < 1 || b > n)
        return parse_error(where + ": joint index out of range");
      skeleton.segments.push_back(
          {static_cast<std::int32_t>(a - 1), static_cast<std::int32_t>(b - 1)});
    }
  }
  if (skeleton.joints.empty()) return parse_error("TGF: no joints");
  if (Status s = validate_skeleton(skeleton); !s) return s;
  return skeleton;
}

Result<Skeleton> load_tgf_file(const std::string& path) {
  std::ifstream file(path, std::ios::binary);
  if (!file) return not_found("cannot open " + path);
  std::ostringstream text;
  text << file.rdbuf();
  return parse_tgf(text.str());
}

}  // namespace tp
