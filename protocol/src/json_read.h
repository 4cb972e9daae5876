// Internal reading helpers for the codecs: each takes the JSON pointer of the value it reads
// and throws FieldError (caught at the public *_from_json boundary, never escaping protocol/)
// with the path of the first bad field.
#pragma once

#include <cstdint>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "tensepose/protocol/error.h"
#include "tensepose/protocol/pose_doc.h"
#include "tensepose/protocol/skeleton_doc.h"
#include "tensepose/protocol/types.h"

namespace tp::protocol::detail {

using nlohmann::json;

struct FieldError {
  Error error;
};

[[noreturn]] void fail(std::string path, std::string message,
                       ErrorCode code = ErrorCode::kInvalidField);

// path + "/" + key with RFC 6901 escaping (~ -> ~0, / -> ~1).
std::string child(const std::string& path, std::string_view key);
std::string child(const std::string& path, std::size_t index);

const json& object(const json& value, const std::string& path);
// Refuses members not in `known` (typos must not be silently ignored).
void known_members(const json& object, const std::string& path,
                   std::initializer_list<std::string_view> known);
// nullptr when absent.
const json* optional_member(const json& object, std::string_view key);
const json& required_member(const json& object, std::string_view key, const std::string& path);

const json& array(const json& value, const std::string& path);
double number(const json& value, const std::string& path);  // finite
double positive(const json& value, const std::string& path);
double non_negative(const json& value, const std::string& path);
std::int64_t integer(const json& value, const std::string& path, std::int64_t min,
                     std::int64_t max);
bool boolean(const json& value, const std::string& path);
std::string id(const json& value, const std::string& path);  // 1..kMaxIdBytes bytes
std::string string(const json& value, const std::string& path);
Vec3 vec3(const json& value, const std::string& path);
Quat unit_quat(const json& value, const std::string& path);

// The document readers, for documents nested in messages (paths start at `path`).
SkeletonDoc read_skeleton(const json& value, const std::string& path);
PoseDoc read_pose(const json& value, const std::string& path);
// Painted regions (joints listed once each, among `joint_ids` unless it is null) and a list of
// vertex indices (integers in [0, 2^31)); ranges against the mesh are the server's to check.
std::vector<PaintedRegion> read_painted_regions(const json& value, const std::string& path,
                                                const std::set<std::string>* joint_ids);
std::vector<std::int32_t> vertex_list(const json& value, const std::string& path);

// Runs `read` and turns a FieldError into the Error of a Result<T>.
template <typename T, typename F>
Result<T> guarded(F&& read) {
  try {
    return read();
  } catch (const FieldError& e) {
    return e.error;
  }
}

}  // namespace tp::protocol::detail
