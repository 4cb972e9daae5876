// OBJ, OFF, PLY and STL through OpenMesh 9, without OpenMesh's mesh data structure.
//
// OpenMesh's readers talk to the data structure through a BaseImporter and its writers through a
// BaseExporter. Its own ImporterT builds a halfedge mesh and, on a non-manifold face, silently
// duplicates vertices, which would break the input vertex order. So the importer here only
// records vertices and polygons exactly as the reader reports them (file order) and the exporter
// serves the plain arrays (with an empty property kernel); repairs are mesh_repair's job. Reading
// is from memory: the bytes are copied into an std::istringstream and given to
// IOManager::read(istream, extension, ...). OpenMesh's readers parse coordinates into float32, so
// text is written with 9 significant digits (a float32 round trips exactly); PLY and STL are
// written binary (float32), OBJ and OFF as text. A binary STL is told from an ASCII one by its size
// (84 + 50 bytes per triangle), as the stream reader needs to be told. OpenMesh does not notice
// every truncation: the counts it reports are checked against the file's own header by
// mesh_file_checks.
#include <OpenMesh/Core/IO/IOManager.hh>
#include <OpenMesh/Core/IO/exporter/BaseExporter.hh>
#include <OpenMesh/Core/IO/importer/BaseImporter.hh>
#include <OpenMesh/Core/Mesh/BaseKernel.hh>
#include <OpenMesh/Core/System/omstream.hh>
#include <limits>
#include <optional>
#include <sstream>

#include "io/mesh_file_checks.h"
#include "io/mesh_io_formats.h"

namespace tp::detail {
namespace {

namespace om = OpenMesh;
namespace omio = OpenMesh::IO;

class SoupImporter final : public omio::BaseImporter {
 public:
  SoupImporter(PolygonSoup& soup, std::int64_t max_faces) : soup_(soup), max_faces_(max_faces) {}

  om::VertexHandle add_vertex(const om::Vec3f& p) override {
    return add_vertex(om::Vec3d(p[0], p[1], p[2]));
  }
  om::VertexHandle add_vertex(const om::Vec3d& p) override {
    soup_.positions.push_back({p[0], p[1], p[2]});
    return om::VertexHandle(static_cast<int>(soup_.positions.size()) - 1);
  }
  om::VertexHandle add_vertex() override { return add_vertex(om::Vec3d(0, 0, 0)); }
  // The PLY reader adds vertices first and sets their points afterwards.
  void set_point(om::VertexHandle v, const om::Vec3f& p) override {
    if (v.idx() >= 0 && static_cast<std::size_t>(v.idx()) < soup_.positions.size()) {
      soup_.positions[static_cast<std::size_t>(v.idx())] = {p[0], p[1], p[2]};
    }
  }
  om::FaceHandle add_face(const VHandles& corners) override {
    const auto triangles = static_cast<std::int64_t>(corners.size()) - 2;
    if (stored_triangles_ + triangles > max_faces_) {
      soup_.unstored_triangles += std::max<std::int64_t>(triangles, 0);
      return om::FaceHandle(faces_++);
    }
    stored_triangles_ += std::max<std::int64_t>(triangles, 0);
    for (const om::VertexHandle v : corners) soup_.corners.push_back(v.idx());
    soup_.polygon_offsets.push_back(static_cast<std::int64_t>(soup_.corners.size()));
    return om::FaceHandle(faces_++);
  }
  size_t n_vertices() const override { return soup_.positions.size(); }
  size_t n_faces() const override { return static_cast<size_t>(faces_); }
  std::int64_t polygons_seen() const { return faces_; }
  size_t n_edges() const override { return 0; }

