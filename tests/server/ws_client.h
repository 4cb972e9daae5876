// A small blocking WebSocket client for the integration tests (Beast), with timeouts on every
// read so a failing server makes a test fail instead of hang.
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace tp::test {

struct WsMessage {
  bool binary = false;
  std::string data;
  nlohmann::json json() const { return nlohmann::json::parse(data); }
  std::vector<std::uint8_t> bytes() const { return {data.begin(), data.end()}; }
};

class WsClient {
 public:
  WsClient();
  ~WsClient();

  // Connects and upgrades; on refusal returns the HTTP status (and keeps the body), 101 on success.
  int connect(int port, const std::string& target);
  const std::string& refusal_body() const { return refusal_body_; }
  void send_text(const std::string& text);
  void send_binary(const std::string& bytes);
  // nullopt on timeout or when the connection is closed.
  std::optional<WsMessage> read(std::chrono::milliseconds timeout = std::chrono::seconds(10));
  // Reads until a message satisfies `pred`, skipping others; nullopt on timeout.
  template <typename Pred>
  std::optional<WsMessage> read_until(
      Pred pred, std::chrono::milliseconds timeout = std::chrono::seconds(20)) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline) {
      auto m = read(std::chrono::duration_cast<std::chrono::milliseconds>(
          deadline - std::chrono::steady_clock::now()));
      if (!m) return std::nullopt;
      if (pred(*m)) return m;
    }
    return std::nullopt;
  }
  bool closed() const { return closed_; }
  int close_code() const { return close_code_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::string refusal_body_;
  bool closed_ = false;
  int close_code_ = 0;
};

}  // namespace tp::test
