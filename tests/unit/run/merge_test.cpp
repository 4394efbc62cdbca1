// The merge of `cefc run` (tools/run/merge.hpp) keeps each robot's own law values: a V
// that differs from 0.5/(1+q)|E|^2 (what a re-derivation would give) reaches
// trajectory.csv and the metrics unchanged; rows are ordered by step then robot; a
// missing robot file is a problem, not an exception.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "io/trajectory_csv.hpp"
#include "tools/run/merge.hpp"

namespace cefc::tools::run {
namespace {

namespace fs = std::filesystem;

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("cefc_merge_test_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// Robot 0 and robot 1 over two steps (dt = 0.01), robot 1's V set to `v1` (its law's own).
void write_robots(const fs::path& d, double v1) {
  {
    io::TrajectoryCsvWriter w(d / "robot_0.csv");
    for (int k = 0; k < 2; ++k) w.write_row(0.01 * k, 0, {0.0, 0.0, 0.0}, core::Vec2::Zero(), core::LawOutput{});
  }
  io::TrajectoryCsvWriter w(d / "robot_1.csv");
  for (int k = 0; k < 2; ++k) {
    core::LawOutput law;
    law.e = core::Vec2(1.0, 0.0);
    law.E = core::Vec2(2.0, 0.0);  // a re-derivation would give V = 0.5 * 4 = 2 (q = 0)
    law.q = 0.0;
    law.V = v1;
    w.write_row(0.01 * k, 1, {-1.0, 0.0, 0.0}, core::Vec2::Zero(), law);
  }
}

core::Scenario one_follower() {
  core::Scenario sc;
  sc.robots.resize(2);
  sc.formation.clear();
  sc.record_every = 1;
  return sc;
}

TEST(RunMerge, KeepsTheAgentsOwnVInTrajectoryAndMetrics) {
  const fs::path d = fresh_dir("v");
  write_robots(d, 7.25);
  Merged m = merge_rows(find_records({d}), 1, Grid::kSteps, 0.01);
  ASSERT_TRUE(m.problems.empty());
  ASSERT_EQ(m.rows.size(), 4u);
  EXPECT_EQ(m.rows[0].robot, 0);
  EXPECT_EQ(m.rows[1].robot, 1);
  EXPECT_EQ(m.rows[1].V, 7.25);
  EXPECT_EQ(law_of(m.rows[1]).V, 7.25);
  const auto metrics = metrics_of(one_follower(), 0.01, /*true_errors=*/false, m);
  ASSERT_TRUE(metrics.has_value());
  EXPECT_EQ(m.recorded_steps, 2);
  EXPECT_EQ(metrics->V_initial, 7.25);  // 2.0 if the merge re-derived V
  EXPECT_EQ(metrics->V_final, 7.25);
  write_trajectory(d, m);
  const auto back = io::read_trajectory_csv(d / "trajectory.csv");
  ASSERT_EQ(back.size(), 4u);
  EXPECT_EQ(back[3].V, 7.25);
  fs::remove_all(d);
}

TEST(RunMerge, TrueErrorsReplaceEButNotV) {
  const fs::path d = fresh_dir("true");
  write_robots(d, 7.25);
  Merged m = merge_rows(find_records({d}), 1, Grid::kSteps, 0.01);
  const auto metrics = metrics_of(one_follower(), 0.01, /*true_errors=*/true, m);
  ASSERT_TRUE(metrics.has_value());
  EXPECT_EQ(metrics->V_initial, 7.25);
  // True error of robot 1: p_0 - p_1 = (1, 0) with the leader's offset 0: |e| = 1.
  EXPECT_DOUBLE_EQ(metrics->max_error[1], 1.0);
  fs::remove_all(d);
}

TEST(RunMerge, AMissingRobotFileIsAProblem) {
  const fs::path d = fresh_dir("missing");
  write_robots(d, 1.0);
  fs::remove(d / "robot_1.csv");
  const Merged m = merge_rows(find_records({d}), 1, Grid::kSteps, 0.01);
  ASSERT_EQ(m.problems.size(), 1u);
  EXPECT_NE(m.problems[0].find("robot_1.csv missing"), std::string::npos);
  EXPECT_EQ(m.rows.size(), 2u);
  fs::remove_all(d);
}

}  // namespace
}  // namespace cefc::tools::run
