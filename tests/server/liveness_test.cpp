// Liveness and readiness of the real tensepose-server (issue 12): a restart answers /health
// before its stored sessions are loaded (they load on demand or in the background), the
// WebSocket accept loop
// survives running out of file descriptors, connections past --max-ws-connections are closed,
// GET /ready says not ready while the store cannot take a write or the server drains, GET
// /health stays the liveness answer, SIGHUP reopens the log file.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <signal.h>
#include <sqlite3.h>
#include <sys/socket.h>
#include <unistd.h>

#include <fstream>
#include <iterator>
#include <sstream>
#include <thread>

#include "http_api.h"
#include "server_process.h"

namespace tp::test {
namespace {

using namespace std::chrono_literals;

// The first bytes the WebSocket port answers to a request for an unknown path ("" when it
// does not answer within 2 s or closes at once).
std::string ws_port_answer(int port) {
  const int fd = connect_to(port);
  if (fd < 0) return "";
  const std::string request = "GET /nope HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n";
  ::send(fd, request.data(), request.size(), MSG_NOSIGNAL);
  char buffer[64] = {};
  const ssize_t n = ::recv(fd, buffer, sizeof buffer - 1, 0);
  ::close(fd);
  return n > 0 ? std::string(buffer, static_cast<std::size_t>(n)) : "";
}

// The ports are bound before the stored sessions load: a liveness probe sees a restart alive
// while its sessions (weights recomputed for each) are still loading. Ordering, not time: the
// first /health answer (the one ServerProcess waits for) must come while sessions are pending.
TEST(Liveness, ARestartAnswersHealthBeforeItsStoredSessionsAreLoaded) {
  ServerProcess server;
  Api api(server.port());
  std::vector<Created> sessions;
  for (int i = 0; i < 6; ++i) sessions.push_back(api.create_sample("creature"));
  ASSERT_EQ(server.stop(), 0);
  ServerProcess restarted({}, server.data_dir());
  Api again(restarted.port());
  const json health = json::parse(again.call("GET", "/api/v1/health")->body);
  EXPECT_GT(health.value("restore_pending", 0), 0)
      << "every stored session was loaded before /health answered: " << health.dump();
  // A pending session loads on its first request (waiting for that one), weights included.
  const Created& last = sessions.back();
  auto res = again.call("GET", "/api/v1/sessions/" + last.id, last.token);
  ASSERT_EQ(res->status, 200) << res->body;
  EXPECT_TRUE(json::parse(res->body)["weights"].get<bool>());
  // The background thread loads the others; a wrong token loads nothing and finds nothing.
  EXPECT_TRUE(eventually(
      [&] {
        return json::parse(again.call("GET", "/api/v1/health")->body)["restore_pending"] == 0;
      },
      120s));
  for (const auto& s : sessions) {
    EXPECT_EQ(again.call("GET", "/api/v1/sessions/" + s.id, s.token)->status, 200);
    expect_error(again.call("GET", "/api/v1/sessions/" + s.id, "wrong"), 404, "not_found");
  }
}

TEST(Liveness, WebSocketAcceptLoopSurvivesRunningOutOfDescriptors) {
  ServerProcess server({}, {}, 64);
  std::vector<int> held;
  for (int i = 0; i < 100; ++i) {
    const int fd = connect_to(server.ws_port());  // queued by the kernel past the server's limit
    if (fd >= 0) held.push_back(fd);
  }
  std::this_thread::sleep_for(500ms);  // the server accepts until EMFILE
  for (int fd : held) ::close(fd);
  EXPECT_TRUE(eventually([&] {
    return ws_port_answer(server.ws_port()).rfind("HTTP/1.1 404", 0) == 0;
  })) << "the WebSocket port no longer answers";
  Api api(server.port());
  EXPECT_TRUE(eventually([&] {
    auto res = api.call("GET", "/api/v1/ready");
    return res && res->status == 200;
  }));
  EXPECT_EQ(api.call("GET", "/api/v1/health")->status, 200);
}

TEST(Liveness, ConnectionsPastTheCapAreClosedAndTheCapFreesUp) {
  ServerProcess server({"--max-ws-connections", "2"});
  const int a = connect_to(server.ws_port());
  const int b = connect_to(server.ws_port());
  std::this_thread::sleep_for(300ms);
  EXPECT_EQ(ws_port_answer(server.ws_port()), "");  // closed at accept
  ::close(a);
  EXPECT_TRUE(
      eventually([&] { return ws_port_answer(server.ws_port()).rfind("HTTP/1.1 404", 0) == 0; }));
  ::close(b);
}

TEST(Liveness, ReadyFollowsTheStoreWhileHealthStaysOk) {
  ServerProcess server;
  Api api(server.port());
  auto ready = api.call("GET", "/api/v1/ready");
  ASSERT_TRUE(ready);
  EXPECT_EQ(ready->status, 200) << ready->body;
  EXPECT_EQ(ready->get_header_value("Cache-Control"), "no-store");
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open((server.data_dir() / "sessions.db").c_str(), &db), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(db, "BEGIN EXCLUSIVE", nullptr, nullptr, nullptr), SQLITE_OK);
  const auto sent = std::chrono::steady_clock::now();
  ready = api.call("GET", "/api/v1/ready");
  const auto took = std::chrono::steady_clock::now() - sent;
  ASSERT_TRUE(ready);
  EXPECT_EQ(ready->status, 503);
  EXPECT_FALSE(json::parse(ready->body)["checks"]["store_writable"].get<bool>());
  EXPECT_LT(took, 1s);  // the probe does not wait for the lock (a prober's timeout would)
  EXPECT_EQ(api.call("GET", "/api/v1/health")->status, 200);
  sqlite3_exec(db, "ROLLBACK", nullptr, nullptr, nullptr);
  sqlite3_close(db);
  EXPECT_EQ(api.call("GET", "/api/v1/ready")->status, 200);
}

TEST(Liveness, SigtermMakesTheServerNotReadyWhileItDrains) {
  ServerProcess server({"--drain-grace", "2"});
  Api api(server.port());
  server.signal(SIGTERM);
  std::this_thread::sleep_for(300ms);
  auto ready = api.call("GET", "/api/v1/ready");
  ASSERT_TRUE(ready);
  EXPECT_EQ(ready->status, 503);
  EXPECT_TRUE(json::parse(ready->body)["checks"]["draining"].get<bool>());
  EXPECT_EQ(api.call("GET", "/api/v1/health")->status, 200);
  EXPECT_EQ(server.wait(), 0);
}

TEST(Liveness, SighupReopensTheLogFile) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("tensepose-log-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  ServerProcess server({"--log-file", (dir / "server.log").string()});
  std::filesystem::rename(dir / "server.log", dir / "server.log.1");  // as logrotate does
  server.signal(SIGHUP);
  Api api(server.port());
  EXPECT_TRUE(eventually([&] {
    api.call("GET", "/api/v1/health");
    std::ifstream in(dir / "server.log");
    const std::string text{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
    return text.find("\"log_reopened\"") != std::string::npos;
  }));
  server.stop();
  std::filesystem::remove_all(dir);
}

TEST(Liveness, MetricsHaveHelpForEverySeriesAndTheProcessGauges) {
  ServerProcess server;
  Api api(server.port());
  const std::string text = api.call("GET", "/api/v1/metrics")->body;
  std::istringstream lines(text);
  std::string line, last_help;
  int types = 0;
  while (std::getline(lines, line)) {
    if (line.rfind("# HELP ", 0) == 0) last_help = line.substr(7, line.find(' ', 7) - 7);
    if (line.rfind("# TYPE ", 0) == 0) {
      ++types;
      EXPECT_EQ(line.substr(7, line.find(' ', 7) - 7), last_help) << line;
    }
  }
  EXPECT_GT(types, 15);
  for (const char* series : {"tensepose_store_errors_total 0", "tensepose_restore_failures_total 0",
                             "tensepose_worker_queue_depth ", "tensepose_resident_memory_bytes ",
                             "tensepose_open_fds "}) {
    EXPECT_NE(text.find(std::string("\n") + series), std::string::npos) << series;
  }
}

}  // namespace
}  // namespace tp::test
