// Edit-to-frame latency of tensepose-server on loopback, for real meshes (../shared/meshes:
// hand_surface.obj with hand.tgf, fox.ply and spot.obj with a 5-segment skeleton on their long
// axis; skipped when absent), the creature sample and bar meshes of about 10k, 50k and 100k
// vertices: a WebSocket client sends one pose edit (first joint fixed, last joint turned by up
// to 0.8 rad along a slow sine), waits for the frame that reflects it, and repeats (closed loop,
// so each number is one edit's full round trip: receive, solve, blend, Draco encode, send,
// client read). Reports p50 / p99 / max latency, the server's mean solve / blend / encode times
// and the frame payload bytes per vertex (and the skin basis' bytes per vertex, fetched once per
// weights computation, not per frame).
//
//   server_latency_bench [--edits N] [--bits B] [--speed S]
//
// The transports run in-process (same code as the binary) on an ephemeral port.
#include <boost/asio/connect.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/websocket.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <optional>
#include <string>
#include <vector>

#include "server_options.h"
#include "service.h"
#include "tensepose/bridge/skeleton_convert.h"
#include "tensepose/core/mesh_io.h"
#include "tensepose/core/shapes.h"
#include "tensepose/core/tgf.h"
#include "tensepose/protocol/frame_codec.h"
#include "tensepose/protocol/mesh_codec.h"
#include "ws_server.h"

namespace {

namespace beast = boost::beast;
namespace net = boost::asio;
using tcp = net::ip::tcp;
using Clock = std::chrono::steady_clock;
using tp::BarOptions;
using tp::GeneratedShape;
using tp::MeshFormat;
namespace bridge = tp::bridge;
namespace protocol = tp::protocol;
namespace server = tp::server;

// A mesh to measure: its file bytes (format) and a skeleton.
struct Scene {
  std::string name;
  std::vector<std::uint8_t> bytes;
  MeshFormat format;
  tp::Skeleton skeleton;
};

std::vector<std::uint8_t> drc_of(const tp::Mesh& m) {
  return protocol::encode_draco_mesh(
      {m.positions.data(), static_cast<std::size_t>(m.positions.size())},
      {m.faces.data(), static_cast<std::size_t>(m.faces.size())}, nullptr);
}

Scene generated(std::string name, GeneratedShape shape) {
  return {std::move(name), drc_of(shape.mesh), MeshFormat::kDrc, std::move(shape.skeleton)};
}

std::optional<Scene> shared_mesh(const std::string& file, const std::string& tgf,
                                 MeshFormat format) {
  const std::filesystem::path dir = TENSEPOSE_SHARED_MESHES;
  std::ifstream in(dir / file, std::ios::binary);
  if (!in) return std::nullopt;
  std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)), {});
  auto loaded = tp::load_mesh_file((dir / file).string());
  if (!loaded.is_ok()) return std::nullopt;
  tp::Skeleton skeleton;
  if (!tgf.empty()) {
    auto s = tp::load_tgf_file((dir / tgf).string());
    if (!s.is_ok()) return std::nullopt;
    skeleton = std::move(s).value();
  } else {
    skeleton = tp::principal_axis_skeleton(loaded->mesh, 5);
  }
  return Scene{file, std::move(bytes), format, std::move(skeleton)};
}

double percentile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  const auto i = static_cast<std::size_t>(std::ceil(p * static_cast<double>(v.size()))) - 1;
  return v[std::min(i, v.size() - 1)];
}

struct LatencyResult {
  long vertices = 0;
  double p50 = 0, p99 = 0, max = 0, solve = 0, blend = 0, encode = 0, bytes_per_vertex = 0;
  double skin_bytes_per_vertex = 0;
};

