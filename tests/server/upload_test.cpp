// Uploads to the real tensepose-server: a mesh file in the body becomes a session, by ?format=
// or by content type; glTF text only when self-contained (a buffer naming a file is 415).
#include <gtest/gtest.h>

#include <array>
#include <bit>
#include <cstdint>
#include <string>
#include <vector>

#include "http_api.h"
#include "server_process.h"
#include "tensepose/common/base64.h"

namespace tp::test {
namespace {

TEST(ServerIntegration, UploadedMeshBecomesASession) {
  ServerProcess server;
  Api api(server.port());
  auto res =
      api.call("POST", "/api/v1/sessions?format=obj", "", cube_obj(), "application/octet-stream");
  ASSERT_EQ(res->status, 201) << res->body;
  json body = json::parse(res->body);
  EXPECT_EQ(body["vertices"], 8);
  EXPECT_EQ(body["faces"], 12);
  auto by_type = api.call("POST", "/api/v1/sessions", "", cube_obj(), "model/obj");
  EXPECT_EQ(by_type->status, 201) << by_type->body;
}

// A tetrahedron as self-contained glTF text: float32 positions and uint32 indices in one buffer,
// given as `uri` (a base64 data: URI unless a test names a file).
std::string tetrahedron_gltf(const std::string& uri = "") {
  std::vector<std::uint8_t> bin;
  const auto put = [&bin](std::uint32_t x) {
    for (int i = 0; i < 4; ++i) bin.push_back(static_cast<std::uint8_t>(x >> (8 * i)));
  };
  const std::array<float, 12> positions = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1};
  const std::array<std::uint32_t, 12> indices = {0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3};
  for (const float x : positions) put(std::bit_cast<std::uint32_t>(x));
  for (const std::uint32_t i : indices) put(i);
  const std::string data = "data:application/octet-stream;base64," + common::base64_encode(bin);
  return R"({"asset":{"version":"2.0"},"scenes":[{"nodes":[0]}],"nodes":[{"mesh":0}],)"
         R"("meshes":[{"primitives":[{"attributes":{"POSITION":0},"indices":1}]}],)"
         R"("buffers":[{"byteLength":96,"uri":")" +
         (uri.empty() ? data : uri) +
         R"("}],"bufferViews":[{"buffer":0,"byteLength":48},)"
         R"({"buffer":0,"byteOffset":48,"byteLength":48}],)"
         R"("accessors":[{"bufferView":0,"componentType":5126,"count":4,"type":"VEC3",)"
         R"("min":[0,0,0],"max":[1,1,1]},)"
         R"({"bufferView":1,"componentType":5125,"count":12,"type":"SCALAR"}]})";
}

TEST(ServerIntegration, ASelfContainedGltfUploadBecomesASessionAndOneNamingAFileIs415) {
  ServerProcess server;
  Api api(server.port());
  auto res = api.call("POST", "/api/v1/sessions?format=gltf", "", tetrahedron_gltf(),
                      "application/octet-stream");
  ASSERT_EQ(res->status, 201) << res->body;
  EXPECT_EQ(json::parse(res->body)["vertices"], 4);
  auto by_type = api.call("POST", "/api/v1/sessions", "", tetrahedron_gltf(), "model/gltf+json");
  EXPECT_EQ(by_type->status, 201) << by_type->body;
  expect_error(api.call("POST", "/api/v1/sessions?format=gltf", "", tetrahedron_gltf("t.bin"),
                        "application/octet-stream"),
               415, "unsupported_format");
}

}  // namespace
}  // namespace tp::test
