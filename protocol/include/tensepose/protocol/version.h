// Protocol version: stated in GET /health, the WebSocket hello/welcome and every frame header.
// An incompatible change of any message, document or the frame layout bumps it (and /api/vN).
#pragma once

#include <cstdint>

namespace tp::protocol {

inline constexpr std::uint16_t kProtocolVersion = 1;
inline constexpr const char* kApiBase = "/api/v1";

}  // namespace tp::protocol
