// Structured one-line logs, written by one background thread: log_event formats the line and
// queues it (at most kQueueLines), so a request thread never waits for the disk, a full pipe
// or a stalled terminal. A line that finds the queue full is dropped and counted.
#include "log.h"

#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <ctime>
#include <deque>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>

namespace tp::server {
namespace {

constexpr std::size_t kQueueLines = 8192;

struct LogState {
  std::mutex file_mutex;      // the file and the writes to it
  std::string path;           // file_mutex
  std::FILE* file = nullptr;  // file_mutex; nullptr: stderr
  std::mutex queue_mutex;     // the fields below
  std::condition_variable wake;
  std::condition_variable drained;
  std::deque<std::string> lines;
  bool writing = false;  // the writer holds lines it took from the queue
  std::size_t dropped = 0;
  bool started = false;
};

LogState& state() {
  static LogState* s = new LogState;  // never destroyed: the writer may outlive main
  return *s;
}

void write_lines() {
  LogState& s = state();
  for (;;) {
    std::deque<std::string> batch;
    {
      std::unique_lock lock(s.queue_mutex);
      s.wake.wait(lock, [&] { return !s.lines.empty(); });
      batch.swap(s.lines);
      s.writing = true;
    }
    {
      std::lock_guard lock(s.file_mutex);
      std::FILE* out = s.file ? s.file : stderr;
      for (const std::string& line : batch) std::fputs(line.c_str(), out);
      std::fflush(out);
    }
    {
      std::lock_guard lock(s.queue_mutex);
      s.writing = false;
    }
    s.drained.notify_all();
  }
}

}  // namespace

void set_log_file(const std::string& path) {
  LogState& s = state();
  std::lock_guard lock(s.file_mutex);
  std::FILE* opened = path.empty() ? nullptr : std::fopen(path.c_str(), "a");
  if (!path.empty() && !opened) throw std::runtime_error("cannot open log file " + path);
  if (s.file) std::fclose(s.file);
  s.file = opened;
  s.path = path;
}

void reopen_log() {
  LogState& s = state();
  std::lock_guard lock(s.file_mutex);
  if (!s.file) return;
  if (std::FILE* opened = std::fopen(s.path.c_str(), "a")) {
    std::fclose(s.file);
    s.file = opened;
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
  std::string text = line.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
  LogState& s = state();
  {
    std::lock_guard lock(s.queue_mutex);
    if (!s.started) {
      s.started = true;
      std::thread(write_lines).detach();
    }
    if (s.lines.size() >= kQueueLines) {
      ++s.dropped;
      return;
    }
    s.lines.push_back(std::move(text));
  }
  s.wake.notify_one();
}

bool flush_log(std::chrono::milliseconds within) {
  LogState& s = state();
  std::unique_lock lock(s.queue_mutex);
  return s.drained.wait_for(lock, within, [&] { return s.lines.empty() && !s.writing; });
}

std::size_t log_dropped_lines() {
  LogState& s = state();
  std::lock_guard lock(s.queue_mutex);
  return s.dropped;
}

}  // namespace tp::server
