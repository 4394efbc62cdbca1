// The collect and report stages (tools/run/collect.hpp, report.hpp, records.hpp) on
// hand-made records, without a process: a realtime run's rows grouped by control period
// (robots 0..n in each; an agent's phase near half a period does not move its rows;
// a skipped period is held, a second row in a period supersedes the first, rows outside
// the periods are dropped), steps = plant periods / (plant_hz / control_hz), records in
// subfolders (a compose project's layout), a missing or torn record named and the rest
// still reported (exit 1), a record name found twice refused.
#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>
#include <string>
#include <vector>

#include "io/trajectory_csv.hpp"
#include "tools/commands.hpp"
#include "tools/run/collect.hpp"
#include "tools/run/report.hpp"

namespace cefc::tools::run {
namespace {

namespace fs = std::filesystem;

struct TempDir {
  fs::path path;
  explicit TempDir(const std::string& name)
      : path(fs::temp_directory_path() / ("cefc_collect_test_" + name + "_" + std::to_string(::getpid()))) {
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() { fs::remove_all(path); }
};

core::Scenario two_followers() {
  core::Scenario sc;
  sc.robots = {{0, 0, 0}, {-1, 0, 0}, {-2, 0, 0}};
  sc.formation = {{1.0, 0.0}};
  sc.duration = 0.12;
  sc.record_every = 1;
  return sc;
}

void write_rows(const fs::path& file, int robot, const std::vector<double>& ts) {
  fs::create_directories(file.parent_path());
  io::TrajectoryCsvWriter w(file);
  for (double t : ts) w.write_row(t, robot, {static_cast<double>(-robot), 0.0, 0.0}, core::Vec2::Zero(), {});
}

void write_json(const fs::path& file, const nlohmann::json& j) {
  fs::create_directories(file.parent_path());
  std::ofstream(file) << j.dump(2);
}

// A realtime run's records, P = 0.02 s: robot 0 on the plant's grid (k = 0..5), robot 1
// at phase ~P/2 with jitter (0.0101 and 0.0299 both round to period 1, yet are its
// periods 1 and 2), robot 2 skipping period 2 and writing twice in period 3.
void realtime_records(const fs::path& d, const std::string& sub0 = "", const std::string& sub1 = "",
                      const std::string& sub2 = "") {
  write_rows(d / sub0 / "robot_0.csv", 0, {0.0, 0.02, 0.04, 0.06, 0.08, 0.10});
  write_rows(d / sub1 / "robot_1.csv", 1, {0.0101, 0.0299, 0.0502, 0.0698, 0.0901, 0.1102});
  write_rows(d / sub2 / "robot_2.csv", 2, {0.001, 0.021, 0.061, 0.0655, 0.081, 0.101});
  write_json(d / sub0 / "plant.json", {{"mode", "realtime"}, {"steps", 24}, {"exit_code", 0}});
  write_json(d / sub1 / "agent_1.json", {{"mode", "realtime"}, {"exit_code", 0}, {"hold_periods", 0}});
  write_json(d / sub2 / "agent_2.json", {{"mode", "realtime"}, {"exit_code", 0}, {"hold_periods", 3}});
}

TEST(Collect, RealtimeRowsAreGroupedByPeriodThenRobot) {
  TempDir d("grid");
  realtime_records(d.path);
  const CollectedRun c = collect_run(two_followers(), find_records({d.path}));
  EXPECT_EQ(c.mode, "realtime");
  EXPECT_FALSE(c.failed) << c.error;
  // Periods 1..5 (the first with every robot .. robot 0's last), 3 robots each.
  ASSERT_EQ(c.merged.rows.size(), 15u);
  for (size_t j = 0; j < c.merged.rows.size(); ++j) {
    EXPECT_EQ(c.merged.rows[j].robot, static_cast<int>(j % 3)) << j;
    EXPECT_EQ(c.merged.period[j], static_cast<std::int64_t>(1 + j / 3)) << j;
  }
  EXPECT_DOUBLE_EQ(c.merged.rows[1].t, 0.0101);  // robot 1, period 1
  EXPECT_DOUBLE_EQ(c.merged.rows[4].t, 0.0299);  // robot 1, period 2 (not merged into 1)
  EXPECT_DOUBLE_EQ(c.merged.rows[5].t, 0.021);   // robot 2 held in period 2
  EXPECT_DOUBLE_EQ(c.merged.rows[8].t, 0.0655);  // robot 2's second row of period 3
  EXPECT_EQ(c.merged.held, 1);
  EXPECT_EQ(c.merged.superseded, 1);
  EXPECT_EQ(c.merged.dropped, 3);  // robot 0 and 2 at period 0, robot 1 at period 6
  EXPECT_EQ(c.merged.recorded_steps, 5);
  EXPECT_EQ(c.info.steps_completed, 6);  // 24 plant periods of 200 Hz / 4
  EXPECT_DOUBLE_EQ(c.info.control_period_s, 0.02);
  EXPECT_EQ(c.info.command, "collect");
  EXPECT_EQ(c.info.events["processes"]["agent_2"]["hold_periods"], 3);
  EXPECT_EQ(c.info.extra["distributed"]["periods"]["held_rows"], 1);
}

TEST(Collect, FindsRecordsInSubfoldersAndReportsTheStandardFiles) {
  TempDir d("compose");
  realtime_records(d.path / "results", "plant", "agent1", "agent2");
  const CollectedRun c = collect_run(two_followers(), find_records({d.path / "results"}));
  EXPECT_FALSE(c.failed) << c.error;
  EXPECT_EQ(c.merged.rows.size(), 15u);
  const io::ResultsWritten w = report_run(d.path, c, std::nullopt);
  for (const char* f : {"trajectory.csv", "summary.json", "report.md"}) EXPECT_TRUE(fs::exists(d.path / f)) << f;
  EXPECT_FALSE(fs::exists(d.path / ".trajectory.csv.partial"));
  EXPECT_EQ(io::read_trajectory_csv(d.path / "trajectory.csv").size(), 15u);
  EXPECT_EQ(exit_code_of(c, w), kExitOk);
  const std::string line = final_lines("cefc collect", c, d.path, w);
  EXPECT_NE(line.find(": 6 steps."), std::string::npos) << line;  // = summary.json steps
}

TEST(Collect, AMissingRecordIsNamedAndTheRestIsStillReported) {
  TempDir d("missing");
  realtime_records(d.path);
  fs::remove(d.path / "robot_2.csv");
  fs::remove(d.path / "agent_1.json");
  const CollectedRun c = collect_run(two_followers(), find_records({d.path}));
  EXPECT_TRUE(c.failed);
  EXPECT_EQ(c.error, "records incomplete: robot_2.csv missing");
  ASSERT_EQ(c.problems.size(), 2u);
  EXPECT_EQ(c.problems[1], "agent_1.json missing");
  EXPECT_FALSE(c.merged.rows.empty());  // robots 0 and 1 are still merged
  const io::ResultsWritten w = report_run(d.path, c, std::nullopt);
  EXPECT_EQ(exit_code_of(c, w), kExitRunFailed);
  EXPECT_TRUE(fs::exists(d.path / "summary.json"));
}

TEST(Collect, ATornRowIsNamedWithItsFileAndTheRowsBeforeItAreKept) {
  TempDir d("torn");
  realtime_records(d.path);
  std::ofstream(d.path / "robot_1.csv", std::ios::app) << "0.13,1,-1,0";  // killed mid-row
  const CollectedRun c = collect_run(two_followers(), find_records({d.path}));
  EXPECT_TRUE(c.failed);
  ASSERT_EQ(c.problems.size(), 1u);
  EXPECT_NE(c.problems[0].find("robot_1.csv"), std::string::npos) << c.problems[0];
  EXPECT_EQ(c.merged.rows.size(), 15u);  // the complete rows, as without the torn one
}

TEST(Collect, ARecordFoundTwiceIsRefusedNamingBoth) {
  TempDir d("twice");
  realtime_records(d.path);
  write_rows(d.path / "hosts" / "pc1" / "robot_1.csv", 1, {0.0});
  try {
    find_records({d.path});
    FAIL() << "two robot_1.csv accepted";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find((d.path / "robot_1.csv").string()), std::string::npos) << what;
    EXPECT_NE(what.find((d.path / "hosts" / "pc1" / "robot_1.csv").string()), std::string::npos) << what;
  }
  // Figures and hidden folders are not searched.
  fs::remove_all(d.path / "hosts");
  write_rows(d.path / "figures" / "robot_1.csv", 1, {0.0});
  write_rows(d.path / ".old" / "robot_1.csv", 1, {0.0});
  EXPECT_EQ(find_records({d.path}).find("robot_1.csv"), d.path / "robot_1.csv");
}

TEST(Collect, LockstepRowsKeepTheSimulatorsOrder) {
  TempDir d("lockstep");
  write_rows(d.path / "robot_1.csv", 1, {0.0, 0.01, 0.02});
  write_rows(d.path / "robot_0.csv", 0, {0.0, 0.01, 0.02});
  write_rows(d.path / "robot_2.csv", 2, {0.0, 0.01, 0.02});
  write_json(d.path / "plant.json", {{"mode", "lockstep"}, {"steps", 3}});
  write_json(d.path / "agent_1.json", {{"mode", "lockstep"}, {"exit_code", 0}});
  write_json(d.path / "agent_2.json", {{"mode", "lockstep"}, {"exit_code", 4}});
  core::Scenario sc = two_followers();
  sc.duration = 0.03;
  const CollectedRun c = collect_run(sc, find_records({d.path}));
  ASSERT_EQ(c.merged.rows.size(), 9u);
  for (size_t j = 0; j < 9; ++j) EXPECT_EQ(c.merged.rows[j].robot, static_cast<int>(j % 3));
  EXPECT_EQ(c.info.steps_completed, 3);
  EXPECT_TRUE(c.failed);  // agent 2's counters say it exited 4
  EXPECT_EQ(c.error, "agent_2 exited 4 (agent_2.json exit_code; see its log)");
}

}  // namespace
}  // namespace cefc::tools::run
