// Small value types shared by every document: vectors and quaternions as they appear on the
// wire ([x,y,z] and [x,y,z,w], glTF / three.js order), axis-aligned boxes.
#pragma once

#include <array>
#include <cstdint>

namespace tp::protocol {

using Vec3 = std::array<double, 3>;
using Quat = std::array<double, 4>;  // x, y, z, w

inline constexpr Quat kIdentityRotation = {0.0, 0.0, 0.0, 1.0};

struct Ray {
  Vec3 origin{};
  Vec3 direction{};
};

struct Box {
  Vec3 min{};
  Vec3 max{};
};

}  // namespace tp::protocol
