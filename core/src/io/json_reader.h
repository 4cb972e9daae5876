// A small, bounded JSON reader for the one JSON document core reads itself: the glTF document of
// a GLB's JSON chunk or a .gltf file (core may not use nlohmann json), which the GLB checks and
// the mesh walk read from one tree (glb_container.h, mesh_io_glb.cpp).
//
// It builds a plain tree and refuses, rather than works around, anything that could make a
// hostile document expensive or ambiguous: nesting deeper than kMaxJsonDepth (the recursion is
// bounded by it), more than kMaxJsonValues values (bounds the tree's memory), invalid syntax or
// escapes, trailing content, and duplicate object keys (JSON readers disagree on which duplicate
// wins, so a checked document must not have any). Internal to core/src.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "tensepose/core/status.h"

namespace tp::detail {

inline constexpr int kMaxJsonDepth = 64;
inline constexpr std::size_t kMaxJsonValues = std::size_t{1} << 19;
// The largest count, offset or index size_member accepts (GLB files are below 4 GiB).
inline constexpr std::int64_t kMaxJsonSize = std::int64_t{1} << 32;

struct JsonValue {
  enum class Kind { kNull, kBool, kNumber, kString, kArray, kObject };

  Kind kind = Kind::kNull;
  bool boolean = false;
  double number = 0;
  // Set for numbers written as integers (no fraction, no exponent) that fit in 64 bits.
  std::optional<std::int64_t> integer;
  std::string text;               // a string's decoded value (UTF-8)
  std::vector<JsonValue> items;   // array elements, or object member values
  std::vector<std::string> keys;  // object member names, parallel to items

  bool is_object() const { return kind == Kind::kObject; }
  bool is_array() const { return kind == Kind::kArray; }
  // The member named `key` of an object, or nullptr (also for non-objects).
  const JsonValue* find(std::string_view key) const;
};

// kParseError naming the first problem and its byte offset.
Result<JsonValue> read_json(std::string_view text);

// Member `key` of `object` as a count, offset or index (an integer in [0, kMaxJsonSize]), or
// `fallback` when absent; else kParseError "<what> has no '<key>'" / "... an invalid '<key>'".
Result<std::uint64_t> size_member(const JsonValue& object, std::string_view key,
                                  const std::string& what,
                                  std::optional<std::uint64_t> fallback = std::nullopt);
// The `count` numbers of array member `key`, or nullopt when absent; kParseError "<what> has a
// '<key>' that is not <count> numbers" / "... not all numbers".
Result<std::optional<std::vector<double>>> numbers_member(const JsonValue& object,
                                                          std::string_view key, std::size_t count,
                                                          const std::string& what);
// The elements of the array member `key` (none when absent); kParseError when not an array.
Result<std::span<const JsonValue>> array_member(const JsonValue& object, std::string_view key,
                                                const std::string& what);

}  // namespace tp::detail