  // Everything below is attribute or halfedge data that the posing engine does not use.
  om::HalfedgeHandle add_edge(om::VertexHandle, om::VertexHandle) override {
    return om::HalfedgeHandle();
  }
  om::FaceHandle add_face(om::HalfedgeHandle) override { return om::FaceHandle(); }
  void add_face_texcoords(om::FaceHandle, om::VertexHandle,
                          const std::vector<om::Vec2f>&) override {}
  void add_face_texcoords(om::FaceHandle, om::VertexHandle,
                          const std::vector<om::Vec3f>&) override {}
  void set_face_texindex(om::FaceHandle, int) override {}
  void set_halfedge(om::VertexHandle, om::HalfedgeHandle) override {}
  void set_normal(om::VertexHandle, const om::Vec3f&) override {}
  void set_normal(om::VertexHandle, const om::Vec3d&) override {}
  void set_color(om::VertexHandle, const om::Vec3uc&) override {}
  void set_color(om::VertexHandle, const om::Vec4uc&) override {}
  void set_color(om::VertexHandle, const om::Vec3f&) override {}
  void set_color(om::VertexHandle, const om::Vec4f&) override {}
  void set_texcoord(om::VertexHandle, const om::Vec2f&) override {}
  void set_status(om::VertexHandle, const om::Attributes::StatusInfo&) override {}
  void set_next(om::HalfedgeHandle, om::HalfedgeHandle) override {}
  void set_face(om::HalfedgeHandle, om::FaceHandle) override {}
  void request_face_texcoords2D() override {}
  void set_texcoord(om::HalfedgeHandle, const om::Vec2f&) override {}
  void set_texcoord(om::VertexHandle, const om::Vec3f&) override {}
  void set_texcoord(om::HalfedgeHandle, const om::Vec3f&) override {}
  void set_status(om::HalfedgeHandle, const om::Attributes::StatusInfo&) override {}
  void set_color(om::EdgeHandle, const om::Vec3uc&) override {}
  void set_color(om::EdgeHandle, const om::Vec4uc&) override {}
  void set_color(om::EdgeHandle, const om::Vec3f&) override {}
  void set_color(om::EdgeHandle, const om::Vec4f&) override {}
  void set_status(om::EdgeHandle, const om::Attributes::StatusInfo&) override {}
  void set_normal(om::FaceHandle, const om::Vec3f&) override {}
  void set_normal(om::FaceHandle, const om::Vec3d&) override {}
  void set_color(om::FaceHandle, const om::Vec3uc&) override {}
  void set_color(om::FaceHandle, const om::Vec4uc&) override {}
  void set_color(om::FaceHandle, const om::Vec3f&) override {}
  void set_color(om::FaceHandle, const om::Vec4f&) override {}
  void set_status(om::FaceHandle, const om::Attributes::StatusInfo&) override {}
  void add_texture_information(int, std::string) override {}

 private:
  PolygonSoup& soup_;
  std::int64_t max_faces_;
  std::int64_t stored_triangles_ = 0;
  int faces_ = 0;
};

class ArrayExporter final : public omio::BaseExporter {
 public:
  ArrayExporter(const Mesh& mesh, const Positions& positions)
      : faces_(mesh.faces), positions_(positions) {}

  om::Vec3f point(om::VertexHandle v) const override { return om::Vec3f(pointd(v)); }
  om::Vec3d pointd(om::VertexHandle v) const override {
    return {positions_(v.idx(), 0), positions_(v.idx(), 1), positions_(v.idx(), 2)};
  }
  bool is_point_double() const override { return true; }
  unsigned int get_vhandles(om::FaceHandle f, std::vector<om::VertexHandle>& out) const override {
    out.clear();
    for (int k = 0; k < 3; ++k) out.emplace_back(faces_(f.idx(), k));
    return 3;
  }
  size_t n_vertices() const override { return static_cast<size_t>(positions_.rows()); }
  size_t n_faces() const override { return static_cast<size_t>(faces_.rows()); }
  size_t n_edges() const override { return 0; }
  bool is_triangle_mesh() const override { return true; }
  // The PLY writer looks for custom properties in the kernel: an empty one has none.
  const om::BaseKernel* kernel() override { return &no_properties_; }

