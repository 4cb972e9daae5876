// `tensepose info`: what the loader made of a mesh file, as JSON (commands.h).
#include <cstdio>
#include <fstream>

#include "command_line.h"
#include "tensepose/bridge/load_report_json.h"
#include "tensepose/core/mesh_io.h"
#include "tensepose/core/mesh_topology.h"

namespace tp::cli {

int info(const Args& args) {
  const CommandLine p = parse(args, {});
  if (!p.error.empty()) return fail(p.error);
  Result<LoadedMesh> loaded = load_mesh_file(p.mesh);
  if (!loaded) return fail(loaded.error().message());  // names the file
  const Mesh& mesh = loaded->mesh;
  const MeshTopology topology = build_topology(mesh);
  const BoundingBox box = bounding_box(mesh);
  const LoadReport& r = loaded->report;
  const nlohmann::json report = {{"file", p.mesh},
                                 {"vertices", mesh.num_vertices()},
                                 {"faces", mesh.num_faces()},
                                 {"bbox",
                                  {{"min", {box.min.x(), box.min.y(), box.min.z()}},
                                   {"max", {box.max.x(), box.max.y(), box.max.z()}}}},
                                 {"diagonal", box.diagonal()},
                                 {"components", topology.num_components},
                                 {"boundary_edges", topology.boundary_edges},
                                 {"mean_edge_length", topology.mean_edge_length},
                                 {"area", topology.total_area},
                                 {"load_report", bridge::to_json(r)}};
  std::printf("%s\n", report.dump(2).c_str());
  return 0;
}

}  // namespace tp::cli
