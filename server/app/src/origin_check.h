// Which web pages may open a session's WebSocket stream.
//
// Browsers send an Origin header with a WebSocket upgrade and, unlike HTTP calls, do not apply
// the same-origin policy to it: without this check any page a user visits could try to open a
// stream (it would still need the session's token). The rule, set by --allowed-origins:
//   ""      (default) an Origin whose host is the host the client connected to (the UI is
//           served from the HTTP port of the same host; the stream has its own port);
//   "*"     any Origin;
//   list    comma-separated exact origins, e.g. "https://pose.example.org,http://localhost:8080".
// A request without an Origin header (not a browser: tests, the load tool) is allowed.
#pragma once

#include <string_view>

namespace tp::server {

bool origin_allowed(std::string_view origin, std::string_view host_header,
                    std::string_view allowed_origins);

}  // namespace tp::server
