// Attacks on a run, each on loopback with a hostile participant this test starts
// (cefc_hostile_peer, on the run's domain with the run's own dds.xml), and faults of the
// run's own processes. Each test asserts what the robots did (their recorded poses),
// what the plant counted (plant.json "safety"), and that no process is left.
// Domains 40-43.
#include <signal.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "io/trajectory_csv.hpp"
#include "run_test_support.hpp"
#include "safety_support.hpp"

namespace cefc::it {
namespace {

using std::chrono::milliseconds;

// Largest per-axis speed of one robot [m/s] over windows of at least 0.2 s between its
// recorded poses. A row's time is the pose's plant time plus its age when used, and a
// loaded plant catches up late periods back to back, so over 0.2 s of row time the robot
// may cover up to about 0.3 s of plant time; one forged 50 m/s command applied for a
// single 5 ms plant period would add 0.25 m: 1.25 m/s over such a window.
double max_axis_speed(const std::vector<io::TrajectoryRow>& rows) {
  double worst = 0.0;
  size_t j0 = 0;
  for (size_t j = 1; j < rows.size(); ++j) {
    const double dt = rows[j].t - rows[j0].t;
    if (dt < 0.2) continue;
    worst = std::max({worst, std::abs(rows[j].pose.x - rows[j0].pose.x) / dt,
                      std::abs(rows[j].pose.y - rows[j0].pose.y) / dt});
    j0 = j;
  }
  return worst;
}

// Lockstep: forged commands for robot 1 -- 50 m/s with tick 4e18, 1e307 m/s, and 0.9 m/s
// (within the limits) with tick 4e18 -- are dropped by the plant; the run's trajectory
// stays bit-identical to `cefc sim` and the plant counts what it refused. The hostile
// participant's writers are not the robots' pinned command writers, so the plant drops
// every forged command before its command guard (foreign_commands); the guard's own
// rules (tick window, implausible speeds, clamps) are the next line, for a robot's own
// writer: tests/unit/plant/command_guard_test.cpp.
TEST(Attack, ForgedCommandsDoNotMoveTheRobotsInLockstep) {
  TempDir dir("attack_cmd_ls");
  const int domain = 40;
  const fs::path sc = write_file(dir.path() / "paper.yaml", paper_yaml(900.0));
  const fs::path out = dir.path() / "run";
  runtime::ProcessSupervisor sup;
  const fs::path sim_out = run_sim_reference(sup, dir.path(), sc);
  const size_t run = start_run(sup, dir.path(), sc, out, domain, "lockstep");
  const std::vector<std::vector<std::string>> attacks = {
      {"--kind", "command", "--robot", "1", "--vx", "50", "--tick", "4000000000000000000", "--fixed-tick", "--count", "300"},
      {"--kind", "command", "--robot", "2", "--vx", "1e307", "--vy", "-1e307", "--count", "300"},
      {"--kind", "command", "--robot", "1", "--vx", "0.9", "--tick", "4000000000000000000", "--count", "300"}};
  run_hostiles(sup, dir.path(), out, domain, "lockstep", attacks);
  ASSERT_TRUE(sup.wait(run, milliseconds(120000))) << "cefc run did not finish";
  ASSERT_TRUE(sup.child(run).exit.has_value());

  const auto plant = read_json(out / "plant.json");
  const auto& ev = plant["safety"]["events"];
  const auto& robots = plant["safety"]["robots"];
  EXPECT_GT(robots["1"]["foreign_writer_commands"].get<std::int64_t>(), 300) << plant.dump(2);  // 600 sent
  EXPECT_GT(robots["2"]["foreign_writer_commands"].get<std::int64_t>(), 150) << plant.dump(2);  // 300 sent
  EXPECT_EQ(ev["implausible_commands"].get<std::int64_t>(), 0) << "a forged command reached the guard";
  // The run tells: attack events in summary.json, not converged, exit 5.
  EXPECT_EQ(sup.child(run).exit->code, 5) << sup.child(run).exit->describe();
  const auto summary = read_json(out / "summary.json");
  EXPECT_GT(summary["events"]["totals"]["attack"].get<std::int64_t>(), 0) << summary["events"].dump(2);
  EXPECT_GT(summary["events"]["processes"]["plant"]["foreign_commands"].get<std::int64_t>(), 450);
  EXPECT_FALSE(summary["converged"].get<bool>());
  expect_same_as_sim(sim_out, out, "the forged commands moved a robot");
  expect_nothing_left(out, sup);
}

// Realtime: the same forgeries while the robots move at saturation. No robot is ever
// faster than v_max; the real controller keeps control (the formation still completes).
TEST(Attack, ForgedCommandsNeverMakeARobotFasterThanVmaxInRealtime) {
  TempDir dir("attack_cmd_rt");
  const int domain = 41;
  const fs::path sc = write_file(dir.path() / "paper.yaml", paper_yaml(16.0));
  const fs::path out = dir.path() / "run";
  runtime::ProcessSupervisor sup;
  const size_t run = start_run(sup, dir.path(), sc, out, domain, "realtime");
  const size_t h1 = sup.spawn("hostile1", hostile(out, domain, "realtime",
                              {"--kind", "command", "--robot", "1", "--vx", "50", "--tick",
                               "4000000000000000000", "--fixed-tick", "--count", "3000", "--period-us", "1000"}),
                              dir.path() / "hostile1.log");
  const size_t h2 = sup.spawn("hostile2", hostile(out, domain, "realtime",
                              {"--kind", "command", "--robot", "2", "--vx", "1e307", "--count", "3000",
                               "--period-us", "1000"}),
                              dir.path() / "hostile2.log");
  ASSERT_TRUE(sup.wait(run, milliseconds(90000))) << "cefc run did not finish";
  sup.stop(h1, milliseconds(2000));
  sup.stop(h2, milliseconds(2000));

  const auto plant = read_json(out / "plant.json");
  const auto& ev = plant["safety"]["events"];
  std::printf("forged commands (realtime): foreign_commands %lld, implausible_commands %lld, ticks_rejected %lld; "
              "max applied speed robot 1 %.3f, robot 2 %.3f m/s\n",
              static_cast<long long>(ev.value("foreign_commands", std::int64_t{0})),
              static_cast<long long>(ev.value("implausible_commands", std::int64_t{0})),
              static_cast<long long>(ev.value("ticks_rejected", std::int64_t{0})),
              plant["safety"]["robots"]["1"].value("max_applied_speed", -1.0),
              plant["safety"]["robots"]["2"].value("max_applied_speed", -1.0));
  // Not the robots' pinned writers: dropped before the guard (6000 sent, best effort).
  EXPECT_GT(ev["foreign_commands"].get<std::int64_t>(), 1000) << plant.dump(2);
  EXPECT_EQ(ev["implausible_commands"].get<std::int64_t>(), 0) << "a forged command reached the guard";
  EXPECT_EQ(sup.child(run).exit->code, 5) << sup.child(run).exit->describe();
  for (int i = 1; i <= 2; ++i) {
    const auto rows = io::read_trajectory_csv(out / ("robot_" + std::to_string(i) + ".csv"));
    ASSERT_GT(rows.size(), 100u);
    EXPECT_LE(max_axis_speed(rows), 1.6) << "robot " << i;
    // What the plant integrated, per axis, in plant time: never beyond v_max.
    EXPECT_LE(plant["safety"]["robots"][std::to_string(i)]["max_applied_speed"].get<double>(), 1.0)
        << "robot " << i;
    EXPECT_LT(rows.back().e.norm(), 0.05) << "robot " << i << " not in formation at the end";
  }
  expect_nothing_left(out, sup);
}

// Realtime: agent 1 frozen (SIGSTOP) for 2 s while its robot moves at saturation. The
// plant's watchdog stops robot 1 within its bound (3 control periods = 60 ms) instead of
// letting it run on its last command; after SIGCONT the agent takes control again.
TEST(Fault, FrozenAgentsRobotIsStoppedByTheWatchdog) {
  TempDir dir("fault_sigstop");
  const fs::path out = dir.path() / "run";
  runtime::ProcessSupervisor sup;
  // Once the control loop runs (robot_1.csv has rows), agent 1 frozen for 2 s.
  const size_t run = run_freezing_agent1(sup, dir.path(), 42, 18.0, {milliseconds(2000)});
  ASSERT_TRUE(sup.wait(run, milliseconds(90000))) << "cefc run did not finish";

  const auto plant = read_json(out / "plant.json");
  const auto& r1 = plant["safety"]["robots"]["1"];
  EXPECT_GE(r1["watchdog_stops"].get<std::int64_t>(), 1) << plant.dump(2);
  // A fault, not an attack: counted in summary.json events, the run exits 0.
  const auto summary = read_json(out / "summary.json");
  EXPECT_GE(summary["events"]["processes"]["plant"]["watchdog_stops"].get<std::int64_t>(), 1);
  EXPECT_EQ(summary["events"]["totals"]["attack"].get<std::int64_t>(), 0) << summary["events"].dump(2);
  EXPECT_EQ(sup.child(run).exit->code, 0) << sup.child(run).exit->describe();
  // Stopped for most of the 2 s: at least 1.5 s of 5 ms plant periods.
  EXPECT_GE(r1["watchdog_periods"].get<std::int64_t>(), 300) << plant.dump(2);
  // What robot 1 did while its agent was frozen: the freeze is the longest span of robot
  // 1's rows holding at most one row inside. (One, not none: on SIGCONT the agent's
  // receive thread delivers what queued in its socket during the freeze in order, and the
  // loop may act once on a pose that is up to the freeze old before the fresh one arrives;
  // seen in CI: rows at 1.005, 1.785 (a 1.24 s old pose) and 3.045 s.) Across it the
  // robot moved at most v_max x (bound + 2 control periods).
  const auto rows = io::read_trajectory_csv(out / "robot_1.csv");
  ASSERT_GE(rows.size(), 3u);
  size_t before = 0, after = 1;
  for (size_t j = 0; j < rows.size(); ++j) {
    for (size_t k = j + 1; k <= std::min(j + 2, rows.size() - 1); ++k) {
      if (rows[k].t - rows[j].t > rows[after].t - rows[before].t) before = j, after = k;
    }
  }
  ASSERT_GT(rows[after].t - rows[before].t, 1.5) << "no freeze in robot 1's rows";
  const double moved =
      std::hypot(rows[after].pose.x - rows[before].pose.x, rows[after].pose.y - rows[before].pose.y);
  std::printf("frozen agent 1 (2 s SIGSTOP): watchdog_stops %lld, watchdog_periods %lld, robot 1 moved %.3f m "
              "across the freeze (%.3f .. %.3f s)\n",
              static_cast<long long>(r1["watchdog_stops"].get<std::int64_t>()),
              static_cast<long long>(r1["watchdog_periods"].get<std::int64_t>()), moved, rows[before].t,
              rows[after].t);
  EXPECT_LT(moved, 0.15) << "robot 1 ran on for " << moved << " m with its controller frozen";
  // The agent took control again: robot 1 back within the 5 cm threshold after the
  // freeze. (Not "at the last row": on a loaded host the agent may miss the watchdog's
  // 60 ms once more near the end, and the watchdog then stops robot 1 again, as it must;
  // seen beside 4 busy loops: a second stop at t = 17.6 s, |e| 0.067 m at the end.)
  double best_after = INFINITY;
  for (size_t j = after; j < rows.size(); ++j) best_after = std::min(best_after, rows[j].e.norm());
  EXPECT_LT(best_after, 0.05) << "robot 1 never re-formed after the freeze; " << r1.dump();
  expect_nothing_left(out, sup);
}

// Lockstep: agent 1 frozen (SIGSTOP) mid-run for longer than the plant's command timeout
// (5 s). The plant, which steps on its command listener, still sees the timeout from its
// own thread: it ends with exit 4 and one command timeout; no robot's rows go past the
// step the plant was waiting in (the robots did not move on without agent 1), and the
// plant's stop tick ends agent 2 with exit 0.
TEST(Fault, FrozenAgentInLockstepEndsThePlantWithACommandTimeout) {
  TempDir dir("fault_sigstop_ls");
  const int domain = 43;
  const fs::path sc = write_file(dir.path() / "paper.yaml", paper_yaml(3000.0));
  const fs::path out = dir.path() / "run";
  runtime::ProcessSupervisor sup;
  const size_t run = start_run(sup, dir.path(), sc, out, domain, "lockstep");
  const pid_t agent1 = pid_of(out, "agent_1");
  ASSERT_GT(agent1, 0);
  wait_rows(out / "robot_1.csv", 200, milliseconds(30000));
  ASSERT_EQ(::kill(agent1, SIGSTOP), 0);
  const auto frozen = std::chrono::steady_clock::now();
  // The plant ends by itself (command timeout), while agent 1 is still frozen.
  const fs::path plant_json = out / "plant.json";
  const bool ended_in_time = wait_files({plant_json}, milliseconds(30000));
  const auto ended = std::chrono::steady_clock::now() - frozen;
  ASSERT_EQ(::kill(agent1, SIGCONT), 0);
  ASSERT_TRUE(ended_in_time) << "the plant did not end within 30 s of the freeze";
  EXPECT_GE(ended, milliseconds(4900));
  ASSERT_TRUE(sup.wait(run, milliseconds(60000))) << "cefc run did not finish";
  const auto plant = read_json(plant_json);
  EXPECT_EQ(plant["exit_code"].get<int>(), 4) << plant.dump(2);
  EXPECT_EQ(plant["command_timeouts"].get<std::int64_t>(), 1) << plant.dump(2);
  const std::int64_t steps = plant["steps"].get<std::int64_t>();
  EXPECT_LT(steps, 300000) << "the run went on without agent 1";
  // What the robots did: the plant moved them through `steps` steps only (robot 0's rows
  // end at the last one), and no agent computed beyond the step in progress.
  const double dt = 0.01, last_t = static_cast<double>(steps) * dt;
  for (int i = 0; i <= 2; ++i) {
    const auto rows = io::read_trajectory_csv(out / ("robot_" + std::to_string(i) + ".csv"));
    ASSERT_FALSE(rows.empty()) << "robot " << i;
    EXPECT_LE(rows.back().t, last_t + 1e-9) << "robot " << i << " has rows after the plant stopped";
    if (i == 0) {
      EXPECT_NEAR(rows.back().t, last_t - dt, 1e-9) << "robot 0's rows end before the last step";
    }
  }
  EXPECT_EQ(agent_json(out, 2)["exit_code"].get<int>(), 0) << "agent 2 did not end on the plant's stop tick";
  EXPECT_NE(sup.child(run).exit->code, 0) << sup.child(run).exit->describe();
  expect_nothing_left(out, sup);
}

}  // namespace
}  // namespace cefc::it
