// The real tensepose-server over real sockets: a session's whole life, limits, restart and
// kill -9, bad input on every endpoint, the creature released after a pull, a joint dragged far
// out of the grid (streams in streaming_test.cpp, uploads in upload_test.cpp).
#include <gtest/gtest.h>
#include <httplib.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <string>
#include <vector>

#include "http_api.h"
#include "server_process.h"
#include "tensepose/protocol/error.h"
#include "tensepose/protocol/frame_codec.h"
#include "tensepose/protocol/mesh_codec.h"
#include "ws_client.h"

namespace tp::test {
namespace {

// One session's whole life against the real binary, in the order a client lives it (create,
// mesh, stream, pose, export, document, delete): longer than 80 lines on purpose, since each step
// checks the state the steps before it left.
TEST(ServerIntegration, SessionWholeLifeOverHttpAndWebSocket) {
  ServerProcess server;
  Api api(server.port());
  auto health = api.call("GET", "/api/v1/health");
  ASSERT_TRUE(health);
  EXPECT_EQ(json::parse(health->body)["protocol"], 5);
  auto samples = json::parse(api.call("GET", "/api/v1/samples")->body);
  ASSERT_GE(samples["samples"].size(), 2u);

  Created s = api.create_sample("bar");
  EXPECT_EQ(s.stream, "ws://127.0.0.1:" + std::to_string(server.ws_port()) + stream_target(s));
  const std::string base = "/api/v1/sessions/" + s.id;
  auto summary = json::parse(api.call("GET", base, s.token)->body);
  const auto vertices = summary["vertices"].get<std::uint32_t>();
  EXPECT_TRUE(summary["weights"].get<bool>());
  EXPECT_EQ(summary["stream"], s.stream);
  // The bar's straight skeleton is one branch, its joints in chain order (tp::branches).
  EXPECT_EQ(summary["branches"], json::array({json(joint_ids(api, s))}));

  auto mesh = api.call("GET", base + "/mesh", s.token);
  ASSERT_EQ(mesh->status, 200);
  auto decoded_mesh =
      protocol::decode_draco_mesh(std::vector<std::uint8_t>(mesh->body.begin(), mesh->body.end()));
  ASSERT_TRUE(decoded_mesh.is_ok());
  EXPECT_EQ(decoded_mesh->positions.size(), 3u * vertices);
  auto basis =
      protocol::read_frame_basis(std::vector<std::uint8_t>(mesh->body.begin(), mesh->body.end()));
  ASSERT_TRUE(basis.is_ok());
  // The skin basis frames are predicted with; its version is the ETag (304 when unchanged).
  auto skin_bytes = api.call("GET", base + "/skin", s.token);
  ASSERT_EQ(skin_bytes->status, 200);
  auto skin = protocol::read_skin_basis(
      std::vector<std::uint8_t>(skin_bytes->body.begin(), skin_bytes->body.end()));
  ASSERT_TRUE(skin.is_ok()) << skin.error().message;
  const std::string etag = skin_bytes->get_header_value("ETag");
  EXPECT_EQ(etag, "\"" + std::to_string(skin->version) + "\"");
  EXPECT_EQ(api.call("GET", base + "/skin", s.token, "", "", {{"If-None-Match", etag}})->status,
            304);

  WsClient ws;
  ASSERT_EQ(ws.connect(server.ws_port(), stream_target(s)), 101);
  ws.send_text(R"({"type":"hello","protocol":5})");
  auto welcome =
      ws.read_until([](const WsMessage& m) { return !m.binary && m.json()["type"] == "welcome"; });
  ASSERT_TRUE(welcome);
  EXPECT_EQ(welcome->json()["vertices"], vertices);
  EXPECT_EQ(welcome->json()["quantization"]["bits"], 14);

  auto ids = joint_ids(api, s);
  ws.send_text(json{{"type", "pose"}, {"seq", 7}, {"pose", pose_for(ids, 1.0)}}.dump());
  // The frame carries the joint states in the skeleton's order; no text message rides beside it.
  bool joints_text = false;
  auto frame = ws.read_until([&](const WsMessage& m) {
    if (!m.binary) {
      joints_text = joints_text || m.json()["type"] == "joints";
      return false;
    }
    auto f = protocol::decode_frame(m.bytes(), basis.value(), &skin.value());
    return f.is_ok() && f->header.edit_seq == 7;
  });
  ASSERT_TRUE(frame);
  EXPECT_FALSE(joints_text);
  auto decoded = protocol::decode_frame(frame->bytes(), basis.value(), &skin.value());
  ASSERT_TRUE(decoded.is_ok());
  EXPECT_EQ(decoded->header.skin_version, skin->version);
  ASSERT_EQ(decoded->joints.size(), ids.size());
  for (std::size_t j = 0; j < ids.size(); ++j) {
    // pose_for pins the first and the last joint; the others follow them.
    EXPECT_EQ(decoded->joints[j].fixed, j == 0 || j + 1 == ids.size()) << ids[j];
  }
  const double half = std::sin(0.5);  // pose_for(1.0) turns the last joint by 1 rad about z
  EXPECT_NEAR(decoded->joints.back().rotation[2], half, 1e-9) << "the pinned rotation, as sent";
  EXPECT_EQ(decoded->header.vertex_count, vertices);

  // HTTP edit: the frame comes back as the body, and is pushed on the WebSocket too.
  auto put = api.call("PUT", base + "/pose", s.token, pose_for(ids, 0.5).dump(), "application/json",
                      {{"Accept", "application/octet-stream"}});
  ASSERT_EQ(put->status, 200) << put->body;
  auto http_frame = protocol::decode_frame(
      std::vector<std::uint8_t>(put->body.begin(), put->body.end()), basis.value(), &skin.value());
  ASSERT_TRUE(http_frame.is_ok());
  EXPECT_EQ(http_frame->header.edit_seq, 8u);  // previous + 1
  auto pushed = ws.read_until([&](const WsMessage& m) {
    return m.binary &&
           protocol::decode_frame(m.bytes(), basis.value(), &skin.value())->header.edit_seq == 8;
  });
  EXPECT_TRUE(pushed);
  auto stats =
      ws.read_until([](const WsMessage& m) { return !m.binary && m.json()["type"] == "stats"; });
  ASSERT_TRUE(stats);
  EXPECT_GE(stats->json()["frames"].get<int>(), 2);

  // Weights: computed on request, with progress on the WebSocket, then a new frame.
  auto computed = api.call("POST", base + "/weights", s.token, R"({"gamma":1.2})");
  ASSERT_EQ(computed->status, 200) << computed->body;
  EXPECT_GT(json::parse(computed->body)["ms"].get<double>(), 0.0);
  auto progress = ws.read_until([](const WsMessage& m) {
    return !m.binary && m.json()["type"] == "progress" && m.json()["fraction"] == 1.0;
  });
  EXPECT_TRUE(progress);
  // Other weights, another skin: frames name it, and the one the client holds no longer decodes
  // them (never a mis-decode: the client fetches GET /skin again).
  auto reweighted = ws.read_until([&](const WsMessage& m) {
    return m.binary && protocol::read_frame_header(m.bytes())->skin_version != skin->version;
  });
  ASSERT_TRUE(reweighted);
  EXPECT_EQ(protocol::decode_frame(reweighted->bytes(), basis.value(), &skin.value()).error().code,
            protocol::ErrorCode::kConflict);
  auto refetched = api.call("GET", base + "/skin", s.token, "", "", {{"If-None-Match", etag}});
  ASSERT_EQ(refetched->status, 200);
  auto new_skin = protocol::read_skin_basis(
      std::vector<std::uint8_t>(refetched->body.begin(), refetched->body.end()));
  ASSERT_TRUE(new_skin.is_ok());
  EXPECT_TRUE(protocol::decode_frame(reweighted->bytes(), basis.value(), &new_skin.value()));

  auto weights = api.call("GET", base + "/weights?joint=" + ids.back(), s.token);
  ASSERT_EQ(weights->status, 200);
  EXPECT_EQ(json::parse(weights->body)["weights"].size(), vertices);
  auto pick =
      api.call("POST", base + "/pick", s.token, R"({"origin":[3,0,5],"direction":[0,0,-1]})");
  ASSERT_EQ(pick->status, 200) << pick->body;
  EXPECT_NEAR(json::parse(pick->body)["position"][2].get<double>(), 0.0, 0.01);

  for (const char* format : {"obj", "ply", "stl", "drc", "glb", "off"}) {
    auto exported = api.call("GET", base + "/export?format=" + format, s.token);
    ASSERT_EQ(exported->status, 200) << format;
    EXPECT_GT(exported->body.size(), 100u) << format;
  }
  auto document = api.call("GET", base + "/document", s.token);
  ASSERT_EQ(document->status, 200);
  auto put_doc = api.call("PUT", base + "/document", s.token, document->body);
  ASSERT_EQ(put_doc->status, 200) << put_doc->body;

  auto metrics = api.call("GET", "/api/v1/metrics");
  EXPECT_NE(metrics->body.find("tensepose_frames_total"), std::string::npos);

  // The document PUT replaced the session: its WebSocket was closed; a new one sees the delete.
  WsClient last;
  ASSERT_EQ(last.connect(server.ws_port(), stream_target(s)), 101);
  last.send_text(R"({"type":"hello","protocol":5})");
  ASSERT_TRUE(last.read_until(
      [](const WsMessage& m) { return !m.binary && m.json()["type"] == "welcome"; }));
  auto removed = api.call("DELETE", base, s.token);
  EXPECT_EQ(removed->status, 204);
  EXPECT_FALSE(last.read_until([](const WsMessage&) { return false; }, std::chrono::seconds(5)));
  EXPECT_TRUE(last.closed());
  EXPECT_EQ(last.close_code(), 1000);
  expect_error(api.call("GET", base, s.token), 404, "not_found");
  EXPECT_EQ(server.stop(), 0);  // graceful SIGTERM
}

TEST(ServerIntegration, LimitsFromFlagsAreEnforced) {
  ServerProcess server({"--max-faces", "100", "--max-sessions", "1", "--max-joints", "2"});
  Api api(server.port());
  // The bar sample has 2880 faces: limits apply to samples too.
  expect_error(api.call("POST", "/api/v1/sessions", "", R"({"sample":"bar"})"), 422,
               "limit_exceeded");
  auto cube =
      api.call("POST", "/api/v1/sessions?format=obj", "", cube_obj(), "application/octet-stream");
  ASSERT_EQ(cube->status, 201) << cube->body;
  json body = json::parse(cube->body);
  expect_error(
      api.call("POST", "/api/v1/sessions?format=obj", "", cube_obj(), "application/octet-stream"),
      503, "too_many_sessions");
  expect_error(
      api.call(
          "PUT", "/api/v1/sessions/" + body["id"].get<std::string>() + "/skeleton", body["token"],
          R"({"joints":[{"id":"a","position":[0.5,0.5,0.2]},{"id":"b","position":[0.5,0.5,0.5]},
                                      {"id":"c","position":[0.5,0.5,0.8]}],"segments":[]})"),
      422, "limit_exceeded", "/joints");
  // No weights (no skeleton even): no skin basis; its frames name skin version 0.
  expect_error(
      api.call("GET", "/api/v1/sessions/" + body["id"].get<std::string>() + "/skin", body["token"]),
      409, "conflict");
  EXPECT_EQ(api.call("GET", "/api/v1/health")->status, 200);
}

