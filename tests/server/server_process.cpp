// Child process management for the integration tests.
#include "server_process.h"

#include <arpa/inet.h>
#include <httplib.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <random>
#include <stdexcept>
#include <thread>

namespace tp::test {

ServerProcess::ServerProcess(std::vector<std::string> extra, std::filesystem::path data_dir,
                             int fd_limit) {
  if (data_dir.empty()) {
    std::mt19937_64 rng(std::random_device{}());
    data_dir = std::filesystem::temp_directory_path() / ("tensepose-it-" + std::to_string(rng()));
    own_dir_ = true;
  }
  data_dir_ = data_dir;
  port_ = free_port();
  do {
    ws_port_ = free_port();
  } while (ws_port_ == port_);
  // TENSEPOSE_TEST_SERVER runs another build (e.g. the main branch's, to see a test fail there).
  const char* binary = std::getenv("TENSEPOSE_TEST_SERVER");
  std::vector<std::string> args = {binary ? binary : TENSEPOSE_SERVER_BINARY,
                                   "--port",
                                   std::to_string(port_),
                                   "--ws-port",
                                   std::to_string(ws_port_),
                                   "--data",
                                   data_dir_.string(),
                                   "--host",
                                   "127.0.0.1",
                                   "--stats-interval",
                                   "200"};
  args.insert(args.end(), extra.begin(), extra.end());
  pid_ = ::fork();
  if (pid_ == 0) {
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    if (fd_limit > 0) {
      const rlimit limit{static_cast<rlim_t>(fd_limit), static_cast<rlim_t>(fd_limit)};
      ::setrlimit(RLIMIT_NOFILE, &limit);
    }
    if (std::getenv("TENSEPOSE_TEST_SERVER_LOGS") == nullptr) {
      int null = ::open("/dev/null", O_WRONLY);
      ::dup2(null, STDERR_FILENO);
    }
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  httplib::Client client("127.0.0.1", port_);
  client.set_connection_timeout(0, 200000);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (std::chrono::steady_clock::now() < deadline) {
    if (auto res = client.Get("/api/v1/health"); res && res->status == 200) return;
    int status = 0;
    if (::waitpid(pid_, &status, WNOHANG) == pid_) {
      pid_ = -1;
      throw std::runtime_error("tensepose-server exited at start");
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  throw std::runtime_error("tensepose-server did not answer /health");
}

ServerProcess::~ServerProcess() {
  stop();
  if (own_dir_) std::filesystem::remove_all(data_dir_);
}

int ServerProcess::stop() {
  if (pid_ <= 0) return 0;
  ::kill(pid_, SIGTERM);
  int status = 0;
  ::waitpid(pid_, &status, 0);
  pid_ = -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

void ServerProcess::signal(int sig) {
  if (pid_ > 0) ::kill(pid_, sig);
}

int ServerProcess::wait() {
  if (pid_ <= 0) return 0;
  int status = 0;
  ::waitpid(pid_, &status, 0);
  pid_ = -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

void ServerProcess::kill9() {
  if (pid_ <= 0) return;
  ::kill(pid_, SIGKILL);
  int status = 0;
  ::waitpid(pid_, &status, 0);
  pid_ = -1;
}

int connect_to(int port) {
  int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  addr.sin_port = htons(static_cast<std::uint16_t>(port));
  if (::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    ::close(fd);
    return -1;
  }
  timeval timeout{2, 0};
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof timeout);
  return fd;
}

bool eventually(const std::function<bool()>& check, std::chrono::milliseconds within) {
  const auto deadline = std::chrono::steady_clock::now() + within;
  while (std::chrono::steady_clock::now() < deadline) {
    if (check()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return check();
}

}  // namespace tp::test
