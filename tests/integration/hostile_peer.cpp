// cefc_hostile_peer: the hostile participant of the safety tests. It joins a run's domain
// with the run's own Cyclone config (loopback; the test gives it the run's dds.xml) and
// publishes forged samples with the project's own types, as any program on the domain
// could without DDS Security:
//
//   --kind command  VelocityCommand{claim, tick, (vx, vy)} in partition robot/<robot>
//                   (--follow-poses: tick = the newest PoseMeasurement tick read in
//                   robot/<robot>, as robot <robot>'s agent would send)
//   --kind state    RobotState{claim, tick, pose (x, y)} in partition robot/<robot>
//                   (claim: --claim, default --robot, for commands too; robot 3's
//                   identity claiming robot 1 in its own partition robot/3 is --robot 3 --claim 1)
//                   (--distinct-keys: the j-th sample claims robot claim + j, a new key each)
//   --kind pose     PoseMeasurement{robot, tick, pose (x, y)} in partition robot/<robot>
//   --kind tick     LockstepTick{tick, stop} in the default partition
//
// It waits up to --match-ms for a matching reader (exit 3 if none), writes --count
// samples --period-us apart (0: as fast as it can; tick + j for the j-th unless
// --fixed-tick), or fewer if --max-ms passes first (its bound on the writing, 0: none),
// prints one line
// "hostile: <kind> x<written> matched <m> (at the end <e>)" (m: readers matched when the
// writes began) and exits 0. QoS as the run's (--mode).
#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <iostream>
#include <string>
#include <thread>

#include "daemon/options.hpp"
#include "dds/dds.hpp"
#include "idl/adapter.hpp"
#include "runtime/files.hpp"
#include "runtime/options.hpp"
#include "runtime/time_grid.hpp"

using namespace cefc;

