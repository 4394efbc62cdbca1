// A fleet on its own messaging: one process per robot, states exchanged over plain UDP
// datagrams on 127.0.0.1 (the host's messaging: not DDS, not cefc's bus). Each process
// runs one agent::Follower, integrates its own pose (an ideal drive) and runs --speed
// times faster than real time. Robot 1 computes robot 0 from the reference itself.
//   udp_fleet --id I --n N --port P --start EPOCH_S [--speed S] [--seconds T]
// --start: the fleet's common time origin, wall-clock seconds since the epoch (every
// process is given the same; the robots' clocks are synchronised, as by NTP).
// Robot i listens on port P + i and sends its state to P + i - 1 and P + i + 1 (its chain
// neighbours) every period. Exits 0 when its robot is within 5 cm of its desired position
// at the end, 1 otherwise, 2 on bad arguments or a socket error.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>

#include "cefc/agent/follower.hpp"
#include "cefc/core/scenario.hpp"

namespace {
namespace agent = cefc::agent;

struct Wire {  // one datagram: a robot's state at the time it was sent
  std::int32_t id;
  double t, p[2], v[2], c[2], F[2], B[2];
};

sockaddr_in addr(int port) {
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  return a;
}

double arg(int argc, char** argv, const char* name, double fallback) {
  for (int k = 1; k + 1 < argc; ++k) {
    if (std::strcmp(argv[k], name) == 0) return std::atof(argv[k + 1]);
  }
  return fallback;
}
}  // namespace

int main(int argc, char** argv) {
  const int id = static_cast<int>(arg(argc, argv, "--id", 0));
  const int n = static_cast<int>(arg(argc, argv, "--n", 3));
  const int port = static_cast<int>(arg(argc, argv, "--port", 0));
  const double speed = arg(argc, argv, "--speed", 1.0), seconds = arg(argc, argv, "--seconds", 60.0);
  if (id < 1 || id > n || port <= 0 || !(speed > 0.0) || !(arg(argc, argv, "--start", 0.0) > 0.0)) {
    std::fprintf(stderr, "usage: udp_fleet --id I (1..N) --n N --port P --start EPOCH_S [--speed S > 0] [--seconds T]\n");
    return 2;
  }
  // The paper's scenario, extended to n robots in a column, with q = 1: with q = 5 this
  // chain of 3 does not converge even in `cefc sim` (docs/stability.md).
  cefc::core::Scenario sc;
  sc.law.q = 1.0;
  sc.dt = 0.02;  // the follower's period: this host's 50 Hz loop
  while (sc.n() < n) {
    sc.robots.push_back({sc.robots.back().x - 4.0, sc.robots.back().y, 0.0});
    sc.formation.push_back(sc.formation.back());
  }
  agent::Follower robot;
  try {
    agent::FollowerSetup setup = agent::FollowerSetup::from_scenario(sc, id);
    setup.robot0_from_reference = id == 1;
    robot.configure(setup);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "udp_fleet %d: %s\n", id, e.what());
    return 2;
  }

  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK, 0);
  const sockaddr_in self = addr(port + id);
  if (fd < 0 || ::bind(fd, reinterpret_cast<const sockaddr*>(&self), sizeof self) != 0) {
    std::fprintf(stderr, "udp_fleet %d: cannot bind 127.0.0.1:%d: %s\n", id, port + id, std::strerror(errno));
    return 2;
  }
  // The fleet's common time base (as NTP gives a real fleet): host time 0 is the wall
  // clock's --start [s since the epoch], and runs `speed` times real time.
  const double start = arg(argc, argv, "--start", 0.0);
  auto host_time = [&] {
    const double wall = std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
    return speed * (wall - start);
  };
  const double period = 0.02;
  cefc::core::Vec2 p = sc.robots[static_cast<std::size_t>(id)].position();
  robot.activate(0.0);
  agent::FollowerCommand cmd;
  for (int k = 0; k * period < seconds; ++k) {
    const double t = k * period;
    std::this_thread::sleep_for(std::chrono::duration<double>(std::max(0.0, (t - host_time()) / speed)));
    for (Wire w{}; ::recv(fd, &w, sizeof w, 0) == static_cast<ssize_t>(sizeof w);) {
      const agent::NeighbourState s{{w.p[0], w.p[1]}, {w.v[0], w.v[1]},
                                    {{w.c[0], w.c[1]}, {w.F[0], w.F[1]}, {w.B[0], w.B[1]}}};
      if (w.id == id - 1) robot.on_predecessor(w.t, s);
      if (w.id == id + 1) robot.on_follower(w.t, s);
    }
    robot.on_pose(t, p);
    cmd = robot.update(t, period);
    p += period * cmd.v;  // the robot's own drive
    const agent::NeighbourState out = robot.published();
    // The state of time t + period: the position p(k+1) and the velocity v(k) applied.
    const Wire w{id, t + period, {p.x(), p.y()}, {out.v.x(), out.v.y()}, {out.relay.c.x(), out.relay.c.y()},
                 {out.relay.F.x(), out.relay.F.y()}, {out.relay.B.x(), out.relay.B.y()}};
    for (int j : {id - 1, id + 1}) {
      if (j < 1 || j > n) continue;
      const sockaddr_in to = addr(port + j);
      ::sendto(fd, &w, sizeof w, 0, reinterpret_cast<const sockaddr*>(&to), sizeof to);
    }
  }
  ::close(fd);
  const double e = cmd.law.e.norm();
  std::printf("udp_fleet %d/%d: %.1f s at x%.0f, at (%.3f, %.3f), |e_%d| = %.4f m%s\n", id, n, seconds, speed,
              p.x(), p.y(), id, e, cmd.ok() ? "" : (" (" + cmd.error + ")").c_str());
  return e < 0.05 ? 0 : 1;
}
