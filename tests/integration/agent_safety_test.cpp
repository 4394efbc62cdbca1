// Issue 9 on the agents' side, each on loopback: a hostile participant this test starts
// (cefc_hostile_peer, the run's domain and dds.xml) forging robot 1's state or the stop
// tick, and faults of the run's own processes (kill -9 of `cefc run`, kill -9 of the
// plant in realtime and lockstep, kill -9 of an agent under --supervise restart). Each asserts what the robots did, what the agents' JSON counted ("events",
// agent_dds/agent.hpp) and that no process is left. Domains 44-49.
#include <signal.h>
#include <sys/types.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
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
using Steady = std::chrono::steady_clock;

double seconds_since(Steady::time_point t0) {
  return std::chrono::duration<double>(Steady::now() - t0).count();
}

// The run's child pids from logs/pids.txt (plant, agent_<i>).
std::vector<pid_t> run_pids(const fs::path& out) {
  std::vector<pid_t> pids;
  std::ifstream in(out / "logs" / "pids.txt");
  std::string name;
  pid_t pid = -1;
  while (in >> name >> pid) pids.push_back(pid);
  return pids;
}

// A pid that is gone or a zombie waiting for its new parent (init) to reap it.
bool pid_finished(pid_t pid) {
  if (!pid_alive(pid)) return true;
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  std::string line;
  if (!std::getline(stat, line)) return true;
  const auto close = line.rfind(')');
  return close != std::string::npos && close + 2 < line.size() && line[close + 2] == 'Z';
}

// Seconds until every pid finished, or -1 after `bound_s`.
double wait_pids_finished(const std::vector<pid_t>& pids, double bound_s) {
  const auto t0 = Steady::now();
  for (;;) {
    bool all = true;
    for (const pid_t p : pids) all = all && pid_finished(p);
    if (all) return seconds_since(t0);
    if (seconds_since(t0) > bound_s) return -1.0;
    std::this_thread::sleep_for(milliseconds(5));
  }
}

// Lockstep: a forged RobotState of robot 1 at (100, 100), ticks from 0 (a new writer, as
// in the observed attack), alternating with the real samples, then at +-1e300. Robot 2
// uses only robot 1's pinned writer: its trajectory is bit-identical to `cefc sim`, and
// agent_2.json counts the forged samples.
TEST(AgentAttack, ForgedLeaderStateIsUnusedInLockstep) {
  TempDir dir("agent_attack_state");
  const int domain = 44;
  const fs::path sc = write_file(dir.path() / "paper.yaml", paper_yaml(900.0));
  const fs::path out = dir.path() / "run";
  runtime::ProcessSupervisor sup;
  const fs::path sim_out = run_sim_reference(sup, dir.path(), sc);
  const size_t run = start_run(sup, dir.path(), sc, out, domain, "lockstep");
  wait_rows(out / "robot_2.csv", 200);  // mid-run: the forged samples alternate with the real ones
  const std::vector<std::vector<std::string>> attacks = {
      {"--kind", "state", "--robot", "1", "--x", "100", "--y", "100", "--count", "300", "--period-us", "3000"},
      {"--kind", "state", "--robot", "1", "--x", "1e300", "--y", "-1e300", "--tick", "1000000", "--count", "100", "--period-us", "3000"}};
  run_hostiles(sup, dir.path(), out, domain, "lockstep", attacks);
  ASSERT_TRUE(sup.wait(run, milliseconds(120000))) << "cefc run did not finish";
  ASSERT_TRUE(sup.child(run).exit.has_value());
  // Attack events were counted: cefc run says so with its documented exit code 5.
  EXPECT_EQ(sup.child(run).exit->code, 5) << file_text(dir.path() / "run.log");

  const auto a2 = agent_json(out, 2);
  const auto& ev = a2["events"];
  std::printf("forged leader state: agent 2 foreign_writer_samples %lld (of 400 sent)\n",
              static_cast<long long>(ev["foreign_writer_samples"].get<std::int64_t>()));
  EXPECT_GE(ev["foreign_writer_samples"].get<std::int64_t>(), 300) << a2.dump(2);
  EXPECT_EQ(ev["out_of_order_samples"].get<std::int64_t>(), 0) << a2.dump(2);
  EXPECT_EQ(ev["writer_restarts"].get<std::int64_t>(), 0) << a2.dump(2);
  EXPECT_EQ(a2["exit_code"].get<int>(), 0);
  expect_same_as_sim(sim_out, out, "the forged state moved a robot");
  expect_nothing_left(out, sup);
}

