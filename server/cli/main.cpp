// `tensepose`: the Skeleton TGM method on files, without a server.
#include <cstdio>
#include <string>

#include "commands.h"

namespace {

constexpr const char* kUsage =
    "usage:\n"
    "  tensepose deform MESH --skeleton S.json|S.tgf --pose P.json -o "
    "OUT.{obj,ply,off,stl,drc,glb}\n"
    "                   [--gamma G] [--stiffness C] [--blend linear|dq] [--stats]\n"
    "                   [--smoothing per-joint|global] [--joints-out J.json]\n"
    "  tensepose weights MESH --skeleton S.json|S.tgf -o W.csv [--gamma G]\n"
    "                   [--smoothing per-joint|global] [--stats]\n"
    "  tensepose rig MESH --skeleton S.json|S.tgf --pose P.json -o OUT.glb\n"
    "                [--gamma G] [--stiffness C] [--stats]   (P.json: a pose or an array of "
    "poses)\n"
    "  tensepose info MESH\n"
    "Meshes: obj, off, ply, stl, drc, glb, gltf. The output keeps the input's vertex order.\n"
    "--skeleton S.glb takes the skeleton of a skinned glTF binary (e.g. a rig).\n";

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fputs(kUsage, stderr);
    return 2;
  }
  const std::string command = argv[1];
  const tp::cli::Args args(argv + 2, argv + argc);
  if (command == "deform") return tp::cli::deform(args);
  if (command == "weights") return tp::cli::weights(args);
  if (command == "rig") return tp::cli::rig(args);
  if (command == "info") return tp::cli::info(args);
  if (command == "--help" || command == "-h" || command == "help") {
    std::fputs(kUsage, stdout);
    return 0;
  }
  std::fprintf(stderr, "tensepose: unknown command '%s'\n%s", command.c_str(), kUsage);
  return 2;
}