LatencyResult run(const Scene& scene, int edits, int bits, int speed) {
  server::Metrics metrics;
  server::ServerOptions options;
  options.port = 0;
  options.ws_port = 0;
  options.service.workers = 1;
  options.service.session.quantization_bits = bits;
  options.service.session.encode_speed = speed;
  options.service.session.weight_threads = 2;
  server::Service service(options.service, metrics);
  server::WsServer ws(service, metrics, options);
  ws.start();

  std::string token;
  auto created = service.create_from_bytes(scene.bytes, scene.format, &token);
  if (!created) throw std::runtime_error(created.error().message);
  auto session = created.value();
  auto skeleton = session->set_skeleton(bridge::to_doc(scene.skeleton, 1.0, 1.5));
  if (!skeleton) throw std::runtime_error(skeleton.error().message);
  auto weights = session->compute_weights({});
  if (!weights) throw std::runtime_error(weights.error().message);
  const std::string first = scene.skeleton.joints.front().name;
  const std::string last = scene.skeleton.joints.back().name;

  net::io_context io;
  beast::websocket::stream<tcp::socket> client(io);
  tcp::resolver resolver(io);
  net::connect(client.next_layer(), resolver.resolve("127.0.0.1", std::to_string(ws.port())));
  client.next_layer().set_option(tcp::no_delay(true));
  client.handshake("127.0.0.1", "/api/v1/sessions/" + session->id() + "/stream?token=" + token);
  client.read_message_max(256u << 20);
  client.write(net::buffer(R"({"type":"hello","protocol":)" +
                           std::to_string(protocol::kProtocolVersion) + "}"));
  beast::flat_buffer buffer;
  auto read_frame_for = [&](std::uint32_t seq) -> std::size_t {
    for (;;) {
      buffer.consume(buffer.size());
      client.read(buffer);
      if (!client.got_binary()) continue;
      const auto* data = static_cast<const std::uint8_t*>(buffer.data().data());
      auto header = protocol::read_frame_header({data, buffer.size()});
      if (header && header->edit_seq >= seq) return header->payload_bytes;
    }
  };

  std::vector<double> latencies;
  std::size_t bytes = 0;
  const server::SessionStats before = session->stats();
  for (int i = 1; i <= edits + 10; ++i) {  // the first 10 warm up
    const double angle = 0.8 * std::sin(0.05 * i);
    const std::string edit = R"({"type":"pose","seq":)" + std::to_string(i) +
                             R"(,"pose":{"joints":[{"id":")" + first + R"("},{"id":")" + last +
                             R"(","rotation":[0,0,)" + std::to_string(std::sin(angle / 2)) + "," +
                             std::to_string(std::cos(angle / 2)) + "]}]}}";
    const auto start = Clock::now();
    client.write(net::buffer(edit));
    const std::size_t payload_bytes = read_frame_for(static_cast<std::uint32_t>(i));
    if (i > 10) {
      latencies.push_back(std::chrono::duration<double, std::milli>(Clock::now() - start).count());
      bytes += payload_bytes;
    }
  }
  const server::SessionStats after = session->stats();
  client.close(beast::websocket::close_code::normal);
  ws.stop();
  service.shutdown();

  LatencyResult r;
  r.vertices = static_cast<long>(session->mesh().num_vertices());
  r.p50 = percentile(latencies, 0.50);
  r.p99 = percentile(latencies, 0.99);
  r.max = *std::max_element(latencies.begin(), latencies.end());
  const double frames = static_cast<double>(after.frames - before.frames);
  r.solve = (after.solve_ms - before.solve_ms) / frames;
  r.blend = (after.blend_ms - before.blend_ms) / frames;
  r.encode = (after.encode_ms - before.encode_ms) / frames;
  r.skin_bytes_per_vertex =
      static_cast<double>(session->skin()->bytes.size()) / static_cast<double>(r.vertices);
  r.bytes_per_vertex = static_cast<double>(bytes) / static_cast<double>(latencies.size()) /
                       static_cast<double>(r.vertices);
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  int edits = 300, bits = 14, speed = 5;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string flag = argv[i];
    const int value = std::atoi(argv[i + 1]);
    if (flag == "--edits") edits = std::max(10, value);
    if (flag == "--bits") bits = value;
    if (flag == "--speed") speed = value;
  }
  std::vector<Scene> scenes;
  for (auto& shared : {shared_mesh("hand_surface.obj", "hand.tgf", MeshFormat::kObj),
                       shared_mesh("fox.ply", "", MeshFormat::kPly),
                       shared_mesh("spot.obj", "", MeshFormat::kObj)}) {
    if (shared) scenes.push_back(*shared);
  }
  if (scenes.size() < 3) std::printf("(some of %s are absent: skipped)\n", TENSEPOSE_SHARED_MESHES);
  scenes.push_back(generated("creature", tp::make_creature()));
  for (auto [rings, sides] : {std::pair{100, 100}, {250, 200}, {400, 250}}) {
    BarOptions bar;
    bar.rings = rings;
    bar.sides = sides;
    scenes.push_back(generated("bar", tp::make_bar(bar)));
  }
  std::printf(
      "edit-to-frame latency on loopback, %d closed-loop edits, %d-bit grid, Draco speed %d\n",
      edits, bits, speed);
  std::printf("%-17s %8s %8s %8s %8s %9s %9s %10s %8s %9s\n", "mesh", "vertices", "p50 ms",
              "p99 ms", "max ms", "solve ms", "blend ms", "encode ms", "B/vert", "skin B/v");
  for (const Scene& scene : scenes) {
    LatencyResult r = run(scene, edits, bits, speed);
    std::printf("%-17s %8ld %8.2f %8.2f %8.2f %9.3f %9.3f %10.3f %8.3f %9.2f\n", scene.name.c_str(),
                r.vertices, r.p50, r.p99, r.max, r.solve, r.blend, r.encode, r.bytes_per_vertex,
                r.skin_bytes_per_vertex);
    std::fflush(stdout);
  }
  return 0;
}