TEST(ServerIntegration, RestartRestoresSessionWithItsPose) {
  std::filesystem::path dir;
  Created s;
  json pose;
  {
    ServerProcess server;
    dir = server.data_dir();
    std::filesystem::create_directories(dir.string() + "-keep");
    Api api(server.port());
    s = api.create_sample("bar");
    auto ids = joint_ids(api, s);
    ASSERT_EQ(
        api.call("PUT", "/api/v1/sessions/" + s.id + "/pose", s.token, pose_for(ids, 0.6).dump())
            ->status,
        200);
    pose =
        json::parse(api.call("GET", "/api/v1/sessions/" + s.id + "/pose", s.token)->body)["pose"];
    ASSERT_EQ(server.stop(), 0);
    std::filesystem::copy(dir, dir.string() + "-keep",
                          std::filesystem::copy_options::recursive |
                              std::filesystem::copy_options::overwrite_existing);
  }
  ServerProcess restarted({}, dir.string() + "-keep");
  Api api(restarted.port());
  auto res = api.call("GET", "/api/v1/sessions/" + s.id + "/pose", s.token);
  ASSERT_EQ(res->status, 200) << res->body;
  EXPECT_EQ(json::parse(res->body)["pose"]["joints"].size(), pose["joints"].size());
  const json info = json::parse(api.call("GET", "/api/v1/sessions/" + s.id, s.token)->body);
  EXPECT_TRUE(info["weights"].get<bool>());
  // The stream URL is the restarted server's, on its own --ws-port: a page resuming the session
  // takes it from here, not from the first run's POST /sessions.
  EXPECT_EQ(info["stream"],
            "ws://127.0.0.1:" + std::to_string(restarted.ws_port()) + stream_target(s));
  restarted.stop();
  std::filesystem::remove_all(dir.string() + "-keep");
}