  // Attributes and halfedges: none are written.
  om::Vec3f normal(om::VertexHandle) const override { return {0, 0, 0}; }
  om::Vec3d normald(om::VertexHandle) const override { return {0, 0, 0}; }
  bool is_normal_double() const override { return false; }
  om::Vec3uc color(om::VertexHandle) const override { return {0, 0, 0}; }
  om::Vec4uc colorA(om::VertexHandle) const override { return {0, 0, 0, 0}; }
  om::Vec3ui colori(om::VertexHandle) const override { return {0, 0, 0}; }
  om::Vec4ui colorAi(om::VertexHandle) const override { return {0, 0, 0, 0}; }
  om::Vec3f colorf(om::VertexHandle) const override { return {0, 0, 0}; }
  om::Vec4f colorAf(om::VertexHandle) const override { return {0, 0, 0, 0}; }
  om::Vec2f texcoord(om::VertexHandle) const override { return {0, 0}; }
  om::Vec2f texcoord(om::HalfedgeHandle) const override { return {0, 0}; }
  om::Attributes::StatusInfo status(om::VertexHandle) const override {
    return om::Attributes::StatusInfo();
  }
  om::HalfedgeHandle getHeh(om::FaceHandle, om::VertexHandle) const override {
    return om::HalfedgeHandle();
  }
  unsigned int get_face_texcoords(std::vector<om::Vec2f>&) const override { return 0; }
  om::Vec3f normal(om::FaceHandle) const override { return {0, 0, 0}; }
  om::Vec3d normald(om::FaceHandle) const override { return {0, 0, 0}; }
  om::Vec3uc color(om::FaceHandle) const override { return {0, 0, 0}; }
  om::Vec4uc colorA(om::FaceHandle) const override { return {0, 0, 0, 0}; }
  om::Vec3ui colori(om::FaceHandle) const override { return {0, 0, 0}; }
  om::Vec4ui colorAi(om::FaceHandle) const override { return {0, 0, 0, 0}; }
  om::Vec3f colorf(om::FaceHandle) const override { return {0, 0, 0}; }
  om::Vec4f colorAf(om::FaceHandle) const override { return {0, 0, 0, 0}; }
  om::Attributes::StatusInfo status(om::FaceHandle) const override {
    return om::Attributes::StatusInfo();
  }
  om::Vec3uc color(om::EdgeHandle) const override { return {0, 0, 0}; }
  om::Vec4uc colorA(om::EdgeHandle) const override { return {0, 0, 0, 0}; }
  om::Vec3ui colori(om::EdgeHandle) const override { return {0, 0, 0}; }
  om::Vec4ui colorAi(om::EdgeHandle) const override { return {0, 0, 0, 0}; }
  om::Vec3f colorf(om::EdgeHandle) const override { return {0, 0, 0}; }
  om::Vec4f colorAf(om::EdgeHandle) const override { return {0, 0, 0, 0}; }
  om::Attributes::StatusInfo status(om::EdgeHandle) const override {
    return om::Attributes::StatusInfo();
  }
  int get_halfedge_id(om::VertexHandle) override { return -1; }
  int get_halfedge_id(om::FaceHandle) override { return -1; }
  int get_next_halfedge_id(om::HalfedgeHandle) override { return -1; }
  int get_to_vertex_id(om::HalfedgeHandle) override { return -1; }
  int get_face_id(om::HalfedgeHandle) override { return -1; }
  om::Attributes::StatusInfo status(om::HalfedgeHandle) const override {
    return om::Attributes::StatusInfo();
  }

 private:
  const Faces& faces_;
  const Positions& positions_;
  om::BaseKernel no_properties_;
};

std::string extension(MeshFormat format) { return std::string(".") + mesh_format_name(format); }

// OpenMesh logs progress ("[OBJWriter] : write file") to stdout and problems to stderr; ours
// are reported through Status, and stdout belongs to the command-line tool's output.
void silence_openmesh() {
  static const bool silenced = [] {
    omlog().disable();
    omout().disable();
    omerr().disable();
    return true;
  }();
  (void)silenced;
}

}  // namespace

Result<PolygonSoup> read_openmesh(std::span<const std::uint8_t> bytes, MeshFormat format,
                                  const LoadOptions& options) {
  // OpenMesh's readers trust their input (they abort, crash or loop on malformed files):
  // the bytes are checked first, and what OFF and PLY headers declare is compared with what
  // the reader read.
  std::optional<DeclaredCounts> declared;
  if (format == MeshFormat::kObj) {
    if (Status ok = check_obj(bytes); !ok) return ok;
  }
  if (format == MeshFormat::kOff || format == MeshFormat::kPly) {
    Result<DeclaredCounts> counts =
        format == MeshFormat::kOff ? check_off(bytes) : check_ply(bytes);
    if (!counts) return counts.error();
    declared = *counts;
  }
  silence_openmesh();
  std::istringstream in(std::string(bytes.begin(), bytes.end()), std::ios::binary);
  PolygonSoup soup;
  SoupImporter importer(soup, options.max_faces);
  omio::Options read_options;
  if (format == MeshFormat::kStl && is_binary_stl(bytes)) read_options += omio::Options::Binary;
  if (!omio::IOManager().read(in, extension(format), importer, read_options)) {
    return parse_error(std::string("could not parse the ") + mesh_format_name(format) + " data (" +
                       std::to_string(bytes.size()) + " bytes)");
  }
  if (declared) {
    if (Status ok = check_counts_read(format == MeshFormat::kOff ? "OFF" : "PLY", *declared,
                                      static_cast<std::int64_t>(soup.positions.size()),
                                      importer.polygons_seen());
        !ok) {
      return ok;
    }
  }
  return soup;
}

Result<Bytes> write_openmesh(const Mesh& mesh, const Positions& positions, MeshFormat format) {
  silence_openmesh();
  ArrayExporter exporter(mesh, positions);
  omio::Options write_options;
  if (format == MeshFormat::kPly || format == MeshFormat::kStl)
    write_options += omio::Options::Binary;
  std::ostringstream out(std::ios::binary);
  if (!omio::IOManager().write(out, extension(format), exporter, write_options,
                               std::numeric_limits<float>::max_digits10)) {
    return Status(StatusCode::kInternal, std::string("OpenMesh could not write the ") +
                                             mesh_format_name(format) + " data");
  }
  const std::string text = std::move(out).str();
  return Bytes(text.begin(), text.end());
}

}  // namespace tp::detail
