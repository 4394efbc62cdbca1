// Unit tests of core/swerve.hpp: inverse kinematics (eqs. 1-3 in the right-handed body
// frame) against hand numbers and the rigid-body relation, the forward round trip, the
// eq. (4) rotation, wrap_angle, and the swerve plant step (steering, heading loop,
// wheel-speed and steering-rate limits); core::RobotBody, the one robot as a plant
// integrates it (core/plant_step.hpp).
#include "core/swerve.hpp"

#include "core/plant_step.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <string>

namespace cefc::core {
namespace {

constexpr double kTol = 1e-12;
constexpr double kPi = std::numbers::pi;

const SwerveGeometry kSquare{0.5, 0.5};  // L = W = 0.5: wheels at (+-0.25, +-0.25)

Twist random_twist(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  Twist t;
  t.vx = u(rng);
  t.vy = u(rng);
  t.omega = u(rng);
  return t;
}

TEST(SwerveKinematics, WheelPositions) {
  const SwerveGeometry g{0.6, 0.4};
  const auto r = wheel_positions(g);
  // fl (+L/2, +W/2), fr (+L/2, -W/2), rl (-L/2, +W/2), rr (-L/2, -W/2); y is LEFT.
  EXPECT_EQ(r[kFrontLeft], Vec2(0.3, 0.2));
  EXPECT_EQ(r[kFrontRight], Vec2(0.3, -0.2));
  EXPECT_EQ(r[kRearLeft], Vec2(-0.3, 0.2));
  EXPECT_EQ(r[kRearRight], Vec2(-0.3, -0.2));
}

TEST(SwerveKinematics, PureTranslationDrivesAllWheelsAlike) {
  const WheelSet w = inverse_kinematics(kSquare, Twist{0.3, 0.4, 0.0});
  for (int i = 0; i < 4; ++i) {
    // |(0.3, 0.4)| = 0.5, angle atan2(0.4, 0.3) for every wheel.
    EXPECT_NEAR(w[i].speed, 0.5, kTol);
    EXPECT_NEAR(w[i].angle, std::atan2(0.4, 0.3), kTol);
  }
}

TEST(SwerveKinematics, PureRotationIsTangentialAtEveryWheel) {
  const WheelSet w = inverse_kinematics(kSquare, Twist{0.0, 0.0, 1.0});
  const auto r = wheel_positions(kSquare);
  // speed = omega |r| = sqrt(0.25^2 + 0.25^2) = 0.35355..., for every wheel.
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(w[i].speed, std::sqrt(0.125), kTol);
  // u = omega (-r_y, r_x): fl (-0.25, 0.25) -> 3pi/4, fr (0.25, 0.25) -> pi/4,
  // rl (-0.25, -0.25) -> -3pi/4, rr (0.25, -0.25) -> -pi/4.
  EXPECT_NEAR(w[kFrontLeft].angle, 3.0 * kPi / 4.0, kTol);
  EXPECT_NEAR(w[kFrontRight].angle, kPi / 4.0, kTol);
  EXPECT_NEAR(w[kRearLeft].angle, -3.0 * kPi / 4.0, kTol);
  EXPECT_NEAR(w[kRearRight].angle, -kPi / 4.0, kTol);
  for (int i = 0; i < 4; ++i) {
    // Perpendicular to the radius: cos(xi) r_x + sin(xi) r_y = 0.
    EXPECT_NEAR(std::cos(w[i].angle) * r[i].x() + std::sin(w[i].angle) * r[i].y(), 0.0, kTol);
  }
}

TEST(SwerveKinematics, MatchesRigidBodyRelationAndSwappedPaperLetters) {
  std::mt19937_64 rng(1);
  const SwerveGeometry g{0.7, 0.45};
  const auto r = wheel_positions(g);
  for (int trial = 0; trial < 200; ++trial) {
    const Twist t = random_twist(rng);
    const WheelSet w = inverse_kinematics(g, t);
    for (int i = 0; i < 4; ++i) {
      // u_w = (v_x - omega r_y, v_y + omega r_x).
      const Vec2 u(t.vx - t.omega * r[i].y(), t.vy + t.omega * r[i].x());
      EXPECT_NEAR(w[i].speed * std::cos(w[i].angle), u.x(), kTol);
      EXPECT_NEAR(w[i].speed * std::sin(w[i].angle), u.y(), kTol);
      EXPECT_GE(w[i].speed, 0.0);
      EXPECT_GE(w[i].angle, -kPi);
      EXPECT_LT(w[i].angle, kPi);
    }
    // The header's letters: a = v_y - omega L/2, b = v_y + omega L/2,
    // c = v_x + omega W/2, d = v_x - omega W/2; fl = (d, b), fr = (c, b), rl = (d, a),
    // rr = (c, a).
    const double a = t.vy - t.omega * g.wheelbase / 2.0, b = t.vy + t.omega * g.wheelbase / 2.0;
    const double c = t.vx + t.omega * g.track / 2.0, d = t.vx - t.omega * g.track / 2.0;
    EXPECT_NEAR(w[kFrontLeft].speed, std::hypot(d, b), kTol);
    EXPECT_NEAR(w[kFrontRight].speed, std::hypot(c, b), kTol);
    EXPECT_NEAR(w[kRearLeft].speed, std::hypot(d, a), kTol);
    EXPECT_NEAR(w[kRearRight].speed, std::hypot(c, a), kTol);
    EXPECT_NEAR(w[kFrontLeft].angle, std::atan2(b, d), kTol);
    EXPECT_NEAR(w[kRearRight].angle, std::atan2(a, c), kTol);
  }
}

TEST(SwerveKinematics, ForwardOfInverseIsIdentity) {
  std::mt19937_64 rng(2);
  for (const SwerveGeometry g : {kSquare, SwerveGeometry{0.8, 0.3}}) {
    for (int trial = 0; trial < 200; ++trial) {
      const Twist t = random_twist(rng);
      const Twist back = forward_kinematics(g, inverse_kinematics(g, t));
      EXPECT_NEAR(back.vx, t.vx, kTol);
      EXPECT_NEAR(back.vy, t.vy, kTol);
      EXPECT_NEAR(back.omega, t.omega, kTol);
    }
  }
}

TEST(SwerveKinematics, ForwardKinematicsIsLeastSquares) {
  // Wheels all at speed 1 along +x, except fl which reads 0: no rigid twist fits.
  // Least squares: v = mean(u) = (3/4, 0); omega = sum(r x u) / sum |r|^2 with
  // r x u = -r_y u_x: fr +0.25, rl -0.25, rr +0.25 -> 0.25 / (4 * 0.125) = 0.5.
  WheelSet w{};
  for (int i = 1; i < 4; ++i) w[i] = WheelState{1.0, 0.0};
  const Twist t = forward_kinematics(kSquare, w);
  EXPECT_NEAR(t.vx, 0.75, kTol);
  EXPECT_NEAR(t.vy, 0.0, kTol);
  EXPECT_NEAR(t.omega, 0.5, kTol);
}

TEST(SwerveKinematics, AnglesAreHalfOpenAtPi) {
  // Straight backwards: atan2(0, -1) = pi, which the half-open range writes as -pi.
  const WheelSet w = inverse_kinematics(kSquare, Twist{-1.0, 0.0, 0.0});
  for (int i = 0; i < 4; ++i) EXPECT_EQ(w[i].angle, -kPi);
}

TEST(Rotation, Eq4BodyToWorld) {
  // theta = pi/2: body forward (1, 0) points along world +y, body left (0, 1) along -x.
  const Vec2 fwd = body_to_world(kPi / 2.0, Vec2(1.0, 0.0));
  const Vec2 left = body_to_world(kPi / 2.0, Vec2(0.0, 1.0));
  EXPECT_NEAR(fwd.x(), 0.0, kTol);
  EXPECT_NEAR(fwd.y(), 1.0, kTol);
  EXPECT_NEAR(left.x(), -1.0, kTol);
  EXPECT_NEAR(left.y(), 0.0, kTol);
  // theta = pi/6, body (2, 1): x' = 2 cos - sin = sqrt(3) - 1/2, y' = 2 sin + cos
  // = 1 + sqrt(3)/2.
  const Vec2 v = body_to_world(kPi / 6.0, Vec2(2.0, 1.0));
  EXPECT_NEAR(v.x(), std::sqrt(3.0) - 0.5, kTol);
  EXPECT_NEAR(v.y(), 1.0 + std::sqrt(3.0) / 2.0, kTol);
}

TEST(Rotation, WorldToBodyInvertsBodyToWorld) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-10.0, 10.0);
  for (int trial = 0; trial < 200; ++trial) {
    const double theta = u(rng);
    const Vec2 v(u(rng), u(rng));
    const Vec2 a = world_to_body(theta, body_to_world(theta, v));
    const Vec2 b = body_to_world(theta, world_to_body(theta, v));
    EXPECT_NEAR((a - v).norm(), 0.0, kTol);
    EXPECT_NEAR((b - v).norm(), 0.0, kTol);
    // A rotation keeps the length.
    EXPECT_NEAR(body_to_world(theta, v).norm(), v.norm(), kTol);
  }
}