TEST(ServerIntegration, KillNineKeepsTheSessionItself) {
  // The killed process's own database, as it is left (more: durability_test.cpp).
  std::filesystem::path dir;
  Created s;
  {
    ServerProcess server;
    dir = server.data_dir().string() + "-k9";
    std::filesystem::create_directories(dir);
    server.stop();
  }
  {
    ServerProcess server({}, dir);
    Api api(server.port());
    s = api.create_sample("bar");
    server.kill9();
  }
  ServerProcess restarted({}, dir);
  Api api(restarted.port());
  EXPECT_EQ(api.call("GET", "/api/v1/sessions/" + s.id, s.token)->status, 200);
  restarted.stop();
  std::filesystem::remove_all(dir);
}

// A list of bad requests against one session, then one check that none changed it: longer than
// 80 lines on purpose, one line or two per bad request.
TEST(ServerIntegration, BadInputGetsAnErrorWithPathAndChangesNothing) {
  ServerProcess server({"--max-body-bytes", "200000"});
  Api api(server.port());
  Created s = api.create_sample("bar");
  const std::string base = "/api/v1/sessions/" + s.id;
  auto ids = joint_ids(api, s);
  ASSERT_EQ(api.call("PUT", base + "/pose", s.token, pose_for(ids, 0.4).dump())->status, 200);
  const std::string pose_before = api.call("GET", base + "/pose", s.token)->body;
  const std::string skeleton_before = api.call("GET", base + "/skeleton", s.token)->body;

  expect_error(api.call("PUT", base + "/pose", s.token, R"({"joints": [)"), 400, "parse_error", "");
  expect_error(
      api.call("PUT", base + "/pose", s.token, R"({"joints":[{"id":"j0","fixed":"yes"}]})"), 400,
      "invalid_field", "/joints/0/fixed");
  expect_error(api.call("PUT", base + "/pose", s.token, R"({"joints":[{"id":"nope"}]})"), 422,
               "unknown_id", "/joints/0/id");
  expect_error(api.call("PUT", base + "/pose", s.token,
                        R"({"joints":[{"id":"j0","position":[0,1e999,0]}]})"),
               400, "parse_error");
  expect_error(
      api.call("PUT", base + "/pose", s.token, R"({"joints":[{"id":"j0","position":[0,NaN,0]}]})"),
      400, "parse_error");
  expect_error(
      api.call("PUT", base + "/pose", s.token, R"({"joints":[{"id":"j0","rotation":[0,0,0,3]}]})"),
      422, "invalid_argument", "/joints/0/rotation");
  expect_error(api.call("PUT", base + "/skeleton", s.token,
                        R"({"joints":[{"id":"a","position":[0,0,"z"]}],"segments":[]})"),
               400, "invalid_field", "/joints/0/position/2");
  expect_error(api.call("PUT", base + "/skeleton", s.token,
                        R"({"joints":[{"id":"a","position":[3,0,0]}],"segments":[["a","b"]]})"),
               422, "unknown_id", "/segments/0/1");
  expect_error(api.call("PUT", base + "/skeleton", s.token,
                        R"({"joints":[{"id":"a","position":[300,0,0]}],"segments":[]})"),
               422, "invalid_argument");
  expect_error(
      api.call(
          "PUT", base + "/skeleton", s.token,
          R"({"joints":[{"id":"a","ray":{"origin":[3,9,5],"direction":[0,0,-1]}}],"segments":[]})"),
      422, "ray_miss", "/joints/0/ray");
  expect_error(
      api.call("POST", base + "/pick", s.token, R"({"origin":[3,0,5],"direction":[0,0,0]})"), 400,
      "invalid_field", "/direction");
  expect_error(api.call("POST", base + "/weights", s.token, R"({"joints":[{"id":"zz"}]})"), 422,
               "unknown_id", "/joints/0/id");
  expect_error(api.call("GET", base + "/export?format=xyz", s.token), 415, "unsupported_format",
               "?format");
  expect_error(
      api.call(
          "PUT", base + "/document", s.token,
          R"({"format":"tensepose-session","version":1,"mesh":{"encoding":"draco","data":"AAAA"}})"),
      400, "parse_error", "/mesh/data");
  expect_error(api.call("PUT", base + "/pose", s.token, std::string(300000, ' ')), 413,
               "payload_too_large");

  // Corrupt and truncated meshes.
  expect_error(api.call("POST", "/api/v1/sessions?format=drc", "", std::string(500, '\x07'),
                        "application/octet-stream"),
               400, "parse_error");
  const std::string obj = cube_obj();
  auto truncated = api.call("POST", "/api/v1/sessions?format=obj", "",
                            obj.substr(0, obj.size() / 3), "application/octet-stream");
  ASSERT_TRUE(truncated);
  EXPECT_GE(truncated->status, 400);  // the 8 vertices arrive but no face: an empty mesh
  EXPECT_LT(truncated->status, 500);
  expect_error(api.call("POST", "/api/v1/sessions", "", obj, "text/plain"), 415,
               "unsupported_format");
  expect_error(api.call("POST", "/api/v1/sessions", "", R"({"sample":"dragon"})"), 404, "not_found",
               "/sample");

  // Tokens: missing -> 401, wrong or unknown id -> identical 404.
  expect_error(api.call("GET", base), 401, "unauthorized");
  auto wrong = api.call("GET", base, s.token + "A");
  auto unknown = api.call("GET", "/api/v1/sessions/0123456789abcdef0123456789abcdef", s.token);
  expect_error(wrong, 404, "not_found");
  EXPECT_EQ(wrong->body, unknown->body);
  WsClient bad_ws;
  EXPECT_EQ(bad_ws.connect(server.ws_port(), "/api/v1/sessions/" + s.id + "/stream?token=nope"),
            404);
  WsClient no_token;
  EXPECT_EQ(no_token.connect(server.ws_port(), "/api/v1/sessions/" + s.id + "/stream"), 401);

  // A protocol 4 client (it would read codec 4 residuals as codec 3's rotation-predicted ones and
  // a 44-byte header as 40) is refused with the documented error and a protocol-error close,
  // before any frame reaches it.
  WsClient old_client;
  ASSERT_EQ(old_client.connect(server.ws_port(), stream_target(s)), 101);
  old_client.send_text(R"({"type":"hello","protocol":4})");
  auto refusal = old_client.read();
  ASSERT_TRUE(refusal);
  ASSERT_FALSE(refusal->binary);
  EXPECT_EQ(refusal->json()["error"]["code"], "protocol_version");
  EXPECT_EQ(refusal->json()["error"]["path"], "/protocol");
  EXPECT_FALSE(old_client.read(std::chrono::seconds(2))) << "nothing after the refusal";
  EXPECT_TRUE(old_client.closed());
  EXPECT_EQ(old_client.close_code(), 1002);  // websocket protocol_error

  // WebSocket messages.
  WsClient ws;
  ASSERT_EQ(ws.connect(server.ws_port(), stream_target(s)), 101);
  ws.send_text(R"({"type":"pose","seq":1,"pose":{"joints":[]}})");
  auto early = ws.read_until([](const WsMessage& m) { return !m.binary; });
  ASSERT_TRUE(early);
  EXPECT_EQ(early->json()["error"]["code"], "conflict");
  ws.send_text(R"({"type":"hello","protocol":5})");
  ws.send_text("not json");
  ws.send_binary("\x01\x02");
  ws.send_text(R"({"type":"pose","seq":5,"pose":{"joints":[{"id":"kne"}]}})");
  std::vector<json> errors;
  ws.read_until([&](const WsMessage& m) {
    if (!m.binary && m.json()["type"] == "error") errors.push_back(m.json());
    return errors.size() == 3;
  });
  ASSERT_EQ(errors.size(), 3u);
  EXPECT_EQ(errors[0]["error"]["code"], "parse_error");
  EXPECT_EQ(errors[1]["error"]["code"], "invalid_field");
  EXPECT_EQ(errors[2]["error"]["code"], "unknown_id");
  EXPECT_EQ(errors[2]["error"]["path"], "/pose/joints/0/id");
  EXPECT_EQ(errors[2]["seq"], 5);

  // Nothing changed, and the server still serves.
  EXPECT_EQ(api.call("GET", base + "/pose", s.token)->body, pose_before);
  EXPECT_EQ(api.call("GET", base + "/skeleton", s.token)->body, skeleton_before);
  EXPECT_EQ(api.call("GET", "/api/v1/health")->status, 200);
}

