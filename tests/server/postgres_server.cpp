// Throwaway PostgreSQL server for the tests.
#include "postgres_server.h"

#include <libpq-fe.h>
#include <pwd.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <random>
#include <stdexcept>

#include "free_port.h"

namespace tp::test {
namespace {

const char* const kBin = "/usr/lib/postgresql/15/bin";

}  // namespace

std::unique_ptr<PostgresServer> PostgresServer::start(std::string& why) {
  const std::string bin = kBin;
  if (!std::filesystem::exists(bin + "/initdb") || !std::filesystem::exists(bin + "/pg_ctl")) {
    why = "PostgreSQL 15 is not installed (" + bin + "/initdb): apt-get install postgresql-15";
    return nullptr;
  }
  std::unique_ptr<PostgresServer> server(new PostgresServer());
  server->as_postgres_ = ::geteuid() == 0;
  std::mt19937_64 rng(std::random_device{}());
  server->dir_ =
      (std::filesystem::temp_directory_path() / ("tensepose-pg-" + std::to_string(rng()))).string();
  std::filesystem::create_directories(server->dir_);
  if (server->as_postgres_) {
    const passwd* user = ::getpwnam("postgres");
    if (user == nullptr) throw std::runtime_error("running as root and there is no postgres user");
    if (::chown(server->dir_.c_str(), user->pw_uid, user->pw_gid) != 0) {
      throw std::runtime_error("cannot chown " + server->dir_ + " to postgres");
    }
  }
  server->port_ = free_port();
  const std::string& d = server->dir_;
  if (server->run(bin + "/initdb -D " + d + "/data -U postgres --auth=trust -E UTF8 --no-sync" +
                  " >" + d + "/initdb.log 2>&1") != 0) {
    throw std::runtime_error("initdb failed: see " + d + "/initdb.log");
  }
  if (server->run(bin + "/pg_ctl -D " + d + "/data -l " + d + "/server.log -w -o '-p " +
                  std::to_string(server->port_) + " -k " + d +
                  " -c listen_addresses=127.0.0.1 -c fsync=off' start >/dev/null") != 0) {
    throw std::runtime_error("pg_ctl start failed: see " + d + "/server.log");
  }
  return server;
}

PostgresServer::~PostgresServer() {
  run(std::string(kBin) + "/pg_ctl -D " + dir_ + "/data -m immediate -w stop >/dev/null 2>&1");
  std::error_code ignored;
  std::filesystem::remove_all(dir_, ignored);
}

int PostgresServer::run(const std::string& command) const {
  const std::string line =
      as_postgres_ ? "runuser -u postgres -- sh -c \"" + command + "\"" : command;
  return std::system(line.c_str());
}

std::string PostgresServer::fresh_database() {
  const std::string base = "postgresql://postgres@127.0.0.1:" + std::to_string(port_) + "/";
  const std::string name = "t" + std::to_string(++databases_);
  PGconn* conn = PQconnectdb((base + "postgres").c_str());
  PGresult* result = PQexec(conn, ("CREATE DATABASE " + name).c_str());
  const bool ok = PQresultStatus(result) == PGRES_COMMAND_OK;
  const std::string error = PQerrorMessage(conn);
  PQclear(result);
  PQfinish(conn);
  if (!ok) throw std::runtime_error("CREATE DATABASE failed: " + error);
  return base + name;
}

}  // namespace tp::test