// Lockstep: forged LockstepTick{stop: true} in the default partition early in the run.
// Every agent ignores it (only the plant's tick writer may stop it), counts it, and the
// run completes bit-identical to `cefc sim`.
TEST(AgentAttack, ForgedStopTickIsIgnored) {
  TempDir dir("agent_attack_stop");
  const int domain = 45;
  const fs::path sc = write_file(dir.path() / "paper.yaml", paper_yaml(200.0));
  const fs::path out = dir.path() / "run";
  runtime::ProcessSupervisor sup;
  const fs::path sim_out = run_sim_reference(sup, dir.path(), sc);
  const size_t run = start_run(sup, dir.path(), sc, out, domain, "lockstep");
  wait_rows(out / "robot_2.csv", 200);  // mid-run
  const auto ex = run_to_end(sup, "hostile", hostile(out, domain, "lockstep",
                             {"--kind", "tick", "--stop", "--tick", "5", "--count", "20", "--period-us", "5000"}),
                             dir.path() / "hostile.log", milliseconds(20000));
  EXPECT_TRUE(ex.ok()) << ex.describe() << " " << file_text(dir.path() / "hostile.log");
  ASSERT_TRUE(sup.wait(run, milliseconds(120000))) << "cefc run did not finish";
  // Attack events were counted: cefc run says so with its documented exit code 5.
  EXPECT_EQ(sup.child(run).exit->code, 5) << file_text(dir.path() / "run.log");
  for (int i = 1; i <= 2; ++i) {
    const auto j = agent_json(out, i);
    const auto rejected = j["events"]["rejected_stop_ticks"].get<std::int64_t>();
    std::printf("forged stop tick: agent %d rejected_stop_ticks %lld (of 20 sent), steps %lld\n", i,
                static_cast<long long>(rejected), static_cast<long long>(j["steps"].get<std::int64_t>()));
    EXPECT_GT(rejected, 0) << j.dump(2);
    EXPECT_EQ(j["steps"].get<std::int64_t>(), 20000) << "agent " << i << " stopped early";
    EXPECT_EQ(j["exit_code"].get<int>(), 0);
  }
  expect_same_as_sim(sim_out, out, "the forged stop tick changed the run");
  expect_nothing_left(out, sup);
}

