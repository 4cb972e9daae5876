// Edit-to-frame latency of tensepose-server on loopback, for bar meshes of about 10k, 50k and
// 100k vertices: a WebSocket client sends one pose edit, waits for the frame that reflects it,
// and repeats (closed loop, so each number is one edit's full round trip: receive, solve,
// blend, Draco encode, send, client read). Reports p50 / p99 / max latency, the server's mean
// solve / blend / encode times and the frame bytes per vertex.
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
#include <string>
#include <vector>

#include "server_options.h"
#include "service.h"
#include "tensepose/bridge/skeleton_convert.h"
#include "tensepose/core/shapes.h"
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

struct Size {
  int rings, sides;
};

double percentile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  const auto i = static_cast<std::size_t>(std::ceil(p * static_cast<double>(v.size()))) - 1;
  return v[std::min(i, v.size() - 1)];
}

struct LatencyResult {
  long vertices = 0;
  double p50 = 0, p99 = 0, max = 0, solve = 0, blend = 0, encode = 0, bytes_per_vertex = 0;
};

LatencyResult run(const Size& size, int edits, int bits, int speed) {
  BarOptions bar_options;
  bar_options.rings = size.rings;
  bar_options.sides = size.sides;
  GeneratedShape bar = tp::make_bar(bar_options);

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

  const auto& m = bar.mesh;
  auto drc = protocol::encode_draco_mesh(
      {m.positions.data(), static_cast<std::size_t>(m.positions.size())},
      {m.faces.data(), static_cast<std::size_t>(m.faces.size())}, nullptr);
  std::string token;
  auto created = service.create_from_bytes(drc, MeshFormat::kDrc, &token);
  if (!created) throw std::runtime_error(created.error().message);
  auto session = created.value();
  auto skeleton = session->set_skeleton(bridge::to_doc(bar.skeleton, 1.0, 1.5));
  if (!skeleton) throw std::runtime_error(skeleton.error().message);
  auto weights = session->compute_weights({});
  if (!weights) throw std::runtime_error(weights.error().message);
  const std::string first = bar.skeleton.joints.front().name;
  const std::string last = bar.skeleton.joints.back().name;

  net::io_context io;
  beast::websocket::stream<tcp::socket> client(io);
  tcp::resolver resolver(io);
  net::connect(client.next_layer(), resolver.resolve("127.0.0.1", std::to_string(ws.port())));
  client.next_layer().set_option(tcp::no_delay(true));
  client.handshake("127.0.0.1", "/api/v1/sessions/" + session->id() + "/stream?token=" + token);
  client.read_message_max(256u << 20);
  client.write(net::buffer(std::string(R"({"type":"hello","protocol":1})")));
  beast::flat_buffer buffer;
  auto read_frame_for = [&](std::uint32_t seq) -> std::size_t {
    for (;;) {
      buffer.consume(buffer.size());
      client.read(buffer);
      if (!client.got_binary()) continue;
      const auto* data = static_cast<const std::uint8_t*>(buffer.data().data());
      auto header = protocol::read_frame_header({data, buffer.size()});
      if (header && header->edit_seq >= seq) return buffer.size();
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
    const std::size_t frame_bytes = read_frame_for(static_cast<std::uint32_t>(i));
    if (i > 10) {
      latencies.push_back(std::chrono::duration<double, std::milli>(Clock::now() - start).count());
      bytes += frame_bytes - protocol::kFrameHeaderBytes;
    }
  }
  const server::SessionStats after = session->stats();
  client.close(beast::websocket::close_code::normal);
  ws.stop();
  service.shutdown();

  LatencyResult r;
  r.vertices = static_cast<long>(m.num_vertices());
  r.p50 = percentile(latencies, 0.50);
  r.p99 = percentile(latencies, 0.99);
  r.max = *std::max_element(latencies.begin(), latencies.end());
  const double frames = static_cast<double>(after.frames - before.frames);
  r.solve = (after.solve_ms - before.solve_ms) / frames;
  r.blend = (after.blend_ms - before.blend_ms) / frames;
  r.encode = (after.encode_ms - before.encode_ms) / frames;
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
  const std::vector<Size> sizes = {{100, 100}, {250, 200}, {400, 250}};
  std::printf(
      "edit-to-frame latency on loopback, %d closed-loop edits, %d-bit grid, Draco speed %d\n",
      edits, bits, speed);
  std::printf("%10s %9s %9s %9s %9s %9s %10s %8s\n", "vertices", "p50 ms", "p99 ms", "max ms",
              "solve ms", "blend ms", "encode ms", "B/vert");
  for (const Size& size : sizes) {
    LatencyResult r = run(size, edits, bits, speed);
    std::printf("%10ld %9.2f %9.2f %9.2f %9.3f %9.3f %10.3f %8.3f\n", r.vertices, r.p50, r.p99,
                r.max, r.solve, r.blend, r.encode, r.bytes_per_vertex);
    std::fflush(stdout);
  }
  return 0;
}
