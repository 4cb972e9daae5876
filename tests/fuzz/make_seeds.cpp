// Writes the seed corpora of the fuzz targets (tests/fuzz/run.sh calls it): small meshes of each
// upload format written by our own save_mesh_bytes (a tiny bar and a tetrahedron), and sample
// documents built with the protocol's own to_json, codec 4 frames our FrameEncoder writes of the
// session of frame_scene.h and skin bases our encode_skin_basis writes.
//   make_seeds OUT_DIR   -> OUT_DIR/<target>/<name>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "frame_scene.h"
#include "tensepose/core/mesh_io.h"
#include "tensepose/core/shapes.h"
#include "tensepose/protocol/mesh_codec.h"
#include "tensepose/protocol/session_doc.h"

namespace fs = std::filesystem;

static void put(const fs::path& dir, const std::string& name, const std::string& bytes) {
  fs::create_directories(dir);
  std::ofstream(dir / name, std::ios::binary) << bytes;
}

int main(int argc, char** argv) {
  if (argc != 2) return std::fprintf(stderr, "usage: make_seeds OUT_DIR\n"), 2;
  const fs::path out = argv[1];
  tp::BarOptions bo;
  bo.rings = 3;
  bo.sides = 4;
  bo.skeleton_segments = 2;
  tp::Mesh bar = tp::make_bar(bo).mesh;
  tp::Mesh tet;
  tet.positions.resize(4, 3);
  tet.positions << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1;
  tet.faces.resize(4, 3);
  tet.faces << 0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3;
  const std::pair<const char*, tp::MeshFormat> formats[] = {
      {"obj", tp::MeshFormat::kObj},  {"off", tp::MeshFormat::kOff}, {"ply", tp::MeshFormat::kPly},
      {"stl", tp::MeshFormat::kStl},  {"drc", tp::MeshFormat::kDrc}, {"glb", tp::MeshFormat::kGlb},
      {"gltf", tp::MeshFormat::kGltf}};
  for (auto [name, format] : formats) {
    int n = 0;
    for (const tp::Mesh* m : {&bar, &tet}) {
      auto bytes = tp::save_mesh_bytes(*m, m->positions, format);
      if (!bytes)
        return std::fprintf(stderr, "save %s: %s\n", name, bytes.error().message().c_str()), 1;
      put(out / (std::string("mesh_") + name), "seed" + std::to_string(n++),
          std::string(bytes.value().begin(), bytes.value().end()));
    }
  }
  // Hand-written variants the writers never produce: quads, comments, texture/normal indices.
  put(out / "mesh_obj", "quad",
      "# quad\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nvt 0 0\nvn 0 0 1\nf 1/1/1 2/1/1 3/1/1 "
      "4/1/1\nf 1 2 5\nf -1 -2 -3\n");
  put(out / "mesh_off", "quad",
      "OFF\n# c\n5 3 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n0 0 1\n4 0 1 2 3\n3 0 1 4\n3 1 2 4\n");
  put(out / "mesh_ply", "ascii",
      "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float "
      "z\nelement face 4\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 "
      "0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n");
  put(out / "mesh_stl", "ascii",
      "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 "
      "0\nendloop\nendfacet\nendsolid t\n");

  const std::string skel =
      R"({"joints":[{"id":"hip","position":[0,1,0],"alpha":1.0,"beta":1.0},)"
      R"({"id":"knee","ray":{"origin":[0,0.5,5],"direction":[0,0,-1]}},)"
      R"({"id":"foot","position":[0,0.05,0.1],"seed_faces":[812,-1]}],)"
      R"("segments":[["hip","knee"],["knee","foot"]],"stiffness":1.0,"gamma":1.5})";
  put(out / "skeleton", "doc", skel);
  put(out / "skeleton", "min", R"({"joints":[{"id":"a","position":[0,0,0]}],"segments":[]})");
  const std::string pose =
      R"({"joints":[{"id":"hip","fixed":true},{"id":"knee","fixed":true,"position":[0.1,0.5,0],)"
      R"("rotation":[0,0,0.3826834,0.9238795]},{"id":"foot","fixed":false}],"replace":false})";
  put(out / "pose", "doc", pose);
  put(out / "pose", "replace", R"({"joints":[],"replace":true})");
  put(out / "ws_message", "hello", R"({"type":"hello","protocol":5})");
  put(out / "ws_message", "pose", R"({"type":"pose","seq":17,"pose":)" + pose + "}");
  put(out / "ws_message", "bad",
      R"({"type":"pose","seq":4294967296,"pose":{"joints":[{"id":"x","position":[1e308,0,0]}]}})");
  put(out / "requests", "pick", R"({"origin":[0,0,5],"direction":[0,0,-1]})");
  put(out / "requests", "weights",
      R"({"gamma":1.5,"joints":[{"id":"knee","alpha":1.2,"beta":0.8}]})");
  put(out / "requests", "sample", R"({"sample":"bar"})");
  put(out / "requests", "error",
      R"({"error":{"code":"invalid_field","message":"m","path":"/joints/3/position/1"}})");

  std::vector<double> xyz(tet.positions.data(), tet.positions.data() + tet.positions.size());
  std::vector<std::int32_t> faces(tet.faces.data(), tet.faces.data() + tet.faces.size());
  tp::protocol::SessionDoc doc;
  doc.mesh_drc = tp::protocol::encode_draco_mesh(xyz, faces, nullptr);
  doc.skeleton = tp::protocol::skeleton_from_json(nlohmann::json::parse(skel)).value();
  doc.pose = tp::protocol::pose_from_json(nlohmann::json::parse(pose)).value();
  doc.weights = true;
  put(out / "session", "doc", tp::protocol::to_json(doc).dump());
  doc.skeleton.reset();
  doc.pose = {};
  doc.weights = false;
  put(out / "session", "bare", tp::protocol::to_json(doc).dump());

  const auto bin = [](const std::vector<std::uint8_t>& b) {
    return std::string(b.begin(), b.end());
  };
  const tp::fuzz::FrameScene scene = tp::fuzz::make_frame_scene();
  tp::protocol::FrameEncoder encoder(scene.grid, scene.basis);
  put(out / "frame", "predicted",
      bin(encoder.encode(7, 3, scene.posed, scene.joints, &scene.skin)));
  put(out / "frame", "unpredicted", bin(encoder.encode(8, 3, scene.posed, scene.joints)));
  put(out / "frame", "rest", bin(encoder.encode(1, 1, scene.xyz)));
  put(out / "skin", "scene", bin(tp::protocol::encode_skin_basis(scene.skin)));
  // 300 joints (u16 indices), rows of 0 to 9 influences (cut to kSkinInfluences).
  std::vector<std::int32_t> offsets{0}, joint;
  std::vector<double> weight;
  for (int v = 0; v < 12; ++v) {
    for (int i = 0; i < v % 10; ++i) {
      joint.push_back((37 * v + i) % 300);
      weight.push_back(1.0 / (i + 1));
    }
    offsets.push_back(static_cast<std::int32_t>(joint.size()));
  }
  put(out / "skin", "wide",
      bin(tp::protocol::encode_skin_basis(tp::protocol::make_skin_basis(
          {offsets, joint, weight}, std::vector<tp::protocol::Vec3>(300)))));
  return 0;
}
