// Fixtures shared by the agent unit tests (tracker_test, safety_test): a chain of three
// robots and a robot-state sample builder.
#pragma once

#include <cstdint>

#include "agent/samples.hpp"
#include "core/scenario.hpp"

namespace cefc::agent::test {

/// Robot 0 at the origin and robots 1..3 at (-4, 2), (-8, 2), (-9, 0) [m]; two links
/// L = 1 m, psi = pi/2; fallback.silent_after 3 periods; every other key its default.
inline core::Scenario three_robots() {
  core::Scenario sc;
  sc.robots = {{0, 0, 0}, {-4, 2, 0}, {-8, 2, 0}, {-9, 0, 0}};
  sc.formation = {{1.0, 1.5707963267948966}, {1.0, 1.5707963267948966}};
  sc.fallback.silent_after = 3;
  return sc;
}

/// Robot `robot`'s state at `tick` from writer `writer`: pose (x, 2, 0) [m, rad],
/// velocity (vx, 0) [m/s], stamp 1000 ns per tick.
inline StateSample sample(int robot, std::int64_t tick, std::uint64_t writer, double x = 1.0,
                          double vx = 0.5) {
  StateSample s;
  s.robot_id = robot;
  s.tick = tick;
  s.writer = writer;
  s.stamp_ns = 1000 * tick;
  s.pose = {x, 2.0, 0.0};
  s.v = {vx, 0.0};
  return s;
}

}  // namespace cefc::agent::test
