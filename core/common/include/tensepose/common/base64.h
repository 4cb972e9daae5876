// Base64 (RFC 4648 section 4, with padding): binary data inside JSON documents (protocol) and
// glTF data: URIs (core). Decoding is strict: no whitespace, '=' padding only at the end.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace tp::common {

std::string base64_encode(std::span<const std::uint8_t> bytes);
// nullopt for characters outside the alphabet, bad padding or a length not a multiple of 4.
std::optional<std::vector<std::uint8_t>> base64_decode(std::string_view text);

}  // namespace tp::common