// The peak resident memory of process `pid` in MiB (VmHWM of /proc/PID/status), -1 unknown.
double peak_rss_mib(pid_t pid) {
  std::ifstream status("/proc/" + std::to_string(pid) + "/status");
  for (std::string line; std::getline(status, line);) {
    if (line.rfind("VmHWM:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;
  }
  return -1.0;
}

// A joint dragged 390,000 mesh units away (the 6-unit bar's grid step is about 0.0011, so its
// vertices' predictions are some 3.5e8 steps out): the frame holds every vertex on the grid's
// face toward the drag, and coding it takes no memory in proportion to those residuals.
// draco::EncodeSymbols counts symbols in a table as long as the largest symbol: 2.7 GB for this
// frame, and 9 s. The server holds a few tens of MiB; 512 MiB leaves room for allocator slack.
TEST(ServerIntegration, AJointDraggedFarOutOfTheGridGivesItsFrameWithoutAHugeTable) {
  ServerProcess server;
  Api api(server.port());
  const Created s = api.create_sample("bar");
  const std::string base = "/api/v1/sessions/" + s.id;
  auto mesh = api.call("GET", base + "/mesh", s.token);
  auto basis =
      protocol::read_frame_basis(std::vector<std::uint8_t>(mesh->body.begin(), mesh->body.end()));
  ASSERT_TRUE(basis.is_ok());
  auto skin_bytes = api.call("GET", base + "/skin", s.token);
  auto skin = protocol::read_skin_basis(
      std::vector<std::uint8_t>(skin_bytes->body.begin(), skin_bytes->body.end()));
  ASSERT_TRUE(skin.is_ok()) << skin.error().message;
  const json far = {
      {"joints",
       {{{"id", joint_ids(api, s).back()}, {"fixed", true}, {"position", {3.9e5, 1, 0}}}}}};
  auto put = api.call("PUT", base + "/pose", s.token, far.dump(), "application/json",
                      {{"Accept", "application/octet-stream"}});
  ASSERT_EQ(put->status, 200) << put->body;
  auto frame = protocol::decode_frame(std::vector<std::uint8_t>(put->body.begin(), put->body.end()),
                                      basis.value(), &skin.value());
  ASSERT_TRUE(frame.is_ok()) << frame.error().message;
  // One fixed joint: the skeleton moves rigidly with it, so every vertex is past the grid's +x
  // face and is held on it (each within half a step, the grid's max_error, plus float rounding),
  // far beyond the rest bar (x <= 6).
  const std::vector<float>& p = frame->positions;
  float lowest = p[0], highest = p[0];
  for (std::size_t v = 0; v < p.size(); v += 3) {
    lowest = std::min(lowest, p[v]);
    highest = std::max(highest, p[v]);
  }
  EXPECT_LE(highest - lowest, frame->header.step);
  EXPECT_GT(lowest, 6.0f);
  const double peak = peak_rss_mib(server.pid());
  ASSERT_GT(peak, 0.0) << "no /proc/PID/status";
  EXPECT_LT(peak, 512.0);
}

TEST(ServerIntegration, CreatureHeadReleasedAfterALargePullHangsAtRest) {
  ServerProcess server;
  Api api(server.port());
  const Created s = api.create_sample("creature");
  const std::string pose = "/api/v1/sessions/" + s.id + "/pose";
  json pull = {{"joints",
                {{{"id", "pelvis"}, {"fixed", true}, {"position", {-0.8, 0, 0}}},
                 {{"id", "chest"}, {"fixed", true}, {"position", {0.8, 0, 0}}},
                 {{"id", "head"}, {"fixed", true}, {"position", {2.296, -1.146, 0.382}}}}}};
  ASSERT_EQ(api.call("PUT", pose, s.token, pull.dump())->status, 200);
  pull["joints"][2] = {{"id", "head"}, {"fixed", false}};
  auto released = api.call("PUT", pose, s.token, pull.dump());
  ASSERT_EQ(released->status, 200) << released->body;
  auto position = [](const json& answer, const std::string& id) {
    for (const auto& j : answer["joints"])
      if (j["id"] == id) return j["position"].get<std::array<double, 3>>();
    ADD_FAILURE() << "no joint " << id;
    return std::array<double, 3>{};
  };
  auto near = [](std::array<double, 3> a, std::array<double, 3> b, double tolerance) {
    return std::hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]) < tolerance;
  };
  const json answer = json::parse(released->body);
  // Solver precision (1e-6 of the segment length is far below what a user could see).
  EXPECT_TRUE(near(position(answer, "neck"), {1.3, 0.4, 0.0}, 1e-6)) << answer.dump();
  EXPECT_TRUE(near(position(answer, "head"), {1.8, 0.68, 0.0}, 1e-6)) << answer.dump();
  auto reset = api.call("PUT", pose, s.token,
                        json{{"joints", json::array()}, {"replace", true}, {"reset", true}}.dump());
  ASSERT_EQ(reset->status, 200) << reset->body;
  const json rest = json::parse(reset->body);
  EXPECT_TRUE(near(position(rest, "pelvis"), {-0.8, 0.0, 0.0}, 1e-9)) << rest.dump();
  EXPECT_TRUE(near(position(rest, "neck"), {1.3, 0.4, 0.0}, 1e-9)) << rest.dump();
}

}  // namespace
}  // namespace tp::test
