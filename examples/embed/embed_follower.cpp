// Embedding cefc's follower in a foreign control loop (the PX4 PositionControl pattern:
// the host owns the loop, the clock and the drives; cefc's agent library does one period
// per call). Robots 1..n of the paper's scenario each get an agent::RealtimeLoop over
// cefc's in-memory transport (agent::InMemoryBus: the host publishes poses and robot 0's
// state into it and takes the commands out; a host with its own messaging implements
// agent::Transport instead). This loop plays the fleet: its own clock (50 Hz, no
// sleeping), robot 0 moving with the reference, ideal drives. Prints the final formation
// error and exits 0 when it is below 5 cm (the paper's threshold), 1 otherwise.
//   embed_follower [SECONDS]   (default 40)
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <vector>

#include "cefc/agent/in_memory_transport.hpp"
#include "cefc/agent/realtime_loop.hpp"
#include "cefc/core/formation.hpp"
#include "cefc/core/reference.hpp"

namespace agent = cefc::agent;
namespace core = cefc::core;

struct HostClock final : agent::Clock {  // the host's time, advanced by its loop
  std::int64_t t = 0;
  std::int64_t now_ns() const override { return t; }
  void sleep_until(std::int64_t t_ns) override { t = t_ns; }
};

int main(int argc, char** argv) {
  const double seconds = argc > 1 ? std::atof(argv[1]) : 40.0;
  core::Scenario sc;  // the paper's: robot 0, leader, follower
  sc.record_every = 0;
  const int n = sc.n();
  agent::InMemoryBus bus(n);
  HostClock clock;
  agent::MemorySink sink;
  agent::RealtimeOptions opt;  // 50 Hz control, poses at every period
  std::vector<std::unique_ptr<agent::InMemoryTransport>> ends;
  std::vector<std::unique_ptr<agent::RealtimeLoop>> robots;
  for (int i = 1; i <= n; ++i) {
    ends.push_back(bus.connect(i));
    robots.push_back(std::make_unique<agent::RealtimeLoop>(sc, i, *ends.back(), clock, sink, opt));
    robots.back()->start();
  }
  const core::ReferenceProfile ref(sc.reference);
  std::vector<core::Pose2> pose = sc.robots;
  const double dt = 1.0 / opt.control_hz;
  std::vector<agent::CommandSample> cmds;
  core::Vec2 v0 = core::Vec2::Zero();
  const auto periods = static_cast<std::int64_t>(seconds * opt.control_hz);
  for (std::int64_t p = 0; p < periods; ++p) {
    bus.publish_state({0, p, clock.t, pose[0], v0});  // robot 0's state, as the plant's
    for (int i = 1; i <= n; ++i) bus.publish_pose({i, p, clock.t, pose[static_cast<size_t>(i)]});
    for (auto& r : robots) r->update(p);  // one period of each follower
    cmds.clear();
    bus.take_commands(cmds);
    for (const auto& c : cmds) {  // the host's drives
      pose[static_cast<size_t>(c.robot_id)].x += dt * c.v_world.x();
      pose[static_cast<size_t>(c.robot_id)].y += dt * c.v_world.y();
    }
    v0 = ref.velocity(static_cast<double>(p) * dt);
    pose[0].x += dt * v0.x();
    pose[0].y += dt * v0.y();
    clock.sleep_until(clock.t + robots[0]->period_ns());
  }
  const core::FormationChain chain(n, sc.formation);
  double worst = 0.0;
  for (int i = 1; i <= n; ++i) {
    const auto e = core::position_error(pose[static_cast<size_t>(i - 1)].position(), chain.offset(i),
                                        pose[static_cast<size_t>(i)].position());
    worst = std::max(worst, e.norm());
  }
  std::printf("embed_follower: %d robots, %.1f s, worst |e| = %.4f m, hold %lld, tail %lld\n", n,
              seconds, worst, static_cast<long long>(robots[0]->summary().hold_periods),
              static_cast<long long>(robots[n - 1]->summary().tail_periods));
  return worst < sc.threshold ? 0 : 1;
}
