// Random ids and tokens from getrandom(2): the kernel's CSPRNG, blocking only until it is
// seeded at boot, never a CPU instruction alone.
#include "ids.h"

#include <sys/random.h>

#include <array>
#include <cerrno>
#include <cstdint>
#include <stdexcept>

namespace tp::server {
namespace {

template <std::size_t N>
std::array<std::uint8_t, N> random_bytes() {
  std::array<std::uint8_t, N> out{};
  std::size_t filled = 0;
  while (filled < N) {
    const ssize_t n = ::getrandom(out.data() + filled, N - filled, 0);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw std::runtime_error("getrandom failed");
    }
    filled += static_cast<std::size_t>(n);
  }
  return out;
}

}  // namespace

std::string new_session_id(std::optional<char> prefix) {
  static constexpr char kHex[] = "0123456789abcdef";
  std::string id;
  for (std::uint8_t b : random_bytes<16>()) {
    id += kHex[b >> 4];
    id += kHex[b & 15];
  }
  if (prefix) id[0] = *prefix;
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
