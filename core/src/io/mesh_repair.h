// Load-time validation and repair: turns the polygon soup a file reader produced into a Mesh
// that the algorithms can trust, or refuses it with a Status saying what is wrong and where.
//
// Every reader (OpenMesh, Draco, glTF) only collects vertices and polygons in file order into a
// PolygonSoup; all checking happens here, once, the same way for every format. The decisions:
// refused: no vertices (kParseError: nothing was recognised) or no faces, non-finite coordinates,
// out-of-range indices, more than
//          LoadOptions::max_faces triangles, non-manifold edges that cutting cannot resolve;
// repaired (counted in the LoadReport): polygons fan-triangulated, faces with a repeated corner
//          or zero area removed, duplicate faces (same three vertices, any order) removed,
//          non-manifold edges cut and non-manifold vertices split into one copy per fan, the
//          copies appended after the input vertices;
// kept:    unreferenced vertices (counted).
#pragma once

#include <array>
#include <cstdint>
#include <initializer_list>
#include <vector>

#include "tensepose/core/mesh_io.h"

namespace tp::detail {

struct PolygonSoup {
  std::vector<std::array<double, 3>> positions;     // file order
  std::vector<std::int64_t> corners;                // vertex indices of all polygons, concatenated
  std::vector<std::int64_t> polygon_offsets = {0};  // #polygons+1 into corners
  std::int64_t unstored_triangles = 0;  // seen by a reader that stopped storing past max_faces

  void add_polygon(std::initializer_list<std::int64_t> polygon) {
    corners.insert(corners.end(), polygon);
    polygon_offsets.push_back(static_cast<std::int64_t>(corners.size()));
  }
  std::int64_t num_polygons() const {
    return static_cast<std::int64_t>(polygon_offsets.size()) - 1;
  }
};

Result<LoadedMesh> repair_polygon_soup(const PolygonSoup& soup, const LoadOptions& options);

}  // namespace tp::detail
