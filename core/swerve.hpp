// Swerve-drive kinematics (Section 2) in ONE right-handed body frame:
// x forward, y LEFT, omega counter-clockwise, wheel angles CCW from +x (body).
// Wheel w at body position r_w = (r_x, r_y) moves with the rigid-body velocity
//
//     u_w = (v_x - omega r_y,  v_y + omega r_x)                     (rigid body)
//
// With the wheels at fl (+L/2, +W/2), fr (+L/2, -W/2), rl (-L/2, +W/2), rr (-L/2, -W/2)
// (L front-to-rear, W left-to-right) this is eqs. (1)-(3) with the roles of a and b
// swapped, because the paper's letters assume y to the right (see docs/paper.md):
//
//     a = v_y - omega L/2 (rear),  b = v_y + omega L/2 (front),
//     c = v_x + omega W/2 (right), d = v_x - omega W/2 (left)
//     v_fl = |(d, b)|, v_fr = |(c, b)|, v_rl = |(d, a)|, v_rr = |(c, a)|,
//     xi_fl = atan2(b, d), xi_fr = atan2(b, c), xi_rl = atan2(a, d), xi_rr = atan2(a, c).
#pragma once

#include <array>

#include "core/types.hpp"

namespace cefc::core {

struct SwerveGeometry {
  double wheelbase = 0.5;  ///< L: front-to-rear wheel distance [m], > 0
  double track = 0.5;      ///< W: left-to-right wheel distance [m], > 0
};

enum Wheel : int { kFrontLeft = 0, kFrontRight = 1, kRearLeft = 2, kRearRight = 3 };

/// One wheel module: drive speed [m/s] (signed) and steering angle [rad], body frame.
struct WheelState {
  double speed = 0.0;
  double angle = 0.0;
};
using WheelSet = std::array<WheelState, 4>;

/// Body position of each wheel [m].
std::array<Vec2, 4> wheel_positions(const SwerveGeometry& g);

/// Inverse kinematics, eqs. (1)-(3) in this frame: speeds >= 0, angles in [-pi, pi).
WheelSet inverse_kinematics(const SwerveGeometry& g, const Twist& body);

/// Forward kinematics: the body twist that best explains the four wheel velocities
/// (least squares over 8 equations). Because the wheel positions sum to zero the normal
/// equations decouple: v = mean(u_w), omega = sum(r_w x u_w) / sum(|r_w|^2).
Twist forward_kinematics(const SwerveGeometry& g, const WheelSet& wheels);

/// Rotation R(theta) of eq. (4): world = R(theta) body.
inline Vec2 body_to_world(double theta, const Vec2& v_body) {
  const double c = std::cos(theta), s = std::sin(theta);
  return {c * v_body.x() - s * v_body.y(), s * v_body.x() + c * v_body.y()};
}
inline Vec2 world_to_body(double theta, const Vec2& v_world) {
  const double c = std::cos(theta), s = std::sin(theta);
  return {c * v_world.x() + s * v_world.y(), -s * v_world.x() + c * v_world.y()};
}

/// Wraps an angle to [-pi, pi).
double wrap_angle(double a);

/// Parameters of the swerve plant (an option of the scenario; the ideal plant, eq. 5,
/// is the default).
struct SwervePlantParams {
  SwerveGeometry geometry;
  double wheel_speed_max = 1.5;   ///< [m/s], > 0
  double steer_rate_max = 10.0;   ///< [rad/s], > 0
  double k_theta = 2.0;           ///< heading loop gain, omega = -k_theta wrap(theta) [1/s]
};

/// State of a swerve robot that the plant integrates.
struct SwerveState {
  Pose2 pose;
  WheelSet wheels{};
};

/// Result of one plant step: the applied body twist and world velocity.
struct SwerveStepResult {
  Twist twist_body;
  Vec2 v_world = Vec2::Zero();
  WheelSet setpoints{};
};

/// One zero-order-hold step of the swerve plant: the world velocity command is rotated
/// into the body frame (eq. 4 inverted), the heading loop holds theta at 0, wheel
/// set-points come from inverse_kinematics (scaled down uniformly to wheel_speed_max),
/// each wheel steers toward its set-point at most steer_rate_max*dt (taking the
/// shorter of angle and angle+pi with the speed reversed), drives the set-point speed
/// projected on its actual direction, and forward_kinematics gives the twist that eq.
/// (4) integrates (explicit Euler).
SwerveStepResult swerve_step(const SwervePlantParams& p, const Vec2& v_cmd_world, double dt,
                             SwerveState& state);

}  // namespace cefc::core
