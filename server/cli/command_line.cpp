// The command line and file reading shared by the subcommands (command_line.h).
#include "command_line.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

namespace tp::cli {

double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

int fail(const std::string& message) {
  std::fprintf(stderr, "tensepose: %s\n", message.c_str());
  return 1;
}

CommandLine parse(const Args& args, std::initializer_list<const char*> allowed) {
  CommandLine p;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "--stats") {
      p.stats = true;
    } else if (a.rfind("-", 0) == 0) {
      const std::string name = a == "-o" ? "--output" : a;
      bool known = false;
      for (const char* k : allowed) known = known || name == k;
      if (!known) {
        p.error = "unknown option " + a;
        return p;
      }
      if (i + 1 >= args.size()) {
        p.error = "option " + a + " needs a value";
        return p;
      }
      p.options[name] = args[++i];
    } else if (p.mesh.empty()) {
      p.mesh = a;
    } else {
      p.error = "unexpected argument " + a;
      return p;
    }
  }
  if (p.mesh.empty()) p.error = "missing MESH argument";
  return p;
}

std::optional<double> number(const CommandLine& p, const std::string& name, std::string& error) {
  auto it = p.options.find(name);
  if (it == p.options.end()) return std::nullopt;
  try {
    std::size_t used = 0;
    const double v = std::stod(it->second, &used);
    if (used == it->second.size() && std::isfinite(v)) return v;
  } catch (const std::exception&) {
  }
  error = name + " expects a number, got '" + it->second + "'";
  return std::nullopt;
}

namespace {

std::optional<std::string> read_file(const std::string& path) {
  std::ifstream file(path, std::ios::binary);
  if (!file) return std::nullopt;
  std::ostringstream text;
  text << file.rdbuf();
  return text.str();
}

}  // namespace

std::string describe(const protocol::Error& e, const std::string& file) {
  return file + ": " + e.message + (e.path.empty() ? "" : " (at " + e.path + ")");
}

std::optional<nlohmann::json> read_json_file(const std::string& path, std::string& error) {
  const std::optional<std::string> text = read_file(path);
  if (!text) {
    error = "cannot read " + path;
    return std::nullopt;
  }
  protocol::Result<nlohmann::json> json = protocol::parse_json(*text);
  if (!json) {
    error = describe(json.error(), path);
    return std::nullopt;
  }
  return std::move(json).value();
}

bool ends_with(const std::string& path, const char* suffix) {
  const std::size_t n = std::char_traits<char>::length(suffix);
  return path.size() > n && path.compare(path.size() - n, n, suffix) == 0;
}

}  // namespace tp::cli
