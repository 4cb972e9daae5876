// Structured one-line logs to stderr.
#include "log.h"

#include <chrono>
#include <cstdio>
#include <ctime>
#include <mutex>
#include <stdexcept>
#include <string>

namespace tp::server {
namespace {

std::mutex& log_mutex() {
  static std::mutex mutex;
  return mutex;
}
std::string log_path;           // log_mutex()
std::FILE* log_file = nullptr;  // log_mutex(); nullptr: stderr

}  // namespace

void set_log_file(const std::string& path) {
  std::lock_guard lock(log_mutex());
  std::FILE* opened = path.empty() ? nullptr : std::fopen(path.c_str(), "a");
  if (!path.empty() && !opened) throw std::runtime_error("cannot open log file " + path);
  if (log_file) std::fclose(log_file);
  log_file = opened;
  log_path = path;
}

void reopen_log() {
  std::lock_guard lock(log_mutex());
  if (!log_file) return;
  if (std::FILE* opened = std::fopen(log_path.c_str(), "a")) {
    std::fclose(log_file);
    log_file = opened;
  }
}

void log_event(std::string_view level, std::string_view event, nlohmann::json fields) {
  using namespace std::chrono;
  const auto now = system_clock::now();
  const std::time_t seconds = system_clock::to_time_t(now);
  const auto millis = duration_cast<milliseconds>(now.time_since_epoch()).count() % 1000;
  std::tm utc{};
  gmtime_r(&seconds, &utc);
  char stamp[64];
  std::snprintf(stamp, sizeof stamp, "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", utc.tm_year + 1900,
                utc.tm_mon + 1, utc.tm_mday, utc.tm_hour, utc.tm_min, utc.tm_sec,
                static_cast<int>(millis));
  nlohmann::json line = {{"ts", stamp}, {"level", level}, {"event", event}};
  if (fields.is_object()) line.update(fields);
  const std::string text =
      line.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
  std::lock_guard lock(log_mutex());
  std::FILE* out = log_file ? log_file : stderr;
  std::fputs(text.c_str(), out);
  if (log_file) std::fflush(log_file);
}

}  // namespace tp::server
