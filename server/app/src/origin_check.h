// Which web pages may open a session's WebSocket stream.
//
// Browsers send an Origin header with a WebSocket upgrade and, unlike HTTP calls, do not apply
// the same-origin policy to it: without this check any page a user visits could try to open a
// stream (it would still need the session's token). The rule, set by --allowed-origins:
//   ""      (default) the origin of the UI's own pages, scheme, host and port: the UI is served
//           from the HTTP port of the host the client connected to (the stream has its own
//           port), so "http://HOST:PORT" with HOST from the upgrade's Host header and PORT the
//           HTTP port; behind a reverse proxy (--public-stream-url wss://example.org/tp) the
//           proxy's origin, "https://example.org";
//   "*"     any Origin;
//   list    comma-separated exact origins, e.g. "https://pose.example.org,http://localhost:8080".
// A request without an Origin header (not a browser: tests, the load tool) is allowed.
// Origins compare as browsers serialise them (RFC 6454): lowercase scheme and host, the
// scheme's default port (80, 443) omitted.
#pragma once

#include <string>
#include <string_view>

namespace tp::server {

// The UI's origin for the default rule; empty when it cannot be told (no Host header).
std::string ui_origin(std::string_view host_header, int http_port,
                      std::string_view public_stream_url);

bool origin_allowed(std::string_view origin, std::string_view ui_origin,
                    std::string_view allowed_origins);

}  // namespace tp::server
