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

}  // namespace cefc::core
