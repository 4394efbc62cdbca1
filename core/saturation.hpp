// Velocity saturation. The paper's is per axis: -v_max < v^x, v^y < v_max (Section 4).
// The norm variant scales the vector to |v| <= v_max and keeps its direction.
#pragma once

#include <algorithm>
#include <cstdint>

#include "core/types.hpp"

namespace cefc::core {

enum class SaturationKind : std::uint8_t { kPerAxis, kNorm };

struct Limits {
  double v_max = 1.0;                               ///< [m/s], > 0 (infinity: no limit)
  SaturationKind saturation = SaturationKind::kPerAxis;
};

/// Clamps each component to [-v_max, v_max].
inline Vec2 saturate_per_axis(const Vec2& v, double v_max) {
  return {std::clamp(v.x(), -v_max, v_max), std::clamp(v.y(), -v_max, v_max)};
}

/// Scales v to norm v_max when it is longer; the direction is kept.
inline Vec2 saturate_norm(const Vec2& v, double v_max) {
  const double n2 = v.squaredNorm();
  if (n2 <= v_max * v_max) return v;
  return v * (v_max / std::sqrt(n2));
}

inline Vec2 saturate(const Vec2& v, const Limits& lim) {
  return lim.saturation == SaturationKind::kPerAxis ? saturate_per_axis(v, lim.v_max)
                                                   : saturate_norm(v, lim.v_max);
}

}  // namespace cefc::core
