// WebSocket Origin allow-list (see origin_check.h).
#include "origin_check.h"

#include <algorithm>
#include <cctype>

namespace tp::server {
namespace {

std::string lower(std::string_view text) {
  std::string out(text);
  std::transform(out.begin(), out.end(), out.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return out;
}

// "host" of "host:port" or "[v6]:port".
std::string_view host_of(std::string_view authority) {
  if (!authority.empty() && authority.front() == '[') {
    const std::size_t end = authority.find(']');
    return end == std::string_view::npos ? authority : authority.substr(0, end + 1);
  }
  return authority.substr(0, authority.find(':'));
}

// scheme://host[:port] with the scheme's default port left out.
std::string serialise(std::string_view scheme, std::string_view authority) {
  const std::string host(host_of(authority));
  std::string port(authority.substr(host.size()));
  if (!port.empty() && port.front() == ':') port.erase(0, 1);
  if ((scheme == "http" && port == "80") || (scheme == "https" && port == "443")) port.clear();
  return lower(scheme) + "://" + lower(host) + (port.empty() ? "" : ":" + port);
}

}  // namespace

std::string ui_origin(std::string_view host_header, int http_port,
                      std::string_view public_stream_url) {
  if (!public_stream_url.empty()) {
    const std::size_t scheme_end = public_stream_url.find("://");
    if (scheme_end == std::string_view::npos) return "";
    const std::string scheme = lower(public_stream_url.substr(0, scheme_end));
    std::string_view authority = public_stream_url.substr(scheme_end + 3);
    authority = authority.substr(0, authority.find('/'));
    return serialise(scheme == "wss" || scheme == "https" ? "https" : "http", authority);
  }
  if (host_header.empty()) return "";
  return serialise("http", std::string(host_of(host_header)) + ":" + std::to_string(http_port));
}

bool origin_allowed(std::string_view origin, std::string_view ui_origin,
                    std::string_view allowed_origins) {
  if (origin.empty()) return true;
  if (allowed_origins == "*") return true;
  if (allowed_origins.empty()) {
    const std::size_t scheme = origin.find("://");
    if (scheme == std::string_view::npos || ui_origin.empty()) return false;
    if (origin.find('/', scheme + 3) != std::string_view::npos) return false;  // not an origin
    return serialise(origin.substr(0, scheme), origin.substr(scheme + 3)) == ui_origin;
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
