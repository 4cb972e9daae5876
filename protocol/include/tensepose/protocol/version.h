// Protocol version: stated in GET /health, the WebSocket hello/welcome and every frame header.
// An incompatible change of any message, document or the frame layout bumps it; the HTTP path
// (/api/vN) changes only with an incompatible HTTP endpoint. 3: frames carry their joint states
// (README section 6) and the WebSocket sends no "joints" text message; HTTP is unchanged, /api/v1.
#pragma once

#include <cstdint>

namespace tp::protocol {

inline constexpr std::uint16_t kProtocolVersion = 3;
inline constexpr const char* kApiBase = "/api/v1";

}  // namespace tp::protocol
