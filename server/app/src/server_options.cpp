// Flag parsing for tensepose-server: --name VALUE or --name=VALUE, every flag documented here.
#include "server_options.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <functional>
#include <regex>
#include <sstream>
#include <vector>

#include <unistd.h>

namespace tp::server {
namespace {

struct Flag {
  const char* name;
  const char* help;
  std::function<bool(const std::string&)> set;
  std::string default_value;
};

template <typename T>
std::function<bool(const std::string&)> number(T& target, T min, T max) {
  return [&target, min, max](const std::string& text) {
    T value{};
    auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
    if (ec != std::errc() || end != text.data() + text.size() || value < min || value > max) {
      return false;
    }
    target = value;
    return true;
  };
}

std::function<bool(const std::string&)> text(std::string& target) {
  return [&target](const std::string& value) {
    target = value;
    return true;
  };
}

template <typename T>
std::string str(T v) {
  std::ostringstream out;
  out << v;
  return out.str();
}

// The host name up to its first dot, as a replica id ([A-Za-z0-9_-], at most 32 characters).
std::string default_replica_id() {
  char name[256] = {};
  if (::gethostname(name, sizeof name - 1) != 0) return "replica";
  std::string id;
  for (const char* c = name; *c != '\0' && *c != '.' && id.size() < 32; ++c) {
    const bool ok = std::isalnum(static_cast<unsigned char>(*c)) || *c == '-' || *c == '_';
    id += ok ? *c : '-';
  }
  return id.empty() ? "replica" : id;
}

// What the flags set: the options, and the values converted into them once every flag is read.
struct Settings {
  ServerOptions o;
  std::int64_t idle = 0;
  int bits = 0;
  std::size_t budget_mb = 0;
  std::int64_t lease_s = 0;
  std::string id_prefix;
};

// Every flag, in --help order, setting `settings` (whose values are the defaults). Longer than
// 80 lines on purpose: a table of one entry per flag, which reads best whole, as --help prints it.
std::vector<Flag> flag_table(Settings& settings) {
  ServerOptions& o = settings.o;
  std::int64_t& idle = settings.idle;
  int& bits = settings.bits;
  std::size_t& budget_mb = settings.budget_mb;
  std::int64_t& lease_s = settings.lease_s;
  return {
      {"host", "address to listen on", text(o.host), o.host},
      {"port", "HTTP port (JSON API under /api/v1 and the UI at /)", number(o.port, 0, 65535),
       str(o.port)},
      {"ws-port", "WebSocket port (0: --port + 1)", number(o.ws_port, 0, 65535), "0"},
      {"web", "directory of the UI's static files", text(o.web_dir), o.web_dir},
      {"data", "directory of the session database (sessions.db); empty: no persistence",
       text(o.service.data_dir), o.service.data_dir},
      {"store",
       "postgresql://user@host:port/db: the PostgreSQL session store shared by replicas (a "
       "libpq URI) instead of the SQLite one in --data",
       text(o.service.store_url), ""},
      {"replica-id",
       "this replica's name ([A-Za-z0-9_-], 1 to 32): session owner in the store, sent as "
       "X-Tensepose-Replica on every response",
       [&settings](const std::string& v) {
         static const std::regex kId("[A-Za-z0-9_-]{1,32}");
         if (!std::regex_match(v, kId)) return false;
         settings.o.service.replica_id = v;
         return true;
       },
       "the host name"},
      {"lease-seconds",
       "a session's ownership lease in the shared store, renewed every third of it: a dead "
       "replica's sessions move this long after its last renewal",
       number<std::int64_t>(lease_s, 1, 3600), str(lease_s)},
      {"id-prefix",
       "one lowercase hex digit that starts every new session id (the routing key of a "
       "cluster); empty: random",
       [&settings](const std::string& v) {
         if (!v.empty() && !(v.size() == 1 && std::isxdigit(static_cast<unsigned char>(v[0])) &&
                             !std::isupper(static_cast<unsigned char>(v[0])))) {
           return false;
         }
         settings.id_prefix = v;
         return true;
       },
       ""},
      {"allowed-origins",
       "WebSocket Origins allowed to open a stream: empty = the connected host's, * = any, or a "
       "comma-separated list",
       text(o.allowed_origins), ""},
      {"public-stream-url", "base of the WebSocket URL returned by POST /sessions (reverse proxy)",
       text(o.public_stream_url), ""},
      {"max-body-bytes", "largest HTTP request body",
       number<std::size_t>(o.max_body_bytes, 1, std::size_t{1} << 34), str(o.max_body_bytes)},
      {"max-ws-message-bytes", "largest WebSocket message from a client",
       number<std::size_t>(o.max_ws_message_bytes, 64, std::size_t{1} << 30),
       str(o.max_ws_message_bytes)},
      {"max-ws-connections", "WebSocket connections open at once (more are closed at accept)",
       number<std::size_t>(o.max_ws_connections, 1, 1'000'000), str(o.max_ws_connections)},
      {"max-faces", "largest mesh", number<std::int64_t>(o.service.max_faces, 1, 100'000'000),
       str(o.service.max_faces)},
      {"max-joints", "largest skeleton",
       number<std::size_t>(o.service.session.max_joints, 1, 100'000),
       str(o.service.session.max_joints)},
      {"max-sessions", "sessions held at once",
       number<std::size_t>(o.service.max_sessions, 1, 1'000'000), str(o.service.max_sessions)},
      {"memory-budget-mb",
       "estimated memory of all sessions (mesh, topology, weights); more are refused with "
       "503 memory_budget before any work (0: no budget)",
       number<std::size_t>(budget_mb, 0, std::size_t{1} << 24), str(budget_mb)},
      {"session-rate",
       "sessions one client address may create per minute (429 rate_limited past it; 0: no "
       "limit)",
       number(o.session_rate_per_minute, 0, 1'000'000), str(o.session_rate_per_minute)},
      {"idle-timeout", "seconds after which an untouched session is deleted",
       number<std::int64_t>(idle, 1, std::int64_t{1} << 40), str(idle)},
      {"http-threads",
       "HTTP threads kept ready (a connection past them gets a thread of its own, up to "
       "--max-http-connections)",
       number(o.http_threads, 1, 1024), str(o.http_threads)},
      {"heavy-workers",
       "HTTP requests doing heavy work at once (uploads, skeletons, weights, documents, exports, "
       "PUT /pose); at most --http-threads - 1",
       number(o.heavy_workers, 1, 1024), str(o.heavy_workers)},
      {"heavy-queue",
       "HTTP requests waiting for a heavy-work slot (more get 503 server_busy); at most "
       "--http-threads - 1 - --heavy-workers",
       number(o.heavy_queue, 0, 1024), str(o.heavy_queue)},
      {"max-http-connections",
       "HTTP connections open at once (more are answered 503 server_busy and closed)",
       number<std::size_t>(o.max_http_connections, 1, 1'000'000), str(o.max_http_connections)},
      {"ws-threads", "WebSocket I/O threads", number(o.ws_threads, 1, 64), str(o.ws_threads)},
      {"workers", "frame workers (solve + blend + encode)", number(o.service.workers, 1, 256),
       str(o.service.workers)},
      {"worker-nice",
       "nice value of the frame workers and heavy-work threads, so request threads win the "
       "cores (0..19; 0: as the process)",
       number(o.service.worker_nice, 0, 19), str(o.service.worker_nice)},
      {"weight-threads", "threads of one weights computation",
       number(o.service.session.weight_threads, 1, 256), str(o.service.session.weight_threads)},
      {"read-timeout", "HTTP read timeout, seconds", number(o.read_timeout_s, 1, 3600),
       str(o.read_timeout_s)},
      {"write-timeout", "HTTP write timeout, seconds", number(o.write_timeout_s, 1, 3600),
       str(o.write_timeout_s)},
      {"quantization-bits", "frame quantization bits (10..20)", number(bits, 10, 20), str(bits)},
      {"encode-speed", "Draco encoding speed, 0 (smallest) .. 10 (fastest)",
       number(o.service.session.encode_speed, 0, 10), str(o.service.session.encode_speed)},
      {"drain-grace",
       "seconds between SIGTERM and closing the listeners, /ready answering 503 meanwhile",
       number(o.drain_grace_s, 0, 3600), str(o.drain_grace_s)},
      {"drain-timeout", "seconds the whole drain after SIGTERM may take before exit(1)",
       number(o.drain_timeout_s, 1, 3600), str(o.drain_timeout_s)},
      {"log-file", "append logs to this file, reopened on SIGHUP (empty: stderr)", text(o.log_file),
       ""},
      {"stats-interval", "WebSocket stats period, milliseconds",
       number(o.stats_interval_ms, 50, 3'600'000), str(o.stats_interval_ms)},
  };
}

std::string help_text(const std::vector<Flag>& flags) {
  std::ostringstream out;
  out << "usage: tensepose-server [--flag VALUE]...\n\n"
         "Serves posing sessions: HTTP JSON under /api/v1, WebSocket frames, the UI at /.\n"
         "The wire contract is protocol/README.md.\n\nflags:\n";
  for (const auto& f : flags) {
    out << "  --" << f.name << " VALUE\n      " << f.help
        << " (default: " << (f.default_value.empty() ? "\"\"" : f.default_value) << ")\n";
  }
  out << "  --help\n      this text\n";
  return out.str();
}

}  // namespace

std::optional<ServerOptions> parse_server_options(int argc, char** argv, std::string& message,
                                                  int& exit_code) {
  Settings settings;
  ServerOptions& o = settings.o;
  o.web_dir = TENSEPOSE_DEFAULT_WEB_DIR;
  o.service.data_dir = "tensepose-data";
  o.service.replica_id = default_replica_id();
  settings.idle = o.service.idle_timeout.count();
  settings.bits = o.service.session.quantization_bits;
  settings.budget_mb = o.service.memory_budget_bytes >> 20;
  settings.lease_s = o.service.lease.count();
  const std::vector<Flag> flags = flag_table(settings);
  const auto help = [&flags] { return help_text(flags); };
  for (int i = 1; i < argc; ++i) {
    std::string arg = argv[i];
    if (arg == "--help" || arg == "-h") {
      message = help();
      exit_code = 0;
      return std::nullopt;
    }
    if (arg.rfind("--", 0) != 0) {
      message = "unexpected argument '" + arg + "'\n\n" + help();
      exit_code = 2;
      return std::nullopt;
    }
    std::string name = arg.substr(2), value;
    if (auto eq = name.find('='); eq != std::string::npos) {
      value = name.substr(eq + 1);
      name.resize(eq);
    } else if (i + 1 < argc) {
      value = argv[++i];
    } else {
      message = "flag --" + name + " needs a value\n";
      exit_code = 2;
      return std::nullopt;
    }
    auto it =
        std::find_if(flags.begin(), flags.end(), [&](const Flag& f) { return name == f.name; });
    if (it == flags.end() || !it->set(value)) {
      message = (it == flags.end() ? "unknown flag --" + name
                                   : "bad value '" + value + "' for --" + name) +
                "\n(see --help)\n";
      exit_code = 2;
      return std::nullopt;
    }
  }
  if (o.ws_port == 0) o.ws_port = o.port == 0 ? 0 : o.port + 1;
  // Heavy work never holds every HTTP thread (work_gate.h): one stays for /health and light calls.
  o.heavy_workers = std::max(1, std::min(o.heavy_workers, o.http_threads - 1));
  o.heavy_queue = std::max(0, std::min(o.heavy_queue, o.http_threads - 1 - o.heavy_workers));
  o.service.idle_timeout = std::chrono::seconds(settings.idle);
  o.service.lease = std::chrono::seconds(settings.lease_s);
  if (!settings.id_prefix.empty()) o.service.id_prefix = settings.id_prefix[0];
  // A shared store: poses are saved every 250 ms, so an edit reaches it within 0.5 s (the
  // write included), the loss window of a replica killed with -9.
  if (!o.service.store_url.empty()) o.service.save_interval = std::chrono::milliseconds(250);
  o.service.memory_budget_bytes = settings.budget_mb << 20;
  o.service.session.quantization_bits = settings.bits;
  return std::move(o);
}

}  // namespace tp::server
