// One robot's controller in a host's loop: robot 1 (the leader) of the paper's
// scenario, robot 0 computed from the reference by the follower itself (no plant, no
// messaging), the host's own clock and its own (ideal) drive. Exits 0 when the robot is
// within the paper's 5 cm of its desired position at the end, 1 otherwise.
//   one_robot [SECONDS]   (default 60)
#include <cstdio>
#include <cstdlib>

#include "cefc/agent/follower.hpp"
#include "cefc/core/scenario.hpp"

int main(int argc, char** argv) {
  namespace agent = cefc::agent;
  const double seconds = argc > 1 ? std::atof(argv[1]) : 60.0;
  cefc::core::Scenario sc;  // the paper's scenario
  agent::FollowerSetup setup = agent::FollowerSetup::from_scenario(sc, 1);
  setup.follower.has_follower = false;  // this host runs robot 1 alone: it is the tail
  setup.robot0_from_reference = true;
  agent::Follower robot;
  robot.configure(setup);

  const double period = 0.02;           // the host's 50 Hz loop
  double t = 1000.0;                    // the host's clock, any origin [s]
  cefc::core::Vec2 p = sc.robots[1].position();
  robot.activate(t);
  agent::FollowerCommand cmd;
  for (; t < 1000.0 + seconds; t += period) {
    robot.on_pose(t, p);                // the host's localisation
    cmd = robot.update(t, period);
    if (!cmd.ok()) { std::fprintf(stderr, "one_robot: %s\n", cmd.error.c_str()); return 1; }
    p += period * cmd.v;                // the host's drive
  }
  const double e = cmd.law.e.norm();
  std::printf("one_robot: robot 1 after %.1f s at (%.3f, %.3f), |e_1| = %.4f m\n", seconds, p.x(), p.y(), e);
  return e < 0.05 ? 0 : 1;
}