TEST(WrapAngle, HandValues) {
  EXPECT_EQ(wrap_angle(0.0), 0.0);
  EXPECT_EQ(wrap_angle(kPi), -kPi);   // half-open: +pi maps to -pi
  EXPECT_EQ(wrap_angle(-kPi), -kPi);
  // 3pi/2 - 2pi = -pi/2; -3pi/2 + 2pi = pi/2; 7 - 2pi = 0.7168...; 2pi -> 0.
  EXPECT_NEAR(wrap_angle(1.5 * kPi), -0.5 * kPi, kTol);
  EXPECT_NEAR(wrap_angle(-1.5 * kPi), 0.5 * kPi, kTol);
  EXPECT_NEAR(wrap_angle(7.0), 7.0 - 2.0 * kPi, kTol);
  EXPECT_NEAR(wrap_angle(2.0 * kPi), 0.0, kTol);
  EXPECT_NEAR(wrap_angle(-7.0), -7.0 + 2.0 * kPi, kTol);
  EXPECT_NEAR(wrap_angle(100.0), 100.0 - 16.0 * 2.0 * kPi, 1e-11);
}

TEST(WrapAngle, AlwaysInHalfOpenRangeAndCongruent) {
  // Around every multiple of pi, a few ulps either side (-pi - 1 ulp once gave +pi).
  for (int m = -20; m <= 20; ++m) {
    double a = m * kPi;
    for (int j = 0; j < 4; ++j) a = std::nextafter(a, -1e9);
    for (int j = 0; j < 9; ++j, a = std::nextafter(a, 1e9)) {
      const double r = wrap_angle(a);
      EXPECT_GE(r, -kPi) << a;
      EXPECT_LT(r, kPi) << a;
      const double turns = (a - r) / (2.0 * kPi);
      EXPECT_NEAR(turns, std::round(turns), 1e-12) << a;
    }
  }
}

