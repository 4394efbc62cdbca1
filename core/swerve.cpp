#include "core/swerve.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace cefc::core {

std::array<Vec2, 4> wheel_positions(const SwerveGeometry& g) {
  const double hl = g.wheelbase / 2.0, hw = g.track / 2.0;
  return {Vec2(hl, hw), Vec2(hl, -hw), Vec2(-hl, hw), Vec2(-hl, -hw)};
}

double wrap_angle(double a) {
  const double two_pi = 2.0 * std::numbers::pi;
  double r = std::fmod(a + std::numbers::pi, two_pi);
  if (r < 0) r += two_pi;
  if (r >= two_pi) r -= two_pi;  // r = -tiny rounds up to 2 pi: a = -pi - ulp gave +pi
  return r - std::numbers::pi;
}

WheelSet inverse_kinematics(const SwerveGeometry& g, const Twist& body) {
  WheelSet out{};
  const auto r = wheel_positions(g);
  for (int w = 0; w < 4; ++w) {
    const double ux = body.vx - body.omega * r[w].y();  // rigid-body relation
    const double uy = body.vy + body.omega * r[w].x();
    out[w].speed = std::hypot(ux, uy);
    out[w].angle = wrap_angle(std::atan2(uy, ux));
  }
  return out;
}

Twist forward_kinematics(const SwerveGeometry& g, const WheelSet& wheels) {
  const auto r = wheel_positions(g);
  Vec2 sum = Vec2::Zero();
  double cross = 0.0, r2 = 0.0;
  for (int w = 0; w < 4; ++w) {
    const Vec2 u(wheels[w].speed * std::cos(wheels[w].angle), wheels[w].speed * std::sin(wheels[w].angle));
    sum += u;
    cross += r[w].x() * u.y() - r[w].y() * u.x();
    r2 += r[w].squaredNorm();
  }
  return {sum.x() / 4.0, sum.y() / 4.0, r2 > 0 ? cross / r2 : 0.0};
}

SwerveStepResult swerve_step(const SwervePlantParams& p, const Vec2& v_cmd_world, double dt,
                             SwerveState& s) {
  SwerveStepResult res;
  const Vec2 v_body = world_to_body(s.pose.theta, v_cmd_world);
  const Twist cmd{v_body.x(), v_body.y(), -p.k_theta * wrap_angle(s.pose.theta)};
  WheelSet set = inverse_kinematics(p.geometry, cmd);
  double vmax_seen = 0.0;
  for (const auto& w : set) vmax_seen = std::max(vmax_seen, w.speed);
  if (vmax_seen > p.wheel_speed_max) {
    const double scale = p.wheel_speed_max / vmax_seen;
    for (auto& w : set) w.speed *= scale;
  }
  res.setpoints = set;
  const double max_steer = p.steer_rate_max * dt;
  for (int w = 0; w < 4; ++w) {
    auto& actual = s.wheels[w];
    const double speed = set[w].speed;
    const double target = speed < 1e-9 ? actual.angle : set[w].angle;  // idle: hold the angle
    // Module optimisation: steer to target or target + pi, whichever is closer.
    double diff = wrap_angle(target - actual.angle);
    if (std::abs(diff) > std::numbers::pi / 2.0) diff = wrap_angle(diff + std::numbers::pi);
    actual.angle = wrap_angle(actual.angle + std::clamp(diff, -max_steer, max_steer));
    // Signed drive speed along the actual direction: the set-point velocity projected on it.
    actual.speed = speed * std::cos(target - actual.angle);
  }
  res.twist_body = forward_kinematics(p.geometry, s.wheels);
  res.v_world = body_to_world(s.pose.theta, {res.twist_body.vx, res.twist_body.vy});
  s.pose.x += dt * res.v_world.x();  // eq. (4), explicit Euler
  s.pose.y += dt * res.v_world.y();
  s.pose.theta = wrap_angle(s.pose.theta + dt * res.twist_body.omega);
  return res;
}

}  // namespace cefc::core
