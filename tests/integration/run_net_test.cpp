// `cefc run` with a network section: the sample-level model in the agents' receive paths
// (lockstep) gives `cefc sim`'s trajectory, metrics (both on TRUE errors) and per-link
// counters (summary.json's top-level "network" section). Domain ids 10-19 only (0-9 and
// 20-99 are other tests' and cefc run's automatic ones; 102-214 fall in Linux's ephemeral
// port range).
#include <algorithm>
#include <chrono>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "run_test_support.hpp"

namespace cefc::it {
namespace {

using std::chrono::milliseconds;

TEST(RunNetLockstep, EqualsSimWithDelayAndLossOnPaperScenario) {
  TempDir dir("net_lockstep");
  const fs::path scenario = kScenarios / "paper.yaml";
  const std::vector<std::string> sets{"--set", "network.default=delay 30ms loss 10%", "--set", "seed=7"};
  tools::ProcessSupervisor sup;
  const fs::path sim_out = dir.path() / "sim", run_out = dir.path() / "run";
  std::vector<std::string> sim_argv{kCefc, "sim", scenario.string(), "--out", sim_out.string(),
                                    "--no-figures", "--quiet"};
  sim_argv.insert(sim_argv.end(), sets.begin(), sets.end());
  const auto sim_exit = run_to_end(sup, "sim", sim_argv, dir.path() / "sim.log", milliseconds(60000));
  ASSERT_TRUE(sim_exit.ok()) << sim_exit.describe() << "\n" << file_text(dir.path() / "sim.log");
  std::vector<std::string> run_argv{kCefc, "run", scenario.string(), "--out", run_out.string(),
                                    "--mode", "lockstep", "--domain", "10", "--no-figures", "--quiet",
                                    "--timeout", "100"};
  run_argv.insert(run_argv.end(), sets.begin(), sets.end());
  const auto run_exit = run_to_end(sup, "run", run_argv, dir.path() / "run.log", milliseconds(110000));
  ASSERT_TRUE(run_exit.ok()) << run_exit.describe() << "\n" << file_text(dir.path() / "run.log");

  const auto a = io::read_trajectory_csv(sim_out / "trajectory.csv");
  const auto b = io::read_trajectory_csv(run_out / "trajectory.csv");
  ASSERT_GT(a.size(), 1000u);
  EXPECT_EQ(max_abs_difference(a, b), 0.0);

  const auto sa = read_json(sim_out / "summary.json"), sb = read_json(run_out / "summary.json");
  for (const char* k : {"formation_time_s", "converged", "finite", "leader_iae", "leader_rms",
                        "leader_max_error", "max_error", "final_error", "string_ratio", "V_initial",
                        "V_final", "V_max_increase"}) {
    EXPECT_EQ(sa[k], sb[k]) << k;
  }
  EXPECT_TRUE(sb["extra"]["distributed"]["metrics_true_errors"].get<bool>());
  // The metrics are on true errors, not the robots' own stale view: recomputing the
  // leader's max error from the rows' e gives something else (30 ms of delay at 0.3 m/s).
  double view_max = 0.0;
  for (const auto& r : b) {
    if (r.robot == 1) view_max = std::max(view_max, r.e.norm());
  }
  EXPECT_NE(view_max, sb["leader_max_error"].get<double>());

  // summary.json's top-level network section: the same layout and the same counters.
  ASSERT_TRUE(sa["network"].is_object()) << sa.dump(1);
  ASSERT_TRUE(sb["network"].is_object()) << sb.dump(1);
  EXPECT_EQ(sa["network"], sb["network"]);
  EXPECT_EQ(sb["network"]["default"], "delay 30ms loss 10%");
  EXPECT_EQ(sb["network"]["seed"], 7);
  const auto& c = sb["network"]["counters"];
  for (const char* key : {"0->1", "1->2", "2->1"}) {
    ASSERT_TRUE(c.contains(key)) << key << " in " << c.dump();
    const auto& l = c[key];
    for (const char* f : {"sent", "delivered", "dropped", "duplicated", "reordered"}) {
      EXPECT_TRUE(l.contains(f)) << key << "." << f;
    }
    EXPECT_EQ(l["sent"].get<long>(), sb["steps"].get<long>()) << key;  // one sample per step
    EXPECT_GT(l["dropped"].get<long>(), 0) << key;
    EXPECT_EQ(l["sent"].get<long>(), l["delivered"].get<long>() + l["dropped"].get<long>()) << key;
  }
  expect_run_children_gone(run_out);
  expect_all_gone(sup);
}

}  // namespace
}  // namespace cefc::it
