// Real processes over Cyclone DDS on loopback: `cefc run` (plant + one agent per robot)
// against `cefc sim`, chains of 3, 6 and 10 processes, realtime, a killed agent, and
// SIGTERM. Each test has its own domain id (0-9, 13, 14, 20, 56-58; ids 102-214 are avoided: their ports fall in Linux's ephemeral range) and ends by checking that no
// process it started (directly or through cefc run) is still alive.
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "run_test_support.hpp"

namespace cefc::it {
namespace {

using std::chrono::milliseconds;

std::vector<std::string> run_args(const fs::path& scenario, const fs::path& out, int domain,
                                  const std::string& mode) {
  return {kCefc, "run", scenario.string(), "--out", out.string(), "--mode", mode,
          "--domain", std::to_string(domain), "--no-figures", "--quiet", "--timeout", "100"};
}

// (a) The project's strongest test: lockstep over DDS equals the in-process simulator.
// `same_metrics`: when every step is recorded, the metrics cefc run computes from the
// merged rows are the simulator's, bit for bit (with record.every > 1 they are computed
// on the recorded grid only). `set`: --set overrides given to both.
void expect_lockstep_equals_sim(const fs::path& scenario, int domain, const std::string& name,
                                bool same_metrics, const std::vector<std::string>& set = {}) {
  TempDir dir(name);
  runtime::ProcessSupervisor sup;
  const fs::path sim_out = dir.path() / "sim", run_out = dir.path() / "run";
  std::vector<std::string> sim_args{kCefc, "sim", scenario.string(), "--out", sim_out.string(),
                                    "--no-figures", "--quiet"};
  auto lockstep_args = run_args(scenario, run_out, domain, "lockstep");
  for (const std::string& s : set) {
    sim_args.insert(sim_args.end(), {"--set", s});
    lockstep_args.insert(lockstep_args.end(), {"--set", s});
  }
  const auto sim_exit = run_to_end(sup, "sim", sim_args, dir.path() / "sim.log", milliseconds(60000));
  ASSERT_TRUE(sim_exit.ok()) << sim_exit.describe() << "\n" << file_text(dir.path() / "sim.log");
  const auto run_exit = run_to_end(sup, "run", lockstep_args, dir.path() / "run.log", milliseconds(100000));
  ASSERT_TRUE(run_exit.ok()) << run_exit.describe() << "\n" << file_text(dir.path() / "run.log");

  const auto a = io::read_trajectory_csv(sim_out / "trajectory.csv");
  const auto b = io::read_trajectory_csv(run_out / "trajectory.csv");
  ASSERT_GT(a.size(), 1000u);
  EXPECT_LE(max_abs_difference(a, b), 1e-12);
  const auto sa = read_json(sim_out / "summary.json"), sb = read_json(run_out / "summary.json");
  EXPECT_EQ(sa["converged"], sb["converged"]);
  if (same_metrics) {
    for (const char* k : {"formation_time_s", "leader_iae", "leader_max_error", "max_error", "V_final"}) {
      EXPECT_EQ(sa[k], sb[k]) << k;
    }
  }
  // Readiness came over DDS (cefc wait-ready): no ready files, the waiter's log says so.
  EXPECT_FALSE(fs::exists(run_out / "ready"));
  EXPECT_EQ(sb["extra"]["distributed"]["readiness"], "dds");
  EXPECT_NE(file_text(run_out / "logs" / "wait_ready.log").find("ready: plant and agents"), std::string::npos);
  expect_run_children_gone(run_out);
  expect_all_gone(sup);
}

TEST(RunLockstep, EqualsSimOnPaperScenario) {
  expect_lockstep_equals_sim(kScenarios / "paper.yaml", 0, "paper", true);
}

TEST(RunLockstep, EqualsSimOnChain6WithVariedOffsets) {
  expect_lockstep_equals_sim(kScenarios / "chain6.yaml", 1, "chain6", false);  // record every 5
}

// The meet law's relays (c, F, B) travel in RobotState: the agents' chain is the
// simulator's (which computes them in one process), bit for bit, every step recorded.
TEST(RunLockstep, EqualsSimOnChain6WithTheMeetLaw) {
  expect_lockstep_equals_sim(kScenarios / "chain6.yaml", 13, "chain6_meet", true,
                             {"law.name=meet", "record.every=1", "time.duration=30"});
}

// meet_delay reads each sample's age (lockstep: the step it was published at, as the
// simulator counts it) under a network with delay, jitter and loss: still the
// simulator's chain, bit for bit, every step recorded (domain 57).
TEST(RunLockstep, EqualsSimOnChain6WithTheMeetDelayLawUnderDelay) {
  expect_lockstep_equals_sim(kScenarios / "chain6.yaml", 57, "chain6_meet_delay", true,
                             {"law.name=meet_delay", "record.every=1", "time.duration=30",
                              "network.default=delay 30ms 10ms loss 10%"});
}

// fallback.age: publication advances each sample from its publication step, which
// lockstep and the simulator count alike: still bit for bit (domain 56).
TEST(RunLockstep, EqualsSimOnChain6WithThePredictionFromPublicationUnderDelay) {
  expect_lockstep_equals_sim(kScenarios / "chain6.yaml", 56, "chain6_age_publication", true,
                             {"fallback.age=publication", "record.every=1", "time.duration=30",
                              "network.default=delay 30ms 10ms loss 10%"});
}

// (b) + (d): n robots as n + 1 processes converge, and each agent's state reader matched
// exactly its neighbours' writers (DDS's matched publications, from agent_<i>.json).
void expect_chain_converges(int n, int domain) {
  TempDir dir("chain" + std::to_string(n));
  const fs::path sc = write_file(dir.path() / "chain.yaml", near_chain_yaml(n, 20.0));
  const fs::path out = dir.path() / "run";
  runtime::ProcessSupervisor sup;
  const auto ex = run_to_end(sup, "run", run_args(sc, out, domain, "lockstep"), dir.path() / "run.log",
                             milliseconds(100000));
  ASSERT_TRUE(ex.ok()) << ex.describe() << "\n" << file_text(dir.path() / "run.log");

  const auto s = read_json(out / "summary.json");
  EXPECT_EQ(s["n"], n);
  EXPECT_TRUE(s["finite"].get<bool>());
  EXPECT_TRUE(s["converged"].get<bool>()) << s.dump(1);
  ASSERT_TRUE(s["formation_time_s"].is_number());
  EXPECT_LT(s["formation_time_s"].get<double>(), 15.0);
  // Bounded: no follower ever further than its start (0.5 m off; the leader 1.12 m).
  for (const auto& e : s["max_error"]) EXPECT_LE(e.get<double>(), 1.2);
  for (const auto& e : s["final_error"]) EXPECT_LT(e.get<double>(), 0.05);

  for (int i = 1; i <= n; ++i) {
    const auto a = read_json(out / ("agent_" + std::to_string(i) + ".json"));
    std::set<int> expected{i - 1};
    if (i < n) expected.insert(i + 1);
    std::set<int> matched;
    for (const auto& r : a["matched_neighbour_writers"]["robots"]) matched.insert(r.get<int>());
    EXPECT_EQ(matched, expected) << "agent " << i;
    EXPECT_EQ(a["matched_neighbour_writers"]["count"].get<int>(), static_cast<int>(expected.size()))
        << "agent " << i;
    EXPECT_EQ(a["foreign_samples"].get<int>(), 0) << "agent " << i;
  }
  expect_run_children_gone(out);
  expect_all_gone(sup);
}

TEST(RunLockstep, ThreeRobotsConvergeAndMatchOnlyNeighbours) { expect_chain_converges(3, 2); }
TEST(RunLockstep, SixRobotsConvergeAndMatchOnlyNeighbours) { expect_chain_converges(6, 3); }
TEST(RunLockstep, TenRobotsConvergeAndMatchOnlyNeighbours) { expect_chain_converges(10, 4); }

// (c) Realtime: free-running 50 Hz agents and a 200 Hz plant still form the chain.
// Every agent's control loop starts with the plant's first pose, so no period runs
// without a pose (periods_without_pose can only count periods before the first one).
// `priority` > 0: realtime.priority (SCHED_FIFO, agents at P, the plant at P + 1),
// applied when this test runs as root, refused with a reason otherwise.
void expect_realtime_run_converges(int domain, int priority) {
  TempDir dir("realtime" + std::to_string(priority));
  const fs::path sc = write_file(dir.path() / "chain.yaml", near_chain_yaml(3, 10.0));
  const fs::path out = dir.path() / "run";
  runtime::ProcessSupervisor sup;
  auto args = run_args(sc, out, domain, "realtime");
  args.insert(args.end(), {"--set", "realtime.priority=" + std::to_string(priority)});
  const auto ex = run_to_end(sup, "run", args, dir.path() / "run.log", milliseconds(60000));
  ASSERT_TRUE(ex.ok()) << ex.describe() << "\n" << file_text(dir.path() / "run.log");
  const auto s = read_json(out / "summary.json");
  EXPECT_TRUE(s["finite"].get<bool>());
  EXPECT_TRUE(s["converged"].get<bool>()) << s.dump(1);
  for (const auto& e : s["final_error"]) EXPECT_LT(e.get<double>(), 0.05);
  EXPECT_EQ(s["extra"]["distributed"]["mode"], "realtime");
  const bool can = geteuid() == 0;
  for (int i = 1; i <= 3; ++i) {
    const auto a = read_json(out / ("agent_" + std::to_string(i) + ".json"));
    EXPECT_EQ(a["periods_without_pose"].get<std::int64_t>(), 0) << "agent " << i;
    EXPECT_GT(a["steps"].get<std::int64_t>(), 0) << "agent " << i;
    std::int64_t skipped = 0;  // every miss is listed (fewer than 10^4 in a short run)
    for (const auto& e : a["late_events"]) skipped += e["skipped"].get<std::int64_t>();
    EXPECT_EQ(skipped, a["missed_periods"].get<std::int64_t>()) << "agent " << i;
    EXPECT_EQ(a["scheduling"]["fifo_priority"].get<int>(), priority) << "agent " << i;
    EXPECT_EQ(a["scheduling"]["applied"].get<bool>(), priority > 0 && can) << a["scheduling"].dump();
    EXPECT_EQ(a["scheduling"]["error"].get<std::string>().empty(), priority == 0 || can);
  }
  const auto p = read_json(out / "plant.json");
  EXPECT_EQ(p["scheduling"]["fifo_priority"].get<int>(), priority > 0 ? priority + 1 : 0);
  EXPECT_EQ(p["scheduling"]["applied"].get<bool>(), priority > 0 && can) << p["scheduling"].dump();
  expect_run_children_gone(out);
  expect_all_gone(sup);
}
TEST(RunRealtime, ShortRunConverges) { expect_realtime_run_converges(5, 0); }
TEST(RunRealtime, ShortRunUnderFifoSchedulingConverges) { expect_realtime_run_converges(6, 5); }

// (c'') A realtime run of a 3-follower chain is whole: trajectory.csv's rows come by
// control period, robots 0..3 in each (robot 0 on the plant's grid t = k / 50 Hz), so
// plot_run.py makes the five figures, no warning is printed, the final line's step
// count is summary.json's steps (600 = 12 s x 50 Hz), and `cefc collect` on a copy of
// the processes' records gives the same summary.json (but wall_time_s, created_utc).
TEST(RunRealtime, RowsByPeriodFiveFiguresAndCollectGivesTheRunsSummary) {
  TempDir dir("realtime_whole");
  const int n = 3;
  const fs::path sc = write_file(dir.path() / "chain.yaml", near_chain_yaml(n, 12.0));
  const fs::path out = dir.path() / "run";
  runtime::ProcessSupervisor sup;
  const std::vector<std::string> args{kCefc,      "run",      sc.string(), "--out",     out.string(),
                                      "--mode",   "realtime", "--domain",  "14",        "--timeout", "100"};
  const auto ex = run_to_end(sup, "run", args, dir.path() / "run.log", milliseconds(100000));
  const std::string log = file_text(dir.path() / "run.log");
  ASSERT_TRUE(ex.ok()) << ex.describe() << "\n" << log;
  EXPECT_EQ(log.find("warning"), std::string::npos) << log;
  for (const char* f : {"routes", "errors", "d", "q", "V"}) {
    EXPECT_TRUE(fs::exists(out / "figures" / (std::string(f) + ".png"))) << f << "\n" << log;
  }
  const auto s = read_json(out / "summary.json");
  EXPECT_EQ(s["steps"].get<std::int64_t>(), 600);
  EXPECT_NE(log.find(", 600 steps in "), std::string::npos) << log;
  const auto rows = io::read_trajectory_csv(out / "trajectory.csv");
  ASSERT_GT(rows.size(), 400u * (n + 1));
  ASSERT_EQ(rows.size() % (n + 1), 0u);
  const auto k0 = std::llround(rows[0].t / 0.02);
  for (size_t j = 0; j < rows.size(); ++j) {
    ASSERT_EQ(rows[j].robot, static_cast<int>(j % (n + 1))) << "row " << j;
    if (j % (n + 1) == 0) {  // robot 0: the plant's control tick of this period
      ASSERT_EQ(std::llround(rows[j].t / 0.02), k0 + static_cast<std::int64_t>(j / (n + 1))) << "row " << j;
    }
  }
  // The processes' records alone (what any deployment leaves), collected elsewhere.
  const fs::path copy = dir.path() / "records";
  fs::create_directories(copy);
  for (const auto& e : fs::directory_iterator(out)) {
    const std::string name = e.path().filename().string();
    if (name == "summary.json" || name == "trajectory.csv" || name == "report.md" || name == "figures") continue;
    fs::copy(e.path(), copy / name, fs::copy_options::recursive);
  }
  const auto cx = run_to_end(sup, "collect", {kCefc, "collect", copy.string(), "--no-figures", "--quiet"},
                             dir.path() / "collect.log", milliseconds(60000));
  ASSERT_TRUE(cx.ok()) << cx.describe() << "\n" << file_text(dir.path() / "collect.log");
  auto a = s, b = read_json(copy / "summary.json");
  for (auto* j : {&a, &b}) {
    j->erase("wall_time_s");
    j->erase("created_utc");
  }
  EXPECT_EQ(a, b) << "run:\n" << a.dump(1) << "\ncollect:\n" << b.dump(1);
  EXPECT_EQ(io::read_trajectory_csv(copy / "trajectory.csv").size(), rows.size());
  expect_run_children_gone(out);
  expect_all_gone(sup);
}

// The row of `rows` (sorted by t) at or just after t (the last one beyond the end).
const io::TrajectoryRow& row_at(const std::vector<io::TrajectoryRow>& rows, double t) {
  auto it = std::lower_bound(rows.begin(), rows.end(), t, [](const auto& r, double x) { return r.t < x; });
  return it == rows.end() ? rows.back() : *it;
}

// (c') Realtime with the meet law (docs/long_chains.md): free-running 50 Hz agents pass
// c, F and B in RobotState. n = 4 on the near chain (every e_i = (0.5, 0) at the start),
// 12 s. Bounded, converges (the leader included). The relays reach the neighbours, read
// off each robot's rows (its own view): robot 1's E_1 = -B_1 / 2 = -(e_2 + e_3 + e_4) / 2
// needs B_2 from robot 2 (which needs B_3 from robot 3); robot 4's E_4 = F_4 / 2 =
// (e_2 + e_3 + e_4) / 2 needs F_3; without the relays they would be -e_2 / 2 and e_4 / 2
// (measured at t in [0.1, 1.5] s: E_1x within 0.05 m of the relayed value, 0.45 m from
// the other). c: every follower applies clamp(c) + k E with the leader's c, so once
// formed v_i - k E_i = c ~ (0.3, 0) at every robot (a follower without c would stop).
// near_chain_yaml with its law line replaced by `law` (which may add keys).
std::string near_chain_with(int n, double duration_s, const std::string& law) {
  std::string yaml = near_chain_yaml(n, duration_s);
  const std::string base = "law: {name: baseline, k: 1.0}";
  return yaml.replace(yaml.find(base), base.size(), law);
}

// meet_delay over a sample network with 20 ms on every link, free-running 50 Hz agents
// (n = 10, the near chain, 25 s, domain 58): each relay is advanced by its age, read from
// the sample's stamp, so the leader settles on the reference. Measured: formed at 5.40 s
// (sim 5.29 s), median |e_1| over the last 2 s 0.31 mm; the meet law on the same run
// 0.052 m (its leader lags v d ((n - 1)/2 + 1) with d the 20 ms plus the agents' own age).
// The same with k = 2 (docs/stability.md, "The gain").
void expect_meet_delay_converges_in_realtime(double k) {
  TempDir dir("realtime_meet_delay_k" + std::to_string(static_cast<int>(k)));
  const int n = 10, domain = 58;
  const std::string law = "law: {name: meet_delay, k: " + std::to_string(k) + "}\n";
  const fs::path sc = write_file(dir.path() / "chain.yaml",
                                 near_chain_with(n, 25.0, law + "network: {default: \"delay 20ms\"}"));
  const fs::path out = dir.path() / "run";
  runtime::ProcessSupervisor sup;
  const auto ex = run_to_end(sup, "run", run_args(sc, out, domain, "realtime"), dir.path() / "run.log",
                             milliseconds(90000));
  ASSERT_TRUE(ex.ok()) << ex.describe() << "\n" << file_text(dir.path() / "run.log");
  const auto s = read_json(out / "summary.json");
  EXPECT_EQ(s["scenario"]["law"]["name"], "meet_delay") << s["scenario"].dump();
  EXPECT_EQ(s["scenario"]["law"]["k"], k) << s["scenario"].dump();
  EXPECT_TRUE(s["converged"].get<bool>()) << s.dump(1);
  ASSERT_TRUE(s["formation_time_s"].is_number());
  EXPECT_LT(s["formation_time_s"].get<double>(), 15.0);
  const auto a1 = read_json(out / "agent_1.json");
  EXPECT_EQ(a1["network"]["2->1"]["delayed"], a1["network"]["2->1"]["sent"]) << a1.dump();  // the 20 ms applied
  std::vector<double> e1;
  for (const auto& r : io::read_trajectory_csv(out / "robot_1.csv")) {
    if (r.t >= 23.0) e1.push_back(r.e.norm());
  }
  ASSERT_GT(e1.size(), 20u);
  std::nth_element(e1.begin(), e1.begin() + static_cast<std::ptrdiff_t>(e1.size() / 2), e1.end());
  const double median = e1[e1.size() / 2];
  std::printf("realtime meet_delay k = %g, n = 10, 20 ms: formation %.2f s, median |e_1| last 2 s %.5f m\n", k,
              s["formation_time_s"].get<double>(), median);
  EXPECT_LT(median, 0.01);  // the meet law: 0.052 m
  expect_run_children_gone(out);
  expect_all_gone(sup);
}

TEST(RunRealtime, MeetDelayLawConvergesOnTenRobotsOverA20msSampleNetwork) {
  expect_meet_delay_converges_in_realtime(1.0);
}

// Serial with the one above (RUN_SERIAL): domain 58 is free again.
TEST(RunRealtime, MeetDelayLawWithGainTwoConvergesOnTenRobotsOverA20msSampleNetwork) {
  expect_meet_delay_converges_in_realtime(2.0);
}

TEST(RunRealtime, MeetLawRelaysReachTheNeighboursAndTheChainConverges) {
  TempDir dir("realtime_meet");
  const int n = 4, domain = 20;  // domain 20: no other test uses it
  const fs::path sc = write_file(dir.path() / "chain.yaml", near_chain_with(n, 12.0, "law: {name: meet, k: 1.0}"));
  const fs::path out = dir.path() / "run";
  runtime::ProcessSupervisor sup;
  const auto ex = run_to_end(sup, "run", run_args(sc, out, domain, "realtime"), dir.path() / "run.log",
                             milliseconds(60000));
  ASSERT_TRUE(ex.ok()) << ex.describe() << "\n" << file_text(dir.path() / "run.log");
  const auto s = read_json(out / "summary.json");
  EXPECT_EQ(s["extra"]["distributed"]["mode"], "realtime");
  EXPECT_EQ(s["scenario"]["law"]["name"], "meet") << s["scenario"].dump();
  EXPECT_TRUE(s["finite"].get<bool>());
  EXPECT_TRUE(s["converged"].get<bool>()) << s.dump(1);
  ASSERT_TRUE(s["formation_time_s"].is_number());
  EXPECT_LT(s["formation_time_s"].get<double>(), 8.0);  // measured 3.1 s (sim: 3.21 s)
  // Bounded. The start: 1.12 m (leader), 0.5 m; the meet leader first moves toward its
  // followers, so e_1 grows while robot 0 runs ahead before the agents' first commands
  // (measured 1.118 / 0.51 m; the bounds leave 0.3 m/s x 1.3 s of start-up slack).
  ASSERT_EQ(s["max_error"].size(), static_cast<size_t>(n));
  EXPECT_LE(s["max_error"][0].get<double>(), 1.5) << s["max_error"].dump();
  for (int i = 1; i < n; ++i) EXPECT_LE(s["max_error"][i].get<double>(), 0.8) << s["max_error"].dump();
  for (const auto& e : s["final_error"]) EXPECT_LT(e.get<double>(), 0.05) << s["final_error"].dump();

  std::vector<std::vector<io::TrajectoryRow>> rows(n + 1);
  for (int i = 1; i <= n; ++i) {
    rows[i] = io::read_trajectory_csv(out / ("robot_" + std::to_string(i) + ".csv"));
    ASSERT_GT(rows[i].size(), 100u) << "robot " << i;
    EXPECT_TRUE(rows_finite(rows[i])) << "robot " << i;
    const auto a = read_json(out / ("agent_" + std::to_string(i) + ".json"));
    EXPECT_EQ(a["law_nonfinite"].get<std::int64_t>(), 0) << "agent " << i;
  }
  double relay1 = 0, other1 = 0, relay4 = 0, other4 = 0;
  int count = 0;
  for (const auto& r : rows[1]) {
    if (r.t < 0.1 || r.t > 1.5) continue;
    double S = 0.0;
    for (int i = 2; i <= n; ++i) S += row_at(rows[i], r.t).e.x();
    const auto& r4 = row_at(rows[n], r.t);
    relay1 += std::abs(r.E.x() + 0.5 * S);
    other1 += std::abs(r.E.x() + 0.5 * row_at(rows[2], r.t).e.x());
    relay4 += std::abs(r4.E.x() - 0.5 * S);
    other4 += std::abs(r4.E.x() - 0.5 * r4.e.x());
    ++count;
  }
  ASSERT_GT(count, 20);
  relay1 /= count, other1 /= count, relay4 /= count, other4 /= count;
  std::printf("realtime meet: formation %.2f s, max_error %s, final_error %s; E_1 off the relayed value %.3f m "
              "(%.3f without), E_4 %.3f m (%.3f without)\n",
              s["formation_time_s"].get<double>(), s["max_error"].dump().c_str(), s["final_error"].dump().c_str(),
              relay1, other1, relay4, other4);
  EXPECT_LT(relay1, 0.15) << "robot 1's E does not sum the chain behind it (B relay); without: " << other1;
  EXPECT_GT(other1, 2.0 * relay1);
  EXPECT_LT(relay4, 0.15) << "robot 4's E does not sum the chain ahead of it (F relay); without: " << other4;
  EXPECT_GT(other4, 2.0 * relay4);
  for (int i = 1; i <= n; ++i) {  // formed: v_i - k E_i is the common c ~ the reference
    core::Vec2 mean = core::Vec2::Zero();
    int m = 0;
    for (const auto& r : rows[i]) {
      if (r.t < 10.0) continue;
      mean += r.v - r.E;
      ++m;
    }
    ASSERT_GT(m, 20) << "robot " << i;
    mean /= m;
    EXPECT_NEAR(mean.x(), 0.3, 0.03) << "robot " << i;
    EXPECT_NEAR(mean.y(), 0.0, 0.03) << "robot " << i;
  }
  expect_run_children_gone(out);
  expect_all_gone(sup);
}

// Rows of robot_<i>.csv recorded at plant time >= t0.
std::vector<io::TrajectoryRow> rows_after(const fs::path& f, double t0) {
  auto rows = io::read_trajectory_csv(f);
  rows.erase(std::remove_if(rows.begin(), rows.end(), [t0](const auto& r) { return r.t < t0; }), rows.end());
  return rows;
}

std::vector<std::string> agent_argv(const std::vector<std::string>& common, int i) {
  std::vector<std::string> a{kAgent};
  a.insert(a.end(), common.begin(), common.end());
  a.insert(a.end(), {"--id", std::to_string(i)});
  return a;
}

// The plant, then agents 1..n, started directly (not through cefc run) under a
// supervisor: results in DIR/run, logs in DIR/logs, ready files in DIR/ready, their own
// DDS config DIR/dds.xml.
struct DirectRun {
  fs::path out, ready, logs;
  std::vector<std::string> common;    // the arguments plant and agents share
  size_t plant = 0;
  std::vector<size_t> agent;          // agent[i] for robot i (agent[0] unused)
  std::vector<fs::path> ready_files;  // the plant's, then every agent's
};

DirectRun spawn_plant_and_agents(runtime::ProcessSupervisor& sup, const fs::path& dir, const fs::path& sc,
                                 const std::string& mode, int domain, int n) {
  DirectRun r;
  r.out = dir / "run";
  r.ready = dir / "ready";
  r.logs = dir / "logs";
  fs::create_directories(r.ready);
  fs::create_directories(r.logs);
  const fs::path xml = write_dds_config(dir, domain, n + 2);
  r.common = {"--scenario", sc.string(), "--out", r.out.string(), "--mode", mode,
              "--domain", std::to_string(domain), "--dds-config", xml.string(),
              "--ready-dir", r.ready.string()};
  std::vector<std::string> plant_argv{kPlant};
  plant_argv.insert(plant_argv.end(), r.common.begin(), r.common.end());
  r.plant = sup.spawn("plant", plant_argv, r.logs / "plant.log");
  r.agent.resize(n + 1);
  for (int i = 1; i <= n; ++i) {
    r.agent[i] = sup.spawn("agent_" + std::to_string(i), agent_argv(r.common, i),
                           r.logs / ("agent_" + std::to_string(i) + ".log"));
  }
  r.ready_files.push_back(r.ready / "plant");
  for (int i = 1; i <= n; ++i) r.ready_files.push_back(r.ready / ("agent_" + std::to_string(i)));
  return r;
}

// (e) Realtime fault: kill -9 the middle agent of four. Its predecessor acts as the
// tail (eq. 13), its follower holds; no NaN anywhere; restarted, it rejoins and the
// formation completes again.
TEST(RunRealtime, KilledMiddleAgentNeighboursFallBackAndRecover) {
  TempDir dir("fault");
  const int n = 4, domain = 7;
  const double duration = 22.0;
  const fs::path sc = write_file(dir.path() / "chain.yaml", near_chain_yaml(n, duration));
  fs::create_directories(dir.path() / "run");
  runtime::ProcessSupervisor sup;
  const DirectRun procs = spawn_plant_and_agents(sup, dir.path(), sc, "realtime", domain, n);
  const fs::path& out = procs.out;
  const fs::path& logs = procs.logs;
  const size_t plant = procs.plant;
  const std::vector<size_t>& agent = procs.agent;
  ASSERT_TRUE(wait_files(procs.ready_files, milliseconds(30000))) << file_text(logs / "plant.log");
  const auto t_ready = std::chrono::steady_clock::now();

  // The formation forms (about 4 s), then robot 2's process dies without a word.
  std::this_thread::sleep_for(milliseconds(6000));
  ::kill(sup.child(agent[2]).pid, SIGKILL);
  ASSERT_TRUE(sup.wait(agent[2], milliseconds(2000)));
  EXPECT_EQ(sup.child(agent[2]).exit->signal, SIGKILL);
  std::this_thread::sleep_for(milliseconds(3000));
  for (int i : {1, 3, 4}) EXPECT_TRUE(sup.child(agent[i]).running()) << "agent " << i << " stopped with robot 2";
  EXPECT_TRUE(sup.child(plant).running());

  // Restart it with the same arguments: it rejoins; the rest of the run re-forms.
  const size_t again = sup.spawn("agent_2_restarted", agent_argv(procs.common, 2), logs / "agent_2_restarted.log");
  const double t_restart = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_ready).count();
  ASSERT_TRUE(sup.wait(plant, milliseconds(static_cast<long>((duration + 10.0) * 1000.0))))
      << "plant did not finish";
  EXPECT_TRUE(sup.child(plant).exit->ok()) << sup.child(plant).exit->describe();
  for (int i : {1, 3, 4}) {
    EXPECT_TRUE(sup.wait(agent[i], milliseconds(5000))) << "agent " << i << " did not end with the plant";
  }
  sup.stop(again, milliseconds(3000));
  for (int i : {1, 3, 4}) {
    ASSERT_TRUE(sup.child(agent[i]).exit.has_value());
    EXPECT_TRUE(sup.child(agent[i]).exit->ok()) << "agent " << i << ": " << sup.child(agent[i]).exit->describe();
  }
  EXPECT_TRUE(sup.child(again).exit->ok()) << sup.child(again).exit->describe();

