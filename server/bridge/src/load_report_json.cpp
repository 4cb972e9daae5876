// LoadReport -> JSON (see load_report_json.h).
#include "tensepose/bridge/load_report_json.h"

namespace tp::bridge {

nlohmann::json to_json(const LoadReport& r) {
  return {{"input_vertices", r.input_vertices},
          {"input_faces", r.input_faces},
          {"triangulated_polygons", r.triangulated_polygons},
          {"degenerate_faces_removed", r.degenerate_faces_removed},
          {"duplicate_faces_removed", r.duplicate_faces_removed},
          {"nonmanifold_vertices_split", r.nonmanifold_vertices_split},
          {"unreferenced_vertices", r.unreferenced_vertices},
          {"components", r.components},
          {"boundary_edges", r.boundary_edges},
          {"notes", r.notes}};
}

}  // namespace tp::bridge
