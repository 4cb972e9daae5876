// The region brush over the real tensepose-server (protocol/README.md, PUT /regions): painted
// vertices join the painted joint's region and the weights are recomputed; the paint is in the
// skeleton and session documents, survives a restart, erases back to the automatic regions,
// and bad input is refused with a clear error that changes nothing.
#include <gtest/gtest.h>

#include <filesystem>
#include <vector>

#include "http_api.h"
#include "server_process.h"

namespace tp::test {
namespace {

struct Brush {
  Api& api;
  Created s;

  std::string path(const std::string& tail = "") const { return "/api/v1/sessions/" + s.id + tail; }
  json get(const std::string& tail) const {
    auto res = api.call("GET", path(tail), s.token);
    EXPECT_TRUE(res && res->status == 200) << (res ? res->body : "no answer");
    return json::parse(res->body);
  }
  httplib::Result put(const json& body) const {
    return api.call("PUT", path("/regions"), s.token, body.dump());
  }
};

// The first `n` vertices whose region is `region`.
std::vector<int> vertices_of(const json& weights, int region, std::size_t n) {
  std::vector<int> out;
  const json& regions = weights["region"];
  for (std::size_t v = 0; v < regions.size() && out.size() < n; ++v) {
    if (regions[v] == region) out.push_back(static_cast<int>(v));
  }
  return out;
}

// Vertices whose weight row differs between two GET /weights dumps.
std::size_t changed_rows(const json& a, const json& b) {
  std::size_t changed = 0;
  for (std::size_t v = 0; v + 1 < a["offsets"].size(); ++v) {
    const int a0 = a["offsets"][v], a1 = a["offsets"][v + 1];
    const int b0 = b["offsets"][v], b1 = b["offsets"][v + 1];
    bool same = a1 - a0 == b1 - b0;
    for (int k = 0; same && k < a1 - a0; ++k) {
      same = a["joint"][a0 + k] == b["joint"][b0 + k] && a["weight"][a0 + k] == b["weight"][b0 + k];
    }
    if (!same) ++changed;
  }
  return changed;
}

TEST(RegionBrush, PaintRecomputesWeightsIsInTheDocumentsSurvivesRestartAndErases) {
  std::filesystem::path dir, keep;
  Created created;
  json painted_weights, painted_skeleton, automatic;
  std::vector<int> vertices;
  std::string last;
  {
    ServerProcess server;
    dir = server.data_dir();
    keep = dir.string() + "-keep";  // the server's own folder goes with it
    Api api(server.port());
    Brush brush{api, api.create_sample("bar")};
    created = brush.s;
    automatic = brush.get("/weights");
    last = automatic["joints"].back();
    vertices = vertices_of(automatic, 0, 12);  // in the first joint's region
    ASSERT_EQ(vertices.size(), 12u);

    auto res = brush.put({{"joint", last}, {"vertices", vertices}});
    ASSERT_EQ(res->status, 200) << res->body;
    EXPECT_EQ(json::parse(res->body)["painted_vertices"], 12);
    painted_weights = brush.get("/weights");
    const int last_index = static_cast<int>(automatic["joints"].size()) - 1;
    for (int v : vertices) EXPECT_EQ(painted_weights["region"][v], last_index) << "vertex " << v;
    // Only the paint and its smoothing radius change: most of the bar keeps its weights.
    const std::size_t changed = changed_rows(automatic, painted_weights);
    EXPECT_GE(changed, vertices.size());
    EXPECT_LT(changed, automatic["region"].size() / 4);

    painted_skeleton = brush.get("/skeleton");
    ASSERT_EQ(painted_skeleton["regions"].size(), 1u);
    EXPECT_EQ(painted_skeleton["regions"][0]["joint"], last);
    EXPECT_EQ(painted_skeleton["regions"][0]["vertices"], json(vertices));
    EXPECT_EQ(brush.get("/document")["skeleton"]["regions"], painted_skeleton["regions"]);
    ASSERT_EQ(server.stop(), 0);
    std::filesystem::copy(dir, keep, std::filesystem::copy_options::recursive);
  }
  ServerProcess restarted({}, keep);
  Api api(restarted.port());
  Brush brush{api, created};
  EXPECT_EQ(brush.get("/skeleton")["regions"], painted_skeleton["regions"]);
  // The restored session's mesh is the stored Draco one, whose automatic regions differ from
  // the generated sample's near region borders (painted or not): from here on the restored
  // weights are the reference, and the paint must hold in them.
  const json restored = brush.get("/weights");
  const int last_index = static_cast<int>(automatic["joints"].size()) - 1;
  for (int v : vertices) EXPECT_EQ(restored["region"][v], last_index) << "vertex " << v;

  // Erased: the painted vertices go back to the first joint, nothing painted in the skeleton,
  // and only the paint's surroundings change.
  auto erased = brush.put({{"joint", nullptr}, {"vertices", vertices}});
  ASSERT_EQ(erased->status, 200) << erased->body;
  EXPECT_EQ(json::parse(erased->body)["painted_vertices"], 0);
  const json automatic_restored = brush.get("/weights");
  for (int v : vertices) EXPECT_EQ(automatic_restored["region"][v], 0) << "vertex " << v;
  EXPECT_LT(changed_rows(restored, automatic_restored), automatic["region"].size() / 4);
  EXPECT_FALSE(brush.get("/skeleton").contains("regions"));

  // Replaced as a whole (the page's redo): exactly the painted state again.
  auto replaced = brush.put({{"regions", painted_skeleton["regions"]}});
  ASSERT_EQ(replaced->status, 200) << replaced->body;
  EXPECT_EQ(brush.get("/weights")["region"], restored["region"]);
  EXPECT_EQ(changed_rows(restored, brush.get("/weights")), 0u);

  // A document round trip (save and load) keeps it too.
  const json document = brush.get("/document");
  ASSERT_EQ(brush.put({{"regions", json::array()}})->status, 200);
  EXPECT_EQ(brush.get("/weights")["region"], automatic_restored["region"]);
  auto loaded = api.call("PUT", brush.path("/document"), created.token, document.dump());
  ASSERT_EQ(loaded->status, 200) << loaded->body;
  EXPECT_EQ(brush.get("/skeleton")["regions"], painted_skeleton["regions"]);
  EXPECT_EQ(brush.get("/weights")["region"], restored["region"]);
  restarted.stop();
  std::filesystem::remove_all(keep);
}

TEST(RegionBrush, BadPaintIsRefusedAndChangesNothing) {
  ServerProcess server;
  Api api(server.port());
  Brush brush{api, api.create_sample("bar")};
  const json before = brush.get("/weights");
  const std::string joint = before["joints"].back();
  const int n = static_cast<int>(before["region"].size());
  std::vector<int> too_many(static_cast<std::size_t>(n) + 1);
  for (int v = 0; v <= n; ++v) too_many[static_cast<std::size_t>(v)] = v;

  expect_error(brush.put({{"joint", "zz"}, {"vertices", {1, 2}}}), 422, "unknown_id", "/joint");
  expect_error(brush.put({{"joint", joint}, {"vertices", {1, n}}}), 400, "invalid_field",
               "/vertices/1");
  expect_error(brush.put({{"joint", joint}, {"vertices", {-1}}}), 400, "invalid_field",
               "/vertices/0");
  expect_error(brush.put({{"joint", joint}, {"vertices", {1.5}}}), 400, "invalid_field",
               "/vertices/0");
  expect_error(brush.put({{"joint", joint}, {"vertices", {"3"}}}), 400, "invalid_field",
               "/vertices/0");
  expect_error(api.call("PUT", brush.path("/regions"), brush.s.token,
                        R"({"joint":")" + joint + R"(","vertices":[NaN]})"),
               400, "parse_error");
  expect_error(brush.put({{"joint", joint}, {"vertices", {4, 5, 4}}}), 422, "invalid_argument",
               "/vertices/2");
  expect_error(brush.put({{"joint", joint}, {"vertices", too_many}}), 422, "limit_exceeded",
               "/vertices");
  expect_error(brush.put({{"vertices", {1}}}), 400, "invalid_field", "/joint");
  expect_error(brush.put({{"joint", joint}, {"vertices", {1}}, {"regions", json::array()}}), 400,
               "invalid_field", "/regions");
  expect_error(brush.put({{"regions", {{{"joint", "zz"}, {"vertices", {1}}}}}}), 422, "unknown_id",
               "/regions/0/joint");
  expect_error(brush.put({{"regions",
                           {{{"joint", joint}, {"vertices", {1}}},
                            {{"joint", before["joints"][0]}, {"vertices", {1}}}}}}),
               422, "invalid_argument", "/regions/1/vertices/0");
  // A skeleton document with a bad paint is refused whole.
  json skeleton = brush.get("/skeleton");
  skeleton["regions"] = {{{"joint", joint}, {"vertices", {n + 5}}}};
  expect_error(api.call("PUT", brush.path("/skeleton"), brush.s.token, skeleton.dump()), 400,
               "invalid_field", "/regions/0/vertices/0");

  const json after = brush.get("/weights");
  EXPECT_EQ(after["region"], before["region"]);
  EXPECT_EQ(changed_rows(before, after), 0u);
  EXPECT_FALSE(brush.get("/skeleton").contains("regions"));
  EXPECT_TRUE(brush.get("")["weights"].get<bool>());
}

}  // namespace
}  // namespace tp::test