int main(int argc, char** argv) {
  CLI::App app{"cefc_hostile_peer: forged samples on a run's domain (tests only)"};
  std::string kind = "command", config, mode = "lockstep";
  int domain = 0, robot = 1, claim = -1, count = 100, period_us = 1000, match_ms = 10000, max_ms = 0;
  double vx = 0.0, vy = 0.0, x = 0.0, y = 0.0;
  std::int64_t tick = 0;
  bool fixed_tick = false, stop = false, follow_poses = false, distinct_keys = false;
  app.add_option("--kind", kind, "command | state | pose | tick")
      ->check(CLI::IsMember({"command", "state", "pose", "tick"}));
  app.add_flag("--distinct-keys", distinct_keys, "state: robot_id claim + j for the j-th sample");
  app.add_option("--domain", domain)->required();
  app.add_option("--dds-config", config, "the run's dds.xml")->required();
  app.add_option("--mode", mode, "lockstep | realtime (the run's QoS)");
  app.add_option("--robot", robot, "the partition robot/<robot> (and the robot_id by default)");
  app.add_option("--claim", claim, "state: the robot_id written (default --robot)");
  app.add_option("--tick", tick);
  app.add_flag("--fixed-tick", fixed_tick, "every sample carries --tick");
  app.add_flag("--follow-poses", follow_poses, "command: tick = the newest pose tick in robot/<robot>");
  app.add_option("--vx", vx);
  app.add_option("--vy", vy);
  app.add_option("--x", x);
  app.add_option("--y", y);
  app.add_flag("--stop", stop, "tick: stop = true");
  app.add_option("--count", count);
  app.add_option("--period-us", period_us);
  app.add_option("--match-ms", match_ms);
  app.add_option("--max-ms", max_ms, "stop writing after this long (0: after --count)");
  CLI11_PARSE(app, argc, argv);
  return runtime::run_guarded("cefc_hostile_peer", [&] {
    const runtime::Mode m = runtime::mode_from_string(mode);
    dds::Participant participant(domain, runtime::read_text_file(config, "--dds-config"));
    idl::Topics topics(participant);
    dds::Publisher pub(participant, {idl::robot_partition(robot)});
    const auto period = std::chrono::microseconds(period_us);
    std::chrono::steady_clock::time_point stop_at = std::chrono::steady_clock::time_point::max();
    int written = 0;
    // After the j-th write: false once --count are written or --max-ms has passed.
    const auto pause = [&] {
      ++written;
      if (period_us > 0) std::this_thread::sleep_for(period);
      return written < count && std::chrono::steady_clock::now() < stop_at;
    };
    const auto state_qos = daemon::state_qos(m, std::chrono::milliseconds(20));
    int matched = 0;  // readers matched when the writes began
    auto wait_match = [&](const dds::WriterBase& w) {
      const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(match_ms);
      while (w.publication_matched().current_count == 0) {
        if (std::chrono::steady_clock::now() > deadline) return false;
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
      }
      matched = static_cast<int>(w.publication_matched().current_count);
      if (max_ms > 0) stop_at = std::chrono::steady_clock::now() + std::chrono::milliseconds(max_ms);
      return true;
    };
    auto report = [&](const dds::WriterBase& w) {
      std::cout << "hostile: " << kind << " x" << written << " matched " << matched << " (at the end "
                << w.publication_matched().current_count << ")" << std::endl;
    };
    if (kind == "command") {
      idl::CommandWriter w(pub, topics.cmd, daemon::stream_qos(m));
      dds::Subscriber sub(participant, {idl::robot_partition(robot)});
      idl::PoseReader poses(sub, topics.pose, daemon::stream_qos(m));
      if (!wait_match(w)) return 3;
      std::int64_t pose_tick = tick;
      for (int j = 0; count > 0; ++j) {
        if (follow_poses) {
          poses.take_each([&](const agent::PoseSample& p, const dds::SampleInfo& info) {
            if (info.valid_data) pose_tick = std::max(pose_tick, p.tick);
          });
        }
        agent::CommandSample c;
        c.robot_id = claim >= 0 ? claim : robot;
        c.tick = follow_poses ? pose_tick : fixed_tick ? tick : tick + j;
        c.stamp_ns = runtime::monotonic_now_ns();
        c.v_world = core::Vec2(vx, vy);
        w.write(c);
        if (!pause()) break;
      }
      report(w);
    } else if (kind == "state") {
      idl::StateWriter w(pub, topics.state, state_qos);
      if (!wait_match(w)) return 3;
      for (int j = 0; count > 0; ++j) {
        agent::StateSample s;
        s.robot_id = (claim >= 0 ? claim : robot) + (distinct_keys ? j : 0);
        s.tick = fixed_tick ? tick : tick + j;
        s.stamp_ns = runtime::monotonic_now_ns();
        s.pose = core::Pose2{x, y, 0.0};
        w.write(s);
        if (!pause()) break;
      }
      report(w);
    } else if (kind == "pose") {
      idl::PoseWriter w(pub, topics.pose, daemon::stream_qos(m));
      if (!wait_match(w)) return 3;
      for (int j = 0; count > 0; ++j) {
        agent::PoseSample p;
        p.robot_id = claim >= 0 ? claim : robot;
        p.tick = fixed_tick ? tick : tick + j;
        p.stamp_ns = runtime::monotonic_now_ns();
        p.pose = core::Pose2{x, y, 0.0};
        w.write(p);
        if (!pause()) break;
      }
      report(w);
    } else {
      idl::TickWriter w(participant, topics.tick, dds::Qos::lockstep());
      if (!wait_match(w)) return 3;
      for (int j = 0; count > 0; ++j) {
        agent::TickSample t;
        t.tick = fixed_tick ? tick : tick + j;
        t.stop = stop;
        t.stamp_ns = runtime::monotonic_now_ns();
        w.write(t);
        if (!pause()) break;
      }
      report(w);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(200));  // let reliable samples go out
    return 0;
  });
}
