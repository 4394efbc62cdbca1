// One robot's plant step under zero-order hold: the one integration used by the
// in-process simulator (sim/simulator.cpp) and the distributed plant (plant/plant.cpp),
// so both move a robot the same way, bit for bit.
//
// Inputs: the plant kind, the swerve parameters (used by the swerve plant only), the
// applied world velocity v(k) [m/s] (after saturation) and dt [s].
// State: p, the robot's world position [m]; swerve, its swerve state (pose and wheels).
// Ideal plant (eq. 5): p(k+1) = p(k) + dt v(k); swerve is not touched.
// Swerve plant: core::swerve_step advances swerve, and p is set to its position.
// Robot 0 (the reference) always moves by eq. (5): pass PlantKind::kIdeal for it.
// No errors: non-finite inputs propagate into the state.
#pragma once

#include "core/scenario.hpp"
#include "core/swerve.hpp"
#include "core/types.hpp"

namespace cefc::core {

inline void integrate_robot(PlantKind kind, const SwervePlantParams& params, const Vec2& v,
                            double dt, Vec2& p, SwerveState& swerve) {
  if (kind == PlantKind::kIdeal) {
    p += dt * v;
    return;
  }
  swerve_step(params, v, dt, swerve);
  p = swerve.pose.position();
}

/// One robot's body as a plant integrates it: the state integrate_robot advances and the
/// pose a plant reports (plant/ measures it; an agent keeps one as the model of its own
/// plant, agent/lockstep_driver.hpp). kind: the robot's plant (kIdeal for robot 0).
/// pose(): the ideal plant reports (p, theta) with theta as it started; the swerve plant
/// its swerve pose.
struct RobotBody {
  PlantKind kind = PlantKind::kIdeal;
  Vec2 p = Vec2::Zero();
  double theta = 0.0;
  SwerveState swerve{};

  RobotBody() = default;
  RobotBody(PlantKind k, const Pose2& initial)
      : kind(k), p(initial.position()), theta(initial.theta), swerve{initial, {}} {}
  Pose2 pose() const { return kind == PlantKind::kSwerve ? swerve.pose : Pose2{p.x(), p.y(), theta}; }
  void step(const SwervePlantParams& params, const Vec2& v, double dt) {
    integrate_robot(kind, params, v, dt, p, swerve);
  }
};

}  // namespace cefc::core
