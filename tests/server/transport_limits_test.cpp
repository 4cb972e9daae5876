// The HTTP transport's limits against the real tensepose-server binary (issue 12): request
// bodies bounded before any handler runs, whatever their framing (Content-Length, chunked) or
// encoding (gzip), and `Cache-Control: no-store` on every response.
#include <gtest/gtest.h>
#include <httplib.h>
#include <zlib.h>

#include <fstream>
#include <string>

#include "http_api.h"
#include "server_process.h"

namespace tp::test {
namespace {

// gzip of `zeros` zero bytes, streamed (the input is never in memory at once).
std::string gzip_of_zeros(std::size_t zeros) {
  z_stream z{};
  EXPECT_EQ(deflateInit2(&z, 9, Z_DEFLATED, 15 + 16, 9, Z_DEFAULT_STRATEGY), Z_OK);
  const std::string block(1 << 20, '\0');
  std::string out;
  char buffer[1 << 16];
  for (std::size_t left = zeros; left > 0 || z.avail_in > 0;) {
    if (z.avail_in == 0) {
      const std::size_t n = std::min(left, block.size());
      z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(block.data()));
      z.avail_in = static_cast<uInt>(n);
      left -= n;
    }
    z.next_out = reinterpret_cast<Bytef*>(buffer);
    z.avail_out = sizeof buffer;
    deflate(&z, Z_NO_FLUSH);
    out.append(buffer, sizeof buffer - z.avail_out);
  }
  int rc = Z_OK;
  while (rc != Z_STREAM_END) {
    z.next_out = reinterpret_cast<Bytef*>(buffer);
    z.avail_out = sizeof buffer;
    rc = deflate(&z, Z_FINISH);
    out.append(buffer, sizeof buffer - z.avail_out);
  }
  deflateEnd(&z);
  return out;
}

// The server's peak resident memory (VmHWM), in bytes.
std::size_t peak_rss(pid_t pid) {
  std::ifstream status("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind("VmHWM:", 0) == 0) return std::stoull(line.substr(6)) * 1024;
  }
  return 0;
}

TEST(TransportLimits, GzipBombIsRefusedWith413BeforeItIsInflated) {
  // The issue's repro: 300 MB of zeros in ~0.3 MB of gzip (level 9) on POST /sessions, which
  // needs no token. With an 8 MB limit the server may hold 8 MB of inflated body, never 300.
  ServerProcess server({"--max-body-bytes", "8000000"});
  const std::string bomb = gzip_of_zeros(300u << 20);
  ASSERT_LT(bomb.size(), 2'000'000u);
  Api api(server.port());
  auto res = api.call("POST", "/api/v1/sessions", "", bomb, "application/json",
                      {{"Content-Encoding", "gzip"}});
  expect_error(res, 413, "payload_too_large");
  // Baseline RSS is ~30 MB; the body may cost the limit a few times over (string growth), not
  // the 300 MB it inflates to.
  EXPECT_LT(peak_rss(server.pid()), 120u << 20);
  EXPECT_EQ(api.call("GET", "/api/v1/health")->status, 200);
}

TEST(TransportLimits, GzipBodyWithinTheLimitIsDecodedForTheHandler) {
  ServerProcess server;
  Api api(server.port());
  const std::string sample = R"({"sample":"bar"})";
  std::string gz;
  {
    z_stream z{};
    deflateInit2(&z, 6, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY);
    char buffer[4096];
    z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(sample.data()));
    z.avail_in = static_cast<uInt>(sample.size());
    z.next_out = reinterpret_cast<Bytef*>(buffer);
    z.avail_out = sizeof buffer;
    ASSERT_EQ(deflate(&z, Z_FINISH), Z_STREAM_END);
    gz.assign(buffer, sizeof buffer - z.avail_out);
    deflateEnd(&z);
  }
  auto res = api.call("POST", "/api/v1/sessions", "", gz, "application/json",
                      {{"Content-Encoding", "gzip"}});
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 201) << res->body;
  // Truncated gzip: 400, not a session from half a body.
  expect_error(api.call("POST", "/api/v1/sessions", "", gz.substr(0, gz.size() / 2),
                        "application/json", {{"Content-Encoding", "gzip"}}),
               400, "parse_error");
  expect_error(api.call("POST", "/api/v1/sessions", "", sample, "application/json",
                        {{"Content-Encoding", "compress"}}),
               415, "unsupported_format");
}

TEST(TransportLimits, ChunkedBodyPastTheLimitIsRefusedWith413) {
  // Chunked bodies carry no Content-Length: cpp-httplib alone reads them whole.
  ServerProcess server({"--max-body-bytes", "1000000"});
  httplib::Client client("127.0.0.1", server.port());
  client.set_read_timeout(30, 0);
  std::size_t sent = 0;
  const std::string chunk(64 * 1024, ' ');
  auto res = client.Post(
      "/api/v1/sessions",
      [&](std::size_t, httplib::DataSink& sink) {
        if (sent >= 1'500'000) {
          sink.done();
          return true;
        }
        sent += chunk.size();
        return sink.write(chunk.data(), chunk.size());
      },
      "application/json");
  expect_error(res, 413, "payload_too_large");
  // Gzip inside chunks: bounded by the decoded size.
  const std::string bomb = gzip_of_zeros(50u << 20);
  std::size_t at = 0;
  auto gz = client.Post(
      "/api/v1/sessions", {{"Content-Encoding", "gzip"}},
      [&](std::size_t, httplib::DataSink& sink) {
        if (at >= bomb.size()) {
          sink.done();
          return true;
        }
        const std::size_t n = std::min<std::size_t>(8192, bomb.size() - at);
        at += n;
        return sink.write(bomb.data() + at - n, n);
      },
      "application/json");
  expect_error(gz, 413, "payload_too_large");
  Api api(server.port());
  EXPECT_EQ(api.call("GET", "/api/v1/health")->status, 200);
}

TEST(TransportLimits, EveryResponseCarriesCacheControlNoStore) {
  ServerProcess server({"--max-body-bytes", "1000"});
  Api api(server.port());
  Created s = api.create_sample("bar");
  const std::string big(5000, ' ');
  const std::vector<httplib::Result> responses = [&] {
    std::vector<httplib::Result> out;
    out.push_back(api.call("GET", "/api/v1/health"));
    out.push_back(api.call("GET", "/api/v1/metrics"));
    out.push_back(api.call("GET", "/"));  // the UI's static files
    out.push_back(api.call("GET", "/api/v1/sessions/" + s.id, s.token));
    out.push_back(api.call("GET", "/api/v1/sessions/" + s.id));              // 401
    out.push_back(api.call("GET", "/api/v1/nope"));                          // 404
    out.push_back(api.call("POST", "/api/v1/health"));                       // 405
    out.push_back(api.call("POST", "/api/v1/sessions", "", "{"));            // 400
    out.push_back(api.call("POST", "/api/v1/sessions", "", big));            // 413
    out.push_back(api.call("DELETE", "/api/v1/sessions/" + s.id, s.token));  // 204
    return out;
  }();
  for (const auto& res : responses) {
    ASSERT_TRUE(res);
    EXPECT_EQ(res->get_header_value("Cache-Control"), "no-store") << res->status;
  }
}

}  // namespace
}  // namespace tp::test
