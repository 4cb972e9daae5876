// repair_polygon_soup: the validation and repair pipeline described in mesh_repair.h, in order:
// vertices finite -> indices in range -> face limit -> fan triangulation -> degenerate faces ->
// duplicate faces -> non-manifold cut/split -> statistics (unreferenced, components, boundary).
#include "io/mesh_repair.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>
#include <utility>

#include "mesh/edge_table.h"
#include "tensepose/core/mesh_topology.h"

namespace tp::detail {
namespace {

// A face counts as zero-area when the sine of its largest angle is below this (floating-point
// noise on collinear or coincident corners is around 1e-16).
constexpr double kZeroAreaRelative = 1e-12;

std::string plural(std::int64_t n, const std::string& noun, const std::string& nouns = "") {
  return std::to_string(n) + " " + (n == 1 ? noun : (nouns.empty() ? noun + "s" : nouns));
}

bool zero_area(const Positions& p, std::int32_t a, std::int32_t b, std::int32_t c) {
  const Eigen::Vector3d ab = p.row(b) - p.row(a);
  const Eigen::Vector3d ac = p.row(c) - p.row(a);
  const Eigen::Vector3d bc = p.row(c) - p.row(b);
  const double longest2 = std::max({ab.squaredNorm(), ac.squaredNorm(), bc.squaredNorm()});
  return ab.cross(ac).norm() <= kZeroAreaRelative * longest2;
}

std::int64_t find_root(std::vector<std::int64_t>& parent, std::int64_t x) {
  while (parent[static_cast<std::size_t>(x)] != x) {
    const std::int64_t up = parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(x)])];
    parent[static_cast<std::size_t>(x)] = up;
    x = up;
  }
  return x;
}

// Corner of face f (0..2) that holds vertex v.
int corner_of(const Faces& faces, Eigen::Index f, std::int32_t v) {
  return faces(f, 0) == v ? 0 : (faces(f, 1) == v ? 1 : 2);
}

std::int64_t count_nonmanifold_edges(const EdgeTable& edges) {
  std::int64_t n = 0;
  for (std::int64_t e = 0; e < edges.num_edges(); ++e) n += edges.multiplicity(e) > 2 ? 1 : 0;
  return n;
}

// Cuts the mesh along its non-manifold edges and gives every fan of faces around a vertex its
// own vertex: corners of two faces are joined when the faces share a manifold edge (exactly two
// faces) at that vertex. The first fan met in face order keeps the input vertex; the others get
// copies appended to `positions`. Returns the number of copies; counts split input vertices.
std::int64_t split_nonmanifold(Positions& positions, Faces& faces, const EdgeTable& edges,
                               std::int64_t& split_vertices) {
  const auto num_corners = static_cast<std::int64_t>(faces.rows()) * 3;
  std::vector<std::int64_t> parent(static_cast<std::size_t>(num_corners));
  std::iota(parent.begin(), parent.end(), 0);
  for (std::int64_t e = 0; e < edges.num_edges(); ++e) {
    if (edges.multiplicity(e) != 2) continue;
    const std::int64_t s = edges.sides[static_cast<std::size_t>(edges.side_offsets[e])];
    const std::int64_t t = edges.sides[static_cast<std::size_t>(edges.side_offsets[e]) + 1];
    for (const std::int32_t v :
         {edges.v0[static_cast<std::size_t>(e)], edges.v1[static_cast<std::size_t>(e)]}) {
      const std::int64_t cs = 3 * (s / 3) + corner_of(faces, s / 3, v);
      const std::int64_t ct = 3 * (t / 3) + corner_of(faces, t / 3, v);
      parent[static_cast<std::size_t>(find_root(parent, cs))] = find_root(parent, ct);
    }
  }

  const Eigen::Index input_vertices = positions.rows();
  std::vector<std::int32_t> vertex_of_fan(static_cast<std::size_t>(num_corners), -1);
  std::vector<char> claimed(static_cast<std::size_t>(input_vertices), 0);
  std::vector<char> was_split(static_cast<std::size_t>(input_vertices), 0);
  std::vector<std::int32_t> copy_source;
  for (std::int64_t c = 0; c < num_corners; ++c) {
    const auto f = static_cast<Eigen::Index>(c / 3);
    const auto k = static_cast<Eigen::Index>(c % 3);
    const std::int32_t v = faces(f, k);
    const auto fan = static_cast<std::size_t>(find_root(parent, c));
    if (vertex_of_fan[fan] < 0) {
      if (!claimed[static_cast<std::size_t>(v)]) {
        claimed[static_cast<std::size_t>(v)] = 1;
        vertex_of_fan[fan] = v;
      } else {
        vertex_of_fan[fan] = static_cast<std::int32_t>(input_vertices) +
                             static_cast<std::int32_t>(copy_source.size());
        copy_source.push_back(v);
        split_vertices += was_split[static_cast<std::size_t>(v)] ? 0 : 1;
        was_split[static_cast<std::size_t>(v)] = 1;
      }
    }
    faces(f, k) = vertex_of_fan[fan];
  }
  if (!copy_source.empty()) {
    positions.conservativeResize(input_vertices + static_cast<Eigen::Index>(copy_source.size()),
                                 Eigen::NoChange);
    for (std::size_t i = 0; i < copy_source.size(); ++i) {
      positions.row(input_vertices + static_cast<Eigen::Index>(i)) = positions.row(copy_source[i]);
    }
  }
  return static_cast<std::int64_t>(copy_source.size());
}

