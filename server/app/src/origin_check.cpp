// WebSocket Origin allow-list (see origin_check.h).
#include "origin_check.h"

namespace tp::server {
namespace {

// "host" of "host:port" or "[v6]:port".
std::string_view host_of(std::string_view authority) {
  if (!authority.empty() && authority.front() == '[') {
    const std::size_t end = authority.find(']');
    return end == std::string_view::npos ? authority : authority.substr(0, end + 1);
  }
  return authority.substr(0, authority.find(':'));
}

}  // namespace

bool origin_allowed(std::string_view origin, std::string_view host_header,
                    std::string_view allowed_origins) {
  if (origin.empty()) return true;
  if (allowed_origins == "*") return true;
  if (allowed_origins.empty()) {
    const std::size_t scheme = origin.find("://");
    if (scheme == std::string_view::npos || host_header.empty()) return false;
    std::string_view authority = origin.substr(scheme + 3);
    authority = authority.substr(0, authority.find('/'));
    return host_of(authority) == host_of(host_header);
  }
  while (!allowed_origins.empty()) {
    const std::size_t comma = allowed_origins.find(',');
    std::string_view entry = allowed_origins.substr(0, comma);
    while (!entry.empty() && entry.front() == ' ') entry.remove_prefix(1);
    while (!entry.empty() && entry.back() == ' ') entry.remove_suffix(1);
    if (entry == origin) return true;
    if (comma == std::string_view::npos) break;
    allowed_origins.remove_prefix(comma + 1);
  }
  return false;
}

}  // namespace tp::server
