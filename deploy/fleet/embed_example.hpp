// The fleet manager of embed_example.cpp, as a function the unit test can run: a chain
// of robots driven by cefc::fleet::FollowerController, with the manager's own "stack"
// (an in-memory message bus and an ideal integrator standing in for odometry and the
// drive) around it.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "core/scenario.hpp"

namespace cefc::fleet::example {

/// One step of the fleet as the manager sees it; index 0 is the reference robot.
struct FleetStep {
  std::int64_t k = 0;
  double t = 0.0;                       ///< t_k = k dt [s]
  std::vector<core::Vec2> p;            ///< positions p_i(k) [m]
  std::vector<core::Vec2> v;            ///< applied velocities v_i(k) [m/s]
};

/// Runs `steps` steps of the chain described by `sc` (its robots, formation, reference,
/// law, limits, dt; ideal plant, delayed reading, perfect messaging) and calls `on_step`
/// after each step's commands. Throws std::invalid_argument on an invalid scenario.
void run_fleet(const core::Scenario& sc, std::int64_t steps,
               const std::function<void(const FleetStep&)>& on_step);

}  // namespace cefc::fleet::example