  // The neighbours fell back, by their counters; no NaN in any robot's rows.
  const auto a1 = read_json(out / "agent_1.json"), a3 = read_json(out / "agent_3.json");
  EXPECT_GT(a1["tail_periods"].get<std::int64_t>(), 0) << "robot 1 never acted as the tail";
  EXPECT_GT(a3["hold_periods"].get<std::int64_t>(), 0) << "robot 3 never held";
  for (int i = 0; i <= n; ++i) {
    const auto rows = io::read_trajectory_csv(out / ("robot_" + std::to_string(i) + ".csv"));
    EXPECT_FALSE(rows.empty()) << "robot " << i;
    EXPECT_TRUE(rows_finite(rows)) << "robot " << i << " has a non-finite value";
  }
  // Formed again: over the last 2 s of the run, every follower within 5 cm.
  ASSERT_LT(t_restart, duration - 6.0) << "machine too slow for the fault timeline";
  for (int i = 1; i <= n; ++i) {
    const auto rows = rows_after(out / ("robot_" + std::to_string(i) + ".csv"), duration - 2.0);
    ASSERT_FALSE(rows.empty()) << "robot " << i << " recorded nothing at the end";
    double worst = 0.0;
    for (const auto& r : rows) worst = std::max(worst, r.e.norm());
    EXPECT_LT(worst, 0.05) << "robot " << i << " not back in formation";
  }
  expect_all_gone(sup);
}

// (f) Every process exits cleanly (0) within 1 s of SIGTERM, mid-run in lockstep; and
// `cefc run` stopped by SIGINT stops its children and still writes its results.
TEST(RunSignals, EveryProcessExitsCleanlyOnSigterm) {
  TempDir dir("sigterm");
  const int n = 3, domain = 8;
  const fs::path sc = write_file(dir.path() / "chain.yaml", near_chain_yaml(n, 600.0));
  runtime::ProcessSupervisor sup;
  const DirectRun procs = spawn_plant_and_agents(sup, dir.path(), sc, "lockstep", domain, n);
  const fs::path& out = procs.out;
  ASSERT_TRUE(wait_files(procs.ready_files, milliseconds(30000)));
  std::this_thread::sleep_for(milliseconds(500));
  // Agents first, then the plant: each on its own, each must end by itself within 1 s.
  for (size_t c : {procs.agent[1], procs.agent[2], procs.agent[3], procs.plant}) {
    const auto& ch = sup.child(c);
    ASSERT_TRUE(ch.running()) << ch.name << " ended before SIGTERM: " << ch.exit->describe();
    ::kill(ch.pid, SIGTERM);
    EXPECT_TRUE(sup.wait(c, milliseconds(1000))) << ch.name << " still running 1 s after SIGTERM";
    sup.wait(c, milliseconds(3000));
    if (ch.exit) {
      EXPECT_TRUE(ch.exit->ok()) << ch.name << ": " << ch.exit->describe();
    }
  }
  for (int i = 1; i <= n; ++i) {
    const auto rows = io::read_trajectory_csv(out / ("robot_" + std::to_string(i) + ".csv"));
    EXPECT_GT(rows.size(), 10u) << "robot " << i << ": rows not flushed on SIGTERM";
  }
  expect_all_gone(sup);
}

TEST(RunSignals, CefcRunStopsItsChildrenOnSigintAndWritesResults) {
  TempDir dir("sigint");
  const fs::path sc = write_file(dir.path() / "chain.yaml", near_chain_yaml(3, 600.0));
  const fs::path out = dir.path() / "run";
  runtime::ProcessSupervisor sup;
  const size_t run = sup.spawn("run", run_args(sc, out, 9, "lockstep"), dir.path() / "run.log");
  // Started: the run's `cefc wait-ready` saw every announcement over DDS.
  const auto ready_deadline = std::chrono::steady_clock::now() + milliseconds(30000);
  while (file_text(out / "logs" / "wait_ready.log").find("ready: ") == std::string::npos &&
         std::chrono::steady_clock::now() < ready_deadline) {
    std::this_thread::sleep_for(milliseconds(20));
  }
  ASSERT_NE(file_text(out / "logs" / "wait_ready.log").find("ready: "), std::string::npos)
      << file_text(dir.path() / "run.log");
  std::this_thread::sleep_for(milliseconds(1000));
  ::kill(sup.child(run).pid, SIGINT);
  ASSERT_TRUE(sup.wait(run, milliseconds(10000))) << "cefc run still running 10 s after SIGINT";
  EXPECT_EQ(sup.child(run).exit->code, 130) << file_text(dir.path() / "run.log");
  const auto rows = io::read_trajectory_csv(out / "trajectory.csv");
  EXPECT_GT(rows.size(), 40u);
  EXPECT_TRUE(rows_finite(rows));
  const auto s = read_json(out / "summary.json");
  EXPECT_TRUE(s["interrupted"].get<bool>());
  for (const auto& p : s["extra"]["distributed"]["processes"]) {
    EXPECT_EQ(p["exit_code"], 0) << p["name"] << " did not exit cleanly when stopped";
  }
  expect_run_children_gone(out);
  expect_all_gone(sup);
}

}  // namespace
}  // namespace cefc::it
