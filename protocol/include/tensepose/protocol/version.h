// Protocol version: stated in GET /health, the WebSocket hello/welcome and every frame header.
// An incompatible change of any message, document or the frame layout bumps it; the HTTP path
// (/api/vN) changes only with an incompatible HTTP endpoint. 5: frame payloads are residuals of
// the linear blend the client computes from the skin basis of GET /skin (codec 4, README
// sections 6.1 and 6.2) and the header names that basis; the other endpoints are unchanged,
// /api/v1.
#pragma once

#include <cstdint>

namespace tp::protocol {

inline constexpr std::uint16_t kProtocolVersion = 5;
inline constexpr const char* kApiBase = "/api/v1";

}  // namespace tp::protocol