// kill -9 of `cefc run` while the robots move (realtime, 60 s scenario): its plant and
// agents get SIGTERM from PR_SET_PDEATHSIG and are gone within 5 s; robot 1 moves no
// further than those seconds allow (its rows end soon after the kill).
TEST(AgentFault, KilledSupervisorTakesItsChildrenAlong) {
  TempDir dir("agent_fault_run9");
  const int domain = 46;
  const fs::path sc = write_file(dir.path() / "paper.yaml", paper_yaml(60.0));
  const fs::path out = dir.path() / "run";
  runtime::ProcessSupervisor sup;
  const size_t run = start_run(sup, dir.path(), sc, out, domain, "realtime");
  wait_rows(out / "robot_1.csv", 50);
  const auto pids = run_pids(out);
  ASSERT_GE(pids.size(), 3u);  // plant, agent_1, agent_2 (and helpers such as the readiness waiter)
  const double t_kill_rows = io::read_trajectory_csv(out / "robot_1.csv").back().t;
  ASSERT_EQ(::kill(sup.child(run).pid, SIGKILL), 0);
  ASSERT_TRUE(sup.wait(run, milliseconds(5000)));
  const double gone_s = wait_pids_finished(pids, 5.0);
  std::printf("kill -9 of cefc run: every child gone after %.3f s\n", gone_s);
  EXPECT_GE(gone_s, 0.0) << "a child of cefc run outlived it by more than 5 s";
  // Exited children are zombies until init (their new parent) reaps them: give it 5 s.
  for (int j = 0; j < 500; ++j) {
    bool reaped = true;
    for (const pid_t p : pids) reaped = reaped && !pid_alive(p);
    if (reaped) break;
    std::this_thread::sleep_for(milliseconds(10));
  }
  // The agents stopped on the signal: their files were written, exit 0 (a stop asked for).
  for (int i = 1; i <= 2; ++i) {
    const auto j = agent_json(out, i);
    EXPECT_EQ(j["exit_code"].get<int>(), 0) << j.dump(2);
  }
  const auto rows = io::read_trajectory_csv(out / "robot_1.csv");
  EXPECT_LT(rows.back().t, t_kill_rows + 6.0) << "robot 1 ran on after cefc run was killed";
  EXPECT_LT(rows.back().t, 50.0);
  expect_nothing_left(out, sup);
}

// kill -9 of the plant while `cefc run` is frozen (SIGSTOP: its own supervision cannot
// react, as when it was killed first). Every agent stops its robot (a zero command) and
// exits 1 within its plant-silence bound (realtime 1 s, lockstep 8 s: the plant waits
// for every command, so a step may legitimately take long) plus a loaded host's margin,
// with events.plant_silent = 1.
void killed_plant_stops_the_agents(const std::string& mode, int domain, int bound_ms) {
  TempDir dir("agent_fault_plant_" + mode);
  const fs::path sc = write_file(dir.path() / "paper.yaml", paper_yaml(mode == "lockstep" ? 600.0 : 60.0));
  const fs::path out = dir.path() / "run";
  runtime::ProcessSupervisor sup;
  const size_t run = start_run(sup, dir.path(), sc, out, domain, mode);
  wait_rows(out / "robot_1.csv", 50);
  const pid_t plant = pid_of(out, "plant");
  const std::vector<pid_t> agents = {pid_of(out, "agent_1"), pid_of(out, "agent_2")};
  ASSERT_GT(plant, 0);
  ASSERT_EQ(::kill(sup.child(run).pid, SIGSTOP), 0);
  ASSERT_EQ(::kill(plant, SIGKILL), 0);
  const double bound_s = bound_ms / 1000.0;
  const double agents_s = wait_pids_finished(agents, bound_s + 10.0);
  ASSERT_EQ(::kill(sup.child(run).pid, SIGCONT), 0);
  std::printf("kill -9 of the plant (%s): agents exited after %.3f s (bound %.1f s + margin)\n", mode.c_str(),
              agents_s, bound_s);
  EXPECT_GE(agents_s, 0.0) << "the agents ran on without their plant";
  EXPECT_GE(agents_s, 0.9 * bound_s);  // not before the bound: they waited for the plant
  EXPECT_LT(agents_s, bound_s + 3.0);
  ASSERT_TRUE(sup.wait(run, milliseconds(30000))) << "cefc run did not end";
  for (int i = 1; i <= 2; ++i) {
    const auto j = agent_json(out, i);
    EXPECT_EQ(j["exit_code"].get<int>(), 1) << j.dump(2);
    EXPECT_EQ(j["events"]["plant_silent"].get<int>(), 1) << j.dump(2);
    EXPECT_EQ(j["plant_silent_bound_ms"].get<int>(), bound_ms) << j.dump(2);
    const std::string log = file_text(out / "logs" / ("agent_" + std::to_string(i) + ".log"));
    EXPECT_NE(log.find("robot stopped (zero command)"), std::string::npos) << log;
  }
  expect_nothing_left(out, sup);
}

