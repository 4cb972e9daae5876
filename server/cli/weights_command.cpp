// `tensepose weights`: the skinning weights as vertex,joint,weight CSV (commands.h).
#include <cstdio>
#include <fstream>

#include "command_line.h"
#include "rigged_mesh.h"

namespace tp::cli {

int weights(const Args& args) {
  const CommandLine p = parse(args, {"--skeleton", "--output", "--gamma", "--smoothing"});
  if (!p.error.empty()) return fail(p.error);
  if (!p.options.count("--output")) return fail("missing -o W.csv");
  std::string error;
  std::optional<RiggedMesh> s = open_rigged_mesh(p, error);
  if (!s) return fail(error);
  const std::string out_path = p.options.at("--output");
  std::ofstream out(out_path);
  if (!out) return fail("cannot write " + out_path);
  const SkinWeights& w = s->deformer->weights()->weights;
  const Skeleton& skeleton = s->deformer->skeleton();
  out << "vertex,joint,weight\n";
  char number_text[32];
  for (std::size_t v = 0; v + 1 < w.offsets.size(); ++v) {
    for (auto e = static_cast<std::size_t>(w.offsets[v]);
         e < static_cast<std::size_t>(w.offsets[v + 1]); ++e) {
      std::snprintf(number_text, sizeof number_text, "%.9g", w.weight[e]);
      out << v << ',' << skeleton.joints[static_cast<std::size_t>(w.joint[e])].name << ','
          << number_text << '\n';
    }
  }
  if (!out) return fail("error writing " + out_path);
  if (p.stats) {
    const nlohmann::json stats = {{"vertices", s->deformer->mesh().num_vertices()},
                                  {"faces", s->deformer->mesh().num_faces()},
                                  {"weights_ms", s->weights_ms},
                                  {"nonzeros", w.nonzeros()},
                                  {"regionless_joints", regionless_names(*s->deformer)}};
    std::printf("%s\n", stats.dump().c_str());
  }
  return 0;
}

}  // namespace tp::cli
