// What every subcommand of `tensepose` shares: its command line (one positional MESH, --name
// value options, the --stats flag), error reporting, and reading the files it names.
#pragma once

#include <chrono>
#include <initializer_list>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "commands.h"
#include "tensepose/protocol/error.h"

namespace tp::cli {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0);

// Prints "tensepose: MESSAGE" to stderr; returns the exit code 1.
int fail(const std::string& message);

// One positional argument (the mesh) and --name value options; --stats is a flag.
struct CommandLine {
  std::string mesh;
  std::map<std::string, std::string> options;
  bool stats = false;
  std::string error;
};
// -o is --output; an option outside `allowed` is an error.
CommandLine parse(const Args& args, std::initializer_list<const char*> allowed);
// The finite number given to option `name`, none when absent; `error` is set when malformed.
std::optional<double> number(const CommandLine& p, const std::string& name, std::string& error);

bool ends_with(const std::string& path, const char* suffix);
// "FILE: message (at /json/path)".
std::string describe(const protocol::Error& e, const std::string& file);
// The JSON document in a file; on failure `error` names the file (and the path in it).
std::optional<nlohmann::json> read_json_file(const std::string& path, std::string& error);

}  // namespace tp::cli
