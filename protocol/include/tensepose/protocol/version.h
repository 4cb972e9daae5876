// Protocol version: stated in GET /health, the WebSocket hello/welcome and every frame header.
// An incompatible change of any message, document or the frame layout bumps it; the HTTP path
// (/api/vN) changes only with an incompatible HTTP endpoint. 4: frame payloads are residuals of
// a rotation-aware prediction (codec 3, README section 6.1); HTTP is unchanged, /api/v1.
#pragma once

#include <cstdint>

namespace tp::protocol {

inline constexpr std::uint16_t kProtocolVersion = 4;
inline constexpr const char* kApiBase = "/api/v1";

}  // namespace tp::protocol