SwervePlantParams plant() {
  SwervePlantParams p;
  p.geometry = kSquare;
  p.wheel_speed_max = 1.5;
  p.steer_rate_max = 10.0;
  p.k_theta = 2.0;
  return p;
}

TEST(SwerveStep, FirstStepDrivesTheProjectionOnTheSteeredWheel) {
  SwerveState s;
  const SwerveStepResult r = swerve_step(plant(), Vec2(0.3, 0.4), 0.01, s);
  // Target xi = atan2(0.4, 0.3) = 0.9273 rad; one step steers 10 * 0.01 = 0.1 rad, and
  // each wheel drives 0.5 cos(0.9273 - 0.1) along its angle 0.1.
  const double xi = std::atan2(0.4, 0.3);
  const double speed = 0.5 * std::cos(xi - 0.1);
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(s.wheels[i].angle, 0.1, kTol);
    EXPECT_NEAR(s.wheels[i].speed, speed, kTol);
  }
  EXPECT_NEAR(r.v_world.x(), speed * std::cos(0.1), kTol);
  EXPECT_NEAR(r.v_world.y(), speed * std::sin(0.1), kTol);
  // Explicit Euler, eq. (4) at theta = 0: p = dt v.
  EXPECT_NEAR(s.pose.x, 0.01 * r.v_world.x(), kTol);
  EXPECT_NEAR(s.pose.y, 0.01 * r.v_world.y(), kTol);
}

TEST(SwerveStep, FeasibleCommandIsTrackedOnceTheWheelsHaveSteered) {
  SwerveState s;
  const Vec2 cmd(0.3, 0.4);
  SwerveStepResult r;
  // 0.9273 rad at 0.1 rad per step: steered after 10 steps; run 20.
  for (int k = 0; k < 20; ++k) r = swerve_step(plant(), cmd, 0.01, s);
  EXPECT_NEAR(r.v_world.x(), 0.3, kTol);
  EXPECT_NEAR(r.v_world.y(), 0.4, kTol);
  EXPECT_NEAR(r.twist_body.omega, 0.0, kTol);
  EXPECT_NEAR(s.pose.theta, 0.0, kTol);
}

TEST(SwerveStep, ReverseCommandFlipsTheDriveInsteadOfSteeringPi) {
  SwerveState s;
  SwerveStepResult r;
  // Straight back: the wheels stay at 0 and drive -1 (module optimisation).
  for (int k = 0; k < 3; ++k) r = swerve_step(plant(), Vec2(-1.0, 0.0), 0.01, s);
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(s.wheels[i].angle, 0.0, kTol);
    EXPECT_NEAR(s.wheels[i].speed, -1.0, kTol);
  }
  EXPECT_NEAR(r.v_world.x(), -1.0, kTol);
  EXPECT_NEAR(r.v_world.y(), 0.0, kTol);
}