// Removes faces with the same three vertices (in any order) as an earlier face.
void remove_duplicate_faces(Faces& faces, std::int64_t& removed) {
  std::vector<std::pair<std::array<std::int32_t, 3>, Eigen::Index>> sorted;
  sorted.reserve(static_cast<std::size_t>(faces.rows()));
  for (Eigen::Index f = 0; f < faces.rows(); ++f) {
    std::array<std::int32_t, 3> v = {faces(f, 0), faces(f, 1), faces(f, 2)};
    std::sort(v.begin(), v.end());
    sorted.emplace_back(v, f);
  }
  std::sort(sorted.begin(), sorted.end());
  std::vector<char> duplicate(static_cast<std::size_t>(faces.rows()), 0);
  for (std::size_t i = 1; i < sorted.size(); ++i) {
    if (sorted[i].first == sorted[i - 1].first)
      duplicate[static_cast<std::size_t>(sorted[i].second)] = 1;
  }
  Eigen::Index kept = 0;
  for (Eigen::Index f = 0; f < faces.rows(); ++f) {
    if (duplicate[static_cast<std::size_t>(f)]) continue;
    faces.row(kept++) = faces.row(f);
  }
  removed = faces.rows() - kept;
  faces.conservativeResize(kept, Eigen::NoChange);
}

}  // namespace

namespace {

// The soup's vertices are finite, its corners name vertices, and its fan triangles fit
// `max_faces`; returns that triangle count (kParseError, kLimitExceeded, kInvalidArgument).
Result<std::int64_t> check_soup(const PolygonSoup& soup, const LoadOptions& options) {
  const auto num_vertices = static_cast<std::int64_t>(soup.positions.size());
  if (num_vertices == 0) {
    return parse_error("no vertices found: the data is empty or not a mesh file of this format");
  }
  if (num_vertices > std::numeric_limits<std::int32_t>::max()) {
    return limit_exceeded("the mesh has " + std::to_string(num_vertices) +
                          " vertices, more than 32-bit indices can address");
  }
  for (std::int64_t v = 0; v < num_vertices; ++v) {
    const auto& p = soup.positions[static_cast<std::size_t>(v)];
    if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2])) {
      return invalid_argument("vertex " + std::to_string(v) +
                              " (0-based) has a non-finite coordinate (" + std::to_string(p[0]) +
                              ", " + std::to_string(p[1]) + ", " + std::to_string(p[2]) + ")");
    }
  }
  std::int64_t triangles = soup.unstored_triangles;
  for (std::int64_t i = 0; i < soup.num_polygons(); ++i) {
    const std::int64_t begin = soup.polygon_offsets[static_cast<std::size_t>(i)];
    const std::int64_t end = soup.polygon_offsets[static_cast<std::size_t>(i) + 1];
    for (std::int64_t c = begin; c < end; ++c) {
      const std::int64_t v = soup.corners[static_cast<std::size_t>(c)];
      if (v < 0 || v >= num_vertices) {
        return invalid_argument("face " + std::to_string(i) + " (0-based) refers to vertex " +
                                std::to_string(v) + ", but the mesh has " +
                                plural(num_vertices, "vertex", "vertices") + " (valid: 0.." +
                                std::to_string(num_vertices - 1) + ")");
      }
    }
    triangles += std::max<std::int64_t>(end - begin - 2, 0);
  }
  if (triangles > options.max_faces) {
    return limit_exceeded("the mesh has " + plural(triangles, "triangle") + ", more than the " +
                          std::to_string(options.max_faces) + " allowed");
  }
  return triangles;
}

