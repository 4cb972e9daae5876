// Path-reporting readers for untrusted JSON (see json_read.h).
#include "json_read.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "tensepose/protocol/skeleton_doc.h"

namespace tp::protocol::detail {

void fail(std::string path, std::string message, ErrorCode code) {
  throw FieldError{Error{code, std::move(message), std::move(path)}};
}

std::string child(const std::string& path, std::string_view key) {
  std::string out = path + "/";
  for (char c : key) {
    if (c == '~') {
      out += "~0";
    } else if (c == '/') {
      out += "~1";
    } else {
      out += c;
    }
  }
  return out;
}

std::string child(const std::string& path, std::size_t index) {
  return path + "/" + std::to_string(index);
}

const json& object(const json& value, const std::string& path) {
  if (!value.is_object()) fail(path, "expected an object");
  return value;
}

void known_members(const json& obj, const std::string& path,
                   std::initializer_list<std::string_view> known) {
  for (const auto& [key, unused] : obj.items()) {
    if (std::find(known.begin(), known.end(), key) == known.end()) {
      fail(child(path, key), "unknown member '" + key + "'");
    }
  }
}

const json* optional_member(const json& obj, std::string_view key) {
  auto it = obj.find(key);
  return it == obj.end() ? nullptr : &*it;
}

const json& required_member(const json& obj, std::string_view key, const std::string& path) {
  const json* value = optional_member(obj, key);
  if (value == nullptr) fail(child(path, key), "missing member '" + std::string(key) + "'");
  return *value;
}

const json& array(const json& value, const std::string& path) {
  if (!value.is_array()) fail(path, "expected an array");
  return value;
}

double number(const json& value, const std::string& path) {
  if (!value.is_number()) fail(path, "expected a number");
  double v = value.get<double>();
  if (!std::isfinite(v)) fail(path, "expected a finite number");
  return v;
}

double positive(const json& value, const std::string& path) {
  double v = number(value, path);
  if (!(v > 0.0)) fail(path, "expected a number > 0");
  return v;
}

double non_negative(const json& value, const std::string& path) {
  double v = number(value, path);
  if (v < 0.0) fail(path, "expected a number >= 0");
  return v;
}

std::int64_t integer(const json& value, const std::string& path, std::int64_t min,
                     std::int64_t max) {
  std::int64_t v = 0;
  if (value.is_number_unsigned()) {
    auto u = value.get<std::uint64_t>();
    if (u > static_cast<std::uint64_t>(max)) {
      fail(path, "expected an integer <= " + std::to_string(max));
    }
    v = static_cast<std::int64_t>(u);
  } else if (value.is_number_integer()) {
    v = value.get<std::int64_t>();
  } else {
    fail(path, "expected an integer");
  }
  if (v < min || v > max) {
    fail(path, "expected an integer in [" + std::to_string(min) + ", " + std::to_string(max) + "]");
  }
  return v;
}

bool boolean(const json& value, const std::string& path) {
  if (!value.is_boolean()) fail(path, "expected true or false");
  return value.get<bool>();
}

std::string string(const json& value, const std::string& path) {
  if (!value.is_string()) fail(path, "expected a string");
  return value.get<std::string>();
}

std::string id(const json& value, const std::string& path) {
  std::string s = string(value, path);
  if (s.empty() || s.size() > kMaxIdBytes) {
    fail(path, "expected an id of 1 to " + std::to_string(kMaxIdBytes) + " bytes");
  }
  return s;
}

Vec3 vec3(const json& value, const std::string& path) {
  if (!value.is_array() || value.size() != 3) fail(path, "expected [x, y, z]");
  return {number(value[0], child(path, 0)), number(value[1], child(path, 1)),
          number(value[2], child(path, 2))};
}

Quat unit_quat(const json& value, const std::string& path) {
  if (!value.is_array() || value.size() != 4) fail(path, "expected a quaternion [x, y, z, w]");
  Quat q{};
  double norm2 = 0.0;
  for (std::size_t i = 0; i < 4; ++i) {
    q[i] = number(value[i], child(path, i));
    norm2 += q[i] * q[i];
  }
  if (std::abs(std::sqrt(norm2) - 1.0) > 1e-3) {
    fail(path, "expected a unit quaternion (norm 1 +- 1e-3)", ErrorCode::kInvalidArgument);
  }
  return q;
}

}  // namespace tp::protocol::detail
