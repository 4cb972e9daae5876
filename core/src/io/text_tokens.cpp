// Tokens and numbers of text mesh formats; see text_tokens.h.
#include "io/text_tokens.h"

#include <algorithm>
#include <charconv>

namespace tp::detail {

std::string_view as_text(std::span<const std::uint8_t> bytes) {
  return {reinterpret_cast<const char*>(bytes.data()), bytes.size()};
}

std::vector<std::string_view> tokens(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t pos = 0;
  while (true) {
    pos = line.find_first_not_of(" \t\r\f\v", pos);
    if (pos == std::string_view::npos) return out;
    const std::size_t end = std::min(line.find_first_of(" \t\r\f\v", pos), line.size());
    out.push_back(line.substr(pos, end - pos));
    pos = end;
  }
}

std::optional<std::int64_t> integer(std::string_view token) {
  if (token.empty() || token.size() > 18) return std::nullopt;
  std::int64_t value = 0;
  std::size_t i = token[0] == '-' || token[0] == '+' ? 1 : 0;
  if (i == token.size()) return std::nullopt;
  for (; i < token.size(); ++i) {
    if (token[i] < '0' || token[i] > '9') return std::nullopt;
    value = value * 10 + (token[i] - '0');
  }
  return token[0] == '-' ? -value : value;
}

std::optional<double> number(std::string_view token) {
  if (!token.empty() && token[0] == '+') token.remove_prefix(1);
  if (token.empty() || token[0] == '+') return std::nullopt;
  double value = 0;
  const auto [end, error] = std::from_chars(token.data(), token.data() + token.size(), value);
  if (error != std::errc() || end != token.data() + token.size()) return std::nullopt;
  return value;
}

}  // namespace tp::detail
