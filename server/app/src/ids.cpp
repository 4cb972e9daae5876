// Random ids and tokens from std::random_device (getrandom/urandom on Linux).
#include "ids.h"

#include <array>
#include <cstdint>
#include <random>

namespace tp::server {
namespace {

template <std::size_t N>
std::array<std::uint8_t, N> random_bytes() {
  std::random_device device;
  std::array<std::uint8_t, N> out{};
  for (std::size_t i = 0; i < N; i += 4) {
    std::uint32_t v = device();
    for (std::size_t k = 0; k < 4 && i + k < N; ++k)
      out[i + k] = static_cast<std::uint8_t>(v >> (8 * k));
  }
  return out;
}

}  // namespace

std::string new_session_id() {
  static constexpr char kHex[] = "0123456789abcdef";
  std::string id;
  for (std::uint8_t b : random_bytes<16>()) {
    id += kHex[b >> 4];
    id += kHex[b & 15];
  }
  return id;
}

std::string new_token() {
  static constexpr char kAlphabet[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789-_";
  auto bytes = random_bytes<33>();  // 264 bits -> 44 characters; keep 43 (258 bits)
  std::string token;
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    std::uint32_t v = (bytes[i] << 16) | (bytes[i + 1] << 8) | bytes[i + 2];
    for (int k = 3; k >= 0; --k) token += kAlphabet[(v >> (6 * k)) & 63];
  }
  token.resize(43);
  return token;
}

bool is_session_id(std::string_view text) {
  if (text.size() != 32) return false;
  for (char c : text) {
    if (!((c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'))) return false;
  }
  return true;
}

bool constant_time_equal(std::string_view a, std::string_view b) {
  unsigned diff = a.size() == b.size() ? 0u : 1u;
  for (std::size_t i = 0; i < a.size(); ++i) {
    diff |= static_cast<unsigned char>(a[i]) ^ static_cast<unsigned char>(i < b.size() ? b[i] : 0);
  }
  return diff == 0;
}

}  // namespace tp::server
