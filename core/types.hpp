// Plain value types shared by every cefc component. SI units, world frame unless a
// name says otherwise. The world frame is right-handed: x east/forward, y north/left,
// z up, angles counter-clockwise from +x.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstdint>

namespace cefc::core {

/// A planar vector [m] or [m/s], depending on the name that holds it.
using Vec2 = Eigen::Vector2d;

/// World pose of one robot: position [m] and heading theta [rad] (CCW from +x).
struct Pose2 {
  double x = 0.0;
  double y = 0.0;
  double theta = 0.0;
  Vec2 position() const { return {x, y}; }
};

/// Body twist: vx forward, vy left [m/s], omega counter-clockwise [rad/s].
struct Twist {
  double vx = 0.0;
  double vy = 0.0;
  double omega = 0.0;
};

/// Discrete time of the control loop: t_k = k * dt, computed as one double product so
/// that every process that knows (k, dt) computes the same t_k bit for bit.
inline double step_time(std::int64_t k, double dt) { return static_cast<double>(k) * dt; }

inline bool is_finite(const Vec2& v) { return std::isfinite(v.x()) && std::isfinite(v.y()); }

}  // namespace cefc::core
