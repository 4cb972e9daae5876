// Overload and budgets of the real tensepose-server (issue 12): heavy work past its slots and
// queue is refused with 503 server_busy while /health and /metrics answer, connections past
// --max-http-connections are refused, slow clients past --http-threads do not delay /health,
// session creation is rate limited per client and bounded
// by the memory budget, deleting a session stops its running weights, a log output that takes
// nothing never blocks a request.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <thread>

#include "http_api.h"
#include "server_process.h"

namespace tp::test {
namespace {

using namespace std::chrono_literals;

const std::string kCreature = json{{"sample", "creature"}}.dump();

// One heavy-work slot and one queue place, six heavy requests at once (creature sessions:
// weights computed at creation): one runs, one waits, the others are refused at once with
// server_busy. While the slot and the queue are both taken, /health and /metrics answer.
TEST(Overload, HeavyWorkPastItsSlotAndQueueIs503ServerBusyWhileHealthAnswers) {
  ServerProcess server(
      {"--http-threads", "4", "--heavy-workers", "1", "--heavy-queue", "1", "--session-rate", "0"});
  std::atomic<int> created{0}, busy{0}, other{0};
  std::atomic<bool> retry_after{true};
  std::vector<std::thread> clients;
  for (int i = 0; i < 6; ++i) {
    clients.emplace_back([&] {
      Api api(server.port());
      auto res = api.call("POST", "/api/v1/sessions", "", kCreature);
      if (res && res->status == 201) {
        ++created;
      } else if (res && res->status == 503 &&
                 json::parse(res->body)["error"]["code"] == "server_busy") {
        ++busy;
        if (res->get_header_value("Retry-After").empty()) retry_after = false;
      } else {
        ++other;
      }
    });
  }
  Api api(server.port());
  bool saw_full = eventually(
      [&] {
        return metric(api, "tensepose_heavy_running") == 1 &&
               metric(api, "tensepose_heavy_queue_depth") == 1;
      },
      60s);
  // That /metrics answer came while the slot and the queue were taken; so does this one.
  auto health = api.call("GET", "/api/v1/health");
  for (auto& t : clients) t.join();
  EXPECT_TRUE(saw_full) << "the slot and the queue were never both taken";
  ASSERT_TRUE(health);
  EXPECT_EQ(health->status, 200);
  EXPECT_GE(busy.load(), 1) << "created " << created << ", other " << other;
  EXPECT_GE(created.load(), 1);
  EXPECT_EQ(other.load(), 0);
  EXPECT_TRUE(retry_after.load());
  EXPECT_EQ(metric(api, "tensepose_heavy_refused"), busy.load());
}

// Connections are accepted in order: with two idle ones open (each holding a place, as a
// slow client would), the third is answered 503 server_busy; once they close, it is served.
TEST(Overload, ConnectionsPastTheCapAre503ServerBusy) {
  ServerProcess server({"--max-http-connections", "2", "--http-threads", "4"});
  Api api(server.port());
  ASSERT_EQ(api.call("GET", "/api/v1/health")->status, 200);
  // The check above held a place until its connection closed: wait until it is given back.
  ASSERT_TRUE(eventually([&] { return metric(api, "tensepose_http_connections") <= 1; }, 60s));
  const int a = connect_to(server.port());
  const int b = connect_to(server.port());
  ASSERT_GE(a, 0);
  ASSERT_GE(b, 0);
  auto refused = api.call("GET", "/api/v1/health");
  expect_error(refused, 503, "server_busy");
  ::close(a);
  ::close(b);
  EXPECT_TRUE(eventually(
      [&] {
        auto res = api.call("GET", "/api/v1/health");
        return res && res->status == 200;
      },
      60s));
  // The /metrics call may itself be shed while a closed connection's place is not yet given back
  // (metric() is then -1): ask until it is answered.
  EXPECT_TRUE(eventually([&] { return metric(api, "tensepose_http_shed_connections") >= 1; }, 60s));
}

// Slow clients (slowloris): more of them than --http-threads, each with half a request header
// sent, held open far longer than the test waits (--read-timeout 600). /health answers while
// every one of them is still connected (each holds an overflow thread, not a pool thread); with
// a fixed pool it would wait for a slow client to time out.
TEST(Overload, SlowClientsPastTheHttpThreadsDoNotDelayHealth) {
  ServerProcess server({"--http-threads", "2", "--read-timeout", "600"});
  std::vector<int> slow;
  for (int i = 0; i < 6; ++i) {
    const int fd = connect_to(server.port());
    ASSERT_GE(fd, 0);
    const std::string half = "GET /api/v1/health HTTP/1.1\r\nHost: slow\r\nX-Slow: ";
    ASSERT_EQ(::send(fd, half.data(), half.size(), MSG_NOSIGNAL),
              static_cast<ssize_t>(half.size()));
    slow.push_back(fd);
  }
  // Read timeout 60 s, far below the slow clients' 600 s: a /metrics or /health that has to wait
  // for a thread fails. All six are being served (the seventh connection is the /metrics call).
  Api api(server.port());
  ASSERT_TRUE(api.call("GET", "/api/v1/metrics"))
      << "/metrics did not answer while the slow clients held their connections";
  ASSERT_TRUE(eventually([&] { return metric(api, "tensepose_http_connections") >= 7; }, 60s))
      << "the slow clients' connections are not all being served";
  EXPECT_GE(metric(api, "tensepose_http_overflow_threads"), 4);
  auto health = api.call("GET", "/api/v1/health");
  ASSERT_TRUE(health) << "/health did not answer while the slow clients held their connections";
  EXPECT_EQ(health->status, 200);
  auto ready = api.call("GET", "/api/v1/ready");
  ASSERT_TRUE(ready);
  EXPECT_EQ(ready->status, 200);
  for (const int fd : slow) {
    char byte;
    // Still open: nothing to read yet (EAGAIN), not closed (0).
    EXPECT_EQ(::recv(fd, &byte, 1, MSG_DONTWAIT), -1);
    ::close(fd);
  }
  EXPECT_TRUE(eventually([&] { return metric(api, "tensepose_http_overflow_threads") == 0; }, 60s))
      << "the overflow threads did not end with their connections";
}

TEST(Overload, SessionCreationPastTheRateIs429RateLimited) {
  ServerProcess server({"--session-rate", "3"});
  Api api(server.port());
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(api.call("POST", "/api/v1/sessions?format=obj", "", cube_obj(), "model/obj")->status,
              201);
  }
  auto refused = api.call("POST", "/api/v1/sessions?format=obj", "", cube_obj(), "model/obj");
  expect_error(refused, 429, "rate_limited");
  // One creation comes back every 60/3 s: the client is told to wait at least a second.
  EXPECT_GE(std::stoi(refused->get_header_value("Retry-After")), 1);
  EXPECT_EQ(metric(api, "tensepose_sessions"), 3);
}

// The creature sample is estimated at ~11.5 MB (16396 vertices, 32788 faces): a 20 MB budget
// takes one, refuses the second before any work, and takes one again once the first is gone.
TEST(Overload, ASessionPastTheMemoryBudgetIs503MemoryBudgetAndChangesNothing) {
  ServerProcess server({"--memory-budget-mb", "20", "--session-rate", "0"});
  Api api(server.port());
  Created first = api.create_sample("creature");
  const double used = metric(api, "tensepose_memory_budget_used_bytes");
  EXPECT_GT(used, 0);
  expect_error(api.call("POST", "/api/v1/sessions", "", kCreature), 503, "memory_budget");
  EXPECT_EQ(metric(api, "tensepose_sessions"), 1);
  EXPECT_EQ(metric(api, "tensepose_memory_budget_used_bytes"), used);
  // A small one still fits.
  EXPECT_EQ(api.call("POST", "/api/v1/sessions?format=obj", "", cube_obj(), "model/obj")->status,
            201);
  EXPECT_EQ(api.call("DELETE", "/api/v1/sessions/" + first.id, first.token)->status, 204);
  EXPECT_TRUE(eventually(
      [&] {
        auto res = api.call("POST", "/api/v1/sessions", "", kCreature);
        return res && res->status == 201;
      },
      60s));
}

// A DELETE while POST /weights runs stops the computation: it ends without a result (the
// weights histogram counts only finished computations) and the POST answers not_found.
TEST(Overload, DeletingASessionStopsItsRunningWeights) {
  ServerProcess server;
  Api api(server.port());
  Created s = api.create_sample("creature");
  const double finished = metric(api, "tensepose_weights_seconds_count");
  std::optional<httplib::Result> weights;
  std::thread post([&] {
    Api own(server.port());
    weights = own.call("POST", "/api/v1/sessions/" + s.id + "/weights", s.token);
  });
  ASSERT_TRUE(eventually(
      [&] {
        auto res = api.call("GET", "/api/v1/sessions/" + s.id, s.token);
        return res && res->status == 200 && json::parse(res->body)["weights_running"] == true;
      },
      60s));
  EXPECT_EQ(api.call("DELETE", "/api/v1/sessions/" + s.id, s.token)->status, 204);
  post.join();
  ASSERT_TRUE(weights && *weights);
  expect_error(*weights, 404, "not_found");
  EXPECT_EQ(metric(api, "tensepose_weights_seconds_count"), finished);
}

// The log goes to a FIFO that nobody reads: its 64 KiB buffer fills after a few hundred lines.
// Requests (each one logged) go on being answered; the lines that did not fit are counted.
TEST(Overload, ALogOutputThatTakesNothingNeverBlocksARequest) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("tensepose-fifo-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto fifo = dir / "log";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const int reader = ::open(fifo.c_str(), O_RDONLY | O_NONBLOCK);  // lets the server open it
  ASSERT_GE(reader, 0);
  {
    ServerProcess server({"--log-file", fifo.string()});
    Api api(server.port());
    // 10000 requests log ~1.5 MB: past the pipe buffer and past the 8192-line queue.
    int unanswered = -1;
    for (int i = 0; i < 10000 && unanswered < 0; ++i) {
      auto res = api.call("GET", "/api/v1/health");
      if (!res || res->status != 200) unanswered = i;
    }
    EXPECT_EQ(unanswered, -1) << "a request got no answer";
    if (unanswered < 0) {
      EXPECT_GT(metric(api, "tensepose_log_dropped_lines"), 0);
    }
    server.kill9();  // a server blocked on its log would not stop on SIGTERM
  }
  ::close(reader);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace tp::test