TEST(SwerveStep, HeadingLoopDrivesThetaToZero) {
  SwerveState s;
  s.pose.theta = 0.3;
  // omega = -2 theta: theta(5 s) ~ 0.3 exp(-10) = 1.4e-5 once the wheels have steered.
  double theta_max = 0.0;
  for (int k = 0; k < 500; ++k) {
    swerve_step(plant(), Vec2(0.2, -0.1), 0.01, s);
    theta_max = std::max(theta_max, std::abs(s.pose.theta));
  }
  EXPECT_LT(std::abs(s.pose.theta), 1e-4);
  EXPECT_LE(theta_max, 0.3);  // no overshoot beyond the start
}

TEST(SwerveStep, WheelSpeedAndSteeringRateLimits) {
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> u(-4.0, 4.0);
  const SwervePlantParams p = plant();
  const double dt = 0.01;
  SwerveState s;
  s.pose.theta = 1.0;
  for (int k = 0; k < 2000; ++k) {
    const Vec2 cmd = k % 50 == 0 ? Vec2(u(rng), u(rng)) : Vec2(3.0, -2.0);
    const WheelSet before = s.wheels;
    const SwerveStepResult r = swerve_step(p, cmd, dt, s);
    for (int i = 0; i < 4; ++i) {
      SCOPED_TRACE("step " + std::to_string(k) + " wheel " + std::to_string(i));
      EXPECT_LE(std::abs(s.wheels[i].speed), p.wheel_speed_max + kTol);
      EXPECT_LE(r.setpoints[i].speed, p.wheel_speed_max + kTol);
      // At most steer_rate_max dt = 0.1 rad per step, measured the short way round.
      EXPECT_LE(std::abs(wrap_angle(s.wheels[i].angle - before[i].angle)),
                p.steer_rate_max * dt + kTol);
    }
  }
}

TEST(SwerveStep, SaturatedTranslationKeepsItsDirection) {
  SwerveState s;
  SwerveStepResult r;
  // |(3, 4)| = 5 > 1.5: all wheels scaled by 1.5 / 5, so v = (0.9, 1.2) after steering.
  for (int k = 0; k < 20; ++k) r = swerve_step(plant(), Vec2(3.0, 4.0), 0.01, s);
  EXPECT_NEAR(r.v_world.x(), 0.9, kTol);
  EXPECT_NEAR(r.v_world.y(), 1.2, kTol);
}

// RobotBody, ideal: p(k+1) = p(k) + dt v(k) (eq. 5), heading kept. (1, 2) + 0.1 (0.5, -1)
// = (1.05, 1.9); the integration is integrate_robot's, bit for bit.
TEST(RobotBody, IdealStepIsEquationFiveAndKeepsTheHeading) {
  RobotBody b(PlantKind::kIdeal, Pose2{1.0, 2.0, 0.3});
  b.step(plant(), Vec2(0.5, -1.0), 0.1);
  EXPECT_NEAR(b.pose().x, 1.05, kTol);
  EXPECT_NEAR(b.pose().y, 1.9, kTol);
  EXPECT_EQ(b.pose().theta, 0.3);
  Vec2 p(1.0, 2.0);
  SwerveState unused;
  integrate_robot(PlantKind::kIdeal, plant(), Vec2(0.5, -1.0), 0.1, p, unused);
  EXPECT_EQ(b.pose().x, p.x());
  EXPECT_EQ(b.pose().y, p.y());
}

// RobotBody, swerve: the pose is swerve_step's (wheels included) from the initial pose,
// the same as the first swerve step above.
TEST(RobotBody, SwerveStepIsTheSwervePlantsFromTheInitialPose) {
  RobotBody b(PlantKind::kSwerve, Pose2{});
  b.step(plant(), Vec2(0.3, 0.4), 0.01);
  SwerveState s;
  const SwerveStepResult r = swerve_step(plant(), Vec2(0.3, 0.4), 0.01, s);
  EXPECT_EQ(b.pose().x, s.pose.x);
  EXPECT_EQ(b.pose().y, s.pose.y);
  EXPECT_EQ(b.pose().theta, s.pose.theta);
  EXPECT_NEAR(b.pose().x, 0.01 * r.v_world.x(), kTol);
  EXPECT_NEAR(b.swerve.wheels[0].angle, 0.1, kTol);
}

}  // namespace
}  // namespace cefc::core
