// A throwaway PostgreSQL server for the tests: initdb + pg_ctl from Debian's postgresql-15
// (/usr/lib/postgresql/15/bin) in a fresh temp dir, listening on a free loopback port with its
// unix socket in that dir, trust authentication, fsync off (a test database). When the tests
// run as root it runs as the `postgres` user (`runuser -u postgres --`: PostgreSQL refuses
// root). Stopped (immediate) and its directory removed on destruction. tests/cluster/up.sh
// starts the cluster's PostgreSQL the same way in shell.
#pragma once

#include <memory>
#include <string>

namespace tp::test {

class PostgresServer {
 public:
  // The server, or nullptr with `why` set when PostgreSQL is not installed (the tests skip);
  // throws std::runtime_error when it is installed and does not start.
  static std::unique_ptr<PostgresServer> start(std::string& why);
  ~PostgresServer();
  PostgresServer(const PostgresServer&) = delete;
  PostgresServer& operator=(const PostgresServer&) = delete;

  int port() const { return port_; }
  // A new empty database (each test its own) and its libpq URI.
  std::string fresh_database();

 private:
  PostgresServer() = default;
  // Runs a shell command as the server's user; its exit status.
  int run(const std::string& command) const;

  std::string dir_;
  int port_ = 0;
  int databases_ = 0;
  bool as_postgres_ = false;
};

}  // namespace tp::test