// Fan triangulation of every polygon into `mesh.faces` (sized for `triangles`), dropping
// repeated-corner and zero-area triangles on the way.
void triangulate(const PolygonSoup& soup, std::int64_t triangles, Mesh& mesh, LoadReport& report) {
  mesh.faces.resize(static_cast<Eigen::Index>(triangles), 3);
  Eigen::Index kept = 0;
  const auto corner = [&soup](std::int64_t c) {
    return static_cast<std::int32_t>(soup.corners[static_cast<std::size_t>(c)]);
  };
  for (std::int64_t i = 0; i < soup.num_polygons(); ++i) {
    const std::int64_t begin = soup.polygon_offsets[static_cast<std::size_t>(i)];
    const std::int64_t end = soup.polygon_offsets[static_cast<std::size_t>(i) + 1];
    if (end - begin < 3) {
      ++report.degenerate_faces_removed;
      continue;
    }
    if (end - begin > 3) ++report.triangulated_polygons;
    for (std::int64_t c = begin + 1; c + 1 < end; ++c) {
      const std::int32_t a = corner(begin);
      const std::int32_t b = corner(c);
      const std::int32_t d = corner(c + 1);
      if (a == b || b == d || a == d || zero_area(mesh.positions, a, b, d)) {
        ++report.degenerate_faces_removed;
        continue;
      }
      mesh.faces.row(kept++) << a, b, d;
    }
  }
  mesh.faces.conservativeResize(kept, Eigen::NoChange);
}

// One line per repair the report counts.
void add_notes(LoadReport& report, std::int64_t nonmanifold_edges, std::int64_t split_vertices) {
  if (report.triangulated_polygons > 0) {
    report.notes.push_back(plural(report.triangulated_polygons, "polygon") +
                           " with more than three corners split into triangles (fan).");
  }
  if (report.degenerate_faces_removed > 0) {
    report.notes.push_back(plural(report.degenerate_faces_removed, "degenerate face") +
                           " (repeated corner or zero area) removed.");
  }
  if (report.duplicate_faces_removed > 0) {
    report.notes.push_back(plural(report.duplicate_faces_removed, "duplicate face") + " removed.");
  }
  if (nonmanifold_edges > 0) {
    report.notes.push_back(plural(nonmanifold_edges, "non-manifold edge") +
                           " (more than two faces) cut open.");
  }
  if (report.nonmanifold_vertices_split > 0) {
    report.notes.push_back(
        plural(split_vertices, "non-manifold vertex", "non-manifold vertices") +
        " split: " + plural(report.nonmanifold_vertices_split, "copy", "copies") +
        " appended after the input vertices.");
  }
  if (report.unreferenced_vertices > 0) {
    report.notes.push_back(
        plural(report.unreferenced_vertices, "unreferenced vertex", "unreferenced vertices") +
        " kept (ignored by the algorithms).");
  }
}

}  // namespace

Result<LoadedMesh> repair_polygon_soup(const PolygonSoup& soup, const LoadOptions& options) {
  LoadedMesh out;
  LoadReport& report = out.report;
  const auto num_vertices = static_cast<std::int64_t>(soup.positions.size());
  report.input_vertices = num_vertices;
  Result<std::int64_t> triangles = check_soup(soup, options);
  if (!triangles) return triangles.error();
  report.input_faces = *triangles;
  if (*triangles == 0) return invalid_argument("the mesh has no faces");

  Mesh& mesh = out.mesh;
  mesh.positions.resize(static_cast<Eigen::Index>(num_vertices), 3);
  for (std::int64_t v = 0; v < num_vertices; ++v) {
    const auto& p = soup.positions[static_cast<std::size_t>(v)];
    mesh.positions.row(static_cast<Eigen::Index>(v)) << p[0], p[1], p[2];
  }
  triangulate(soup, *triangles, mesh, report);
  remove_duplicate_faces(mesh.faces, report.duplicate_faces_removed);
  if (mesh.faces.rows() == 0) {
    return invalid_argument("the mesh has no faces left after removing " +
                            plural(report.degenerate_faces_removed, "degenerate face"));
  }

  const EdgeTable edges = build_edge_table(mesh.faces, mesh.positions.rows());
  const std::int64_t nonmanifold_edges = count_nonmanifold_edges(edges);
  std::int64_t split_vertices = 0;
  report.nonmanifold_vertices_split =
      split_nonmanifold(mesh.positions, mesh.faces, edges, split_vertices);
  if (nonmanifold_edges > 0 &&
      count_nonmanifold_edges(build_edge_table(mesh.faces, mesh.positions.rows())) > 0) {
    return invalid_argument("the mesh has " + plural(nonmanifold_edges, "non-manifold edge") +
                            " (more than two faces on an edge) that cutting cannot resolve");
  }

  const MeshTopology topo = build_topology(mesh);
  for (const std::int32_t c : topo.component) report.unreferenced_vertices += c < 0 ? 1 : 0;
  report.components = topo.num_components;
  report.boundary_edges = topo.boundary_edges;
  add_notes(report, nonmanifold_edges, split_vertices);
  return out;
}

}  // namespace tp::detail