TEST(AgentFault, KilledPlantStopsTheAgents) { killed_plant_stops_the_agents("realtime", 47, 1000); }
TEST(AgentFault, KilledPlantStopsTheAgentsInLockstep) { killed_plant_stops_the_agents("lockstep", 49, 8000); }

// cefc run --supervise restart (realtime): kill -9 of agent 2 of 3 once the chain has
// formed. cefc run starts it again (restart_delay 0.5 s); meanwhile robot 1 acts as the
// tail and robot 3 holds; the new incarnation rejoins (its neighbours take the new writer
// after the old one's liveliness lapsed: no foreign-writer event) and the formation
// completes again. The run ends cleanly (exit 0: faults only), summary.json counts the
// restart, the dead incarnation's rows are merged, and no process is left.
TEST(AgentFault, SupervisorRestartsAKilledAgent) {
  TempDir dir("agent_fault_restart");
  const int domain = 48, n = 3;
  const double duration = 24.0;
  const fs::path sc = write_file(dir.path() / "chain.yaml", near_chain_yaml(n, duration));
  const fs::path out = dir.path() / "run";
  runtime::ProcessSupervisor sup;
  const size_t run = start_run(sup, dir.path(), sc, out, domain, "realtime", {"--supervise", "restart"});
  wait_rows(out / "robot_2.csv", 300);  // 6 s at 50 Hz: formed
  const pid_t first = pid_of(out, "agent_2");
  ASSERT_GT(first, 0);
  ASSERT_EQ(::kill(first, SIGKILL), 0);
  const auto t_kill = Steady::now();
  pid_t second = -1;
  while (seconds_since(t_kill) < 10.0) {
    second = pid_of(out, "agent_2");
    if (second > 0 && second != first) break;
    std::this_thread::sleep_for(milliseconds(20));
  }
  const double restarted_s = seconds_since(t_kill);
  std::printf("agent_2 killed; restarted as pid %d after %.3f s\n", static_cast<int>(second), restarted_s);
  ASSERT_NE(second, first) << "cefc run did not restart agent_2: " << file_text(dir.path() / "run.log");
  ASSERT_TRUE(sup.wait(run, milliseconds(static_cast<long>((duration + 60.0) * 1000.0)))) << "cefc run did not end";
  EXPECT_EQ(sup.child(run).exit->code, 0) << file_text(dir.path() / "run.log");

  const auto s = read_json(out / "summary.json");
  const auto& ev = s["events"]["processes"];
  EXPECT_EQ(ev["agent_2"]["agent_restarts"].get<int>(), 1) << s["events"].dump(2);
  EXPECT_GT(ev["agent_1"]["tail_periods"].get<int>(), 0) << "robot 1 never acted as the tail";
  EXPECT_GT(ev["agent_3"]["hold_periods"].get<int>(), 0) << "robot 3 never held";
  EXPECT_EQ(s["events"]["totals"]["attack"].get<int>(), 0) << s["events"].dump(2);
  EXPECT_TRUE(fs::exists(out / "robot_2.run1.csv"));
  // Robot 2's rows from both incarnations are in the merged trajectory, in time order.
  const auto rows = io::read_trajectory_csv(out / "trajectory.csv");
  double first_t = -1, last_t = -1;
  for (const auto& r : rows) {
    if (r.robot != 2) continue;
    if (first_t < 0) first_t = r.t;
    last_t = r.t;
  }
  EXPECT_LT(first_t, 1.0);
  EXPECT_GT(last_t, duration - 1.0);
  // Formed again: over the last 2 s every follower within 5 cm.
  for (int i = 1; i <= n; ++i) {
    double worst = 0.0;
    for (const auto& r : rows) {
      if (r.robot == i && r.t > duration - 2.0) worst = std::max(worst, r.e.norm());
    }
    EXPECT_LT(worst, 0.05) << "robot " << i << " not back in formation";
  }
  expect_nothing_left(out, sup);
}

}  // namespace
}  // namespace cefc::it
