// Starts the real tensepose-server binary on free loopback ports with a temporary data
// directory, waits until /health answers, and stops it with SIGTERM (or SIGKILL) on request.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "free_port.h"

namespace tp::test {

class ServerProcess {
 public:
  // extra: more flags (e.g. {"--max-body-bytes", "1000"}). data_dir empty: a fresh temp dir.
  // fd_limit > 0: the server's RLIMIT_NOFILE.
  explicit ServerProcess(std::vector<std::string> extra = {}, std::filesystem::path data_dir = {},
                         int fd_limit = 0);
  ~ServerProcess();
  ServerProcess(const ServerProcess&) = delete;
  ServerProcess& operator=(const ServerProcess&) = delete;

  int port() const { return port_; }
  pid_t pid() const { return pid_; }
  int ws_port() const { return ws_port_; }
  const std::filesystem::path& data_dir() const { return data_dir_; }
  // SIGTERM and wait; returns the exit status (0 for a clean stop).
  int stop();
  void kill9();
  void signal(int sig);
  // waitpid for the exit status, after a signal sent with signal().
  int wait();

 private:
  pid_t pid_ = -1;
  int port_ = 0;
  int ws_port_ = 0;
  std::filesystem::path data_dir_;
  bool own_dir_ = false;
};

// A TCP connection to 127.0.0.1:port with a 2 s receive timeout; -1 when refused.
int connect_to(int port);
// Polls `check` every 20 ms until it holds or `within` passed; returns its last answer. For
// states the server reaches by itself (a connection closed, a session loaded), not for time.
bool eventually(const std::function<bool()>& check,
                std::chrono::milliseconds within = std::chrono::seconds(5));

}  // namespace tp::test
