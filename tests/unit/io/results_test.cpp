// summary.json, report.md and the figure runner's failure path.
#include "io/results.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "io/run_events.hpp"
#include "runtime/build_info.hpp"
#include "io/scenario_io.hpp"

namespace cefc::io {
namespace {

namespace fs = std::filesystem;

fs::path temp_dir(const std::string& name) {
  const fs::path dir =
      fs::temp_directory_path() / ("cefc_results_test_" + std::to_string(::getpid())) / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

core::Metrics some_metrics() {
  core::Metrics m;
  m.formation_time_s = 11.41;
  m.leader_iae = 37.5;
  m.leader_rms = 1.25;
  m.max_error = {0.0, 5.5, 4.0};
  m.final_error = {0.0, 1e-14, 2e-14};
  m.string_ratio = {0.0, 0.72};
  m.string_amplification = 0.72;
  m.V_initial = 33.9;
  m.V_final = 1e-29;
  m.V_max_increase = 4e-6;
  m.steps = 8000;
  m.converged = true;
  return m;
}

TEST(Summary, HasTheKeysTheIssueAsksFor) {
  RunInfo info;
  info.wall_time_s = 0.01;
  info.network = {{"counters", {{"0->1", {{"dropped", 3}}}}}};
  info.extra = {{"distributed", {{"mode", "lockstep"}}}};
  const auto j = summary_json(core::Scenario{}, some_metrics(), info);
  for (const char* k : {"formation_time_s", "leader_iae", "leader_rms", "max_error", "final_error",
                        "string_amplification", "converged", "steps", "V_initial", "V_final",
                        "V_max_increase", "scenario", "git_commit", "version", "wall_time_s", "network",
                        "extra"}) {
    EXPECT_TRUE(j.contains(k)) << k;
  }
  EXPECT_EQ(j["formation_time_s"].get<double>(), 11.41);
  EXPECT_EQ(j["max_error"].size(), 2u);  // robots 1..n
  EXPECT_EQ(j["max_error"][0].get<double>(), 5.5);
  EXPECT_EQ(j["leader_max_error"].get<double>(), 5.5);
  EXPECT_EQ(j["string_ratio"].size(), 1u);
  EXPECT_EQ(j["steps"].get<long>(), 8000);
  EXPECT_EQ(j["network"]["counters"]["0->1"]["dropped"].get<int>(), 3);
  EXPECT_EQ(j["extra"]["distributed"]["mode"], "lockstep");
  EXPECT_EQ(j["git_commit"].get<std::string>(), runtime::git_commit());
}

TEST(Summary, NeverFormedIsNull) {
  core::Metrics m = some_metrics();
  m.formation_time_s.reset();
  m.string_amplification.reset();
  const auto j = summary_json(core::Scenario{}, m, RunInfo{});
  EXPECT_TRUE(j["formation_time_s"].is_null());
  EXPECT_TRUE(j["string_amplification"].is_null());
  const auto none = summary_json(core::Scenario{}, std::nullopt, RunInfo{});
  EXPECT_TRUE(none["leader_iae"].is_null());
  EXPECT_TRUE(none.contains("network"));  // every run has the section: null = no network
  EXPECT_TRUE(none["network"].is_null());
}

TEST(Summary, FileParsesAndItsScenarioReloads) {
  const fs::path dir = temp_dir("summary");
  core::Scenario sc = load_scenario_string("law: {name: adaptive, kd: 20}\nseed: 9");
  const fs::path file = write_summary_json(dir, sc, some_metrics(), RunInfo{});
  std::ifstream in(file);
  const auto j = nlohmann::json::parse(in);
  const core::Scenario back = load_scenario_string(j["scenario"].dump());
  EXPECT_EQ(back.law.kind, core::LawKind::kAdaptive);
  EXPECT_EQ(back.law.kd, 20.0);
  EXPECT_EQ(back.seed, 9u);
  EXPECT_FALSE(fs::exists(dir / "summary.json.tmp"));
}

// Why not converged (summary.json why_not_converged, the final line, report.md): each
// failed criterion with its value and the threshold, checked against hand numbers.
TEST(WhyNotConverged, NamesTheLeadersFinalErrorAgainstTheThreshold) {
  core::Metrics m = some_metrics();
  m.final_error = {0.0, 0.165, 0.01};
  m.converged = false;  // formation completed (robot 2 within 0.05 m), the leader is not
  const core::Scenario sc;  // threshold 0.05 m
  const auto why = why_not_converged(sc, m, RunInfo{});
  ASSERT_EQ(why.size(), 1u);
  EXPECT_EQ(why[0].criterion, "leader");
  EXPECT_EQ(why[0].robot, 1);
  EXPECT_EQ(why[0].value, 0.165);
  EXPECT_EQ(why[0].threshold, 0.05);
  EXPECT_EQ(why[0].text, "leader final |e_1| 0.165 m > threshold 0.05 m");
  const auto j = summary_json(sc, m, RunInfo{});
  EXPECT_FALSE(j["converged"].get<bool>());
  ASSERT_EQ(j["why_not_converged"].size(), 1u);
  EXPECT_EQ(j["why_not_converged"][0]["text"], "leader final |e_1| 0.165 m > threshold 0.05 m");
  EXPECT_NE(result_sentence(sc, m, RunInfo{}).find("converged: no (leader final |e_1| 0.165 m > threshold 0.05 m)."),
            std::string::npos);
  const fs::path dir = temp_dir("why");
  std::ifstream in(write_report_md(dir, sc, m, RunInfo{}));
  std::stringstream r;
  r << in.rdbuf();
  EXPECT_NE(r.str().find("| converged | no: leader final \\|e_1\\| 0.165 m > threshold 0.05 m |"), std::string::npos)
      << r.str();
}

TEST(WhyNotConverged, NamesEveryFollowerOutsideTheThresholdAndAttacks) {
  core::Metrics m = some_metrics();
  m.formation_time_s.reset();
  m.max_error = {0.0, 1.0, 1.0, 1.0, 1.0};
  m.final_error = {0.0, 0.01, 0.05, 0.02, 0.3};  // robot 2 exactly at it: not within
  m.converged = false;
  core::Scenario sc;
  sc.robots = {{0, 0, 0}, {-1, 0, 0}, {-2, 0, 0}, {-3, 0, 0}, {-4, 0, 0}};
  sc.formation = {{1.0, 0.0}, {1.0, 0.0}, {1.0, 0.0}};
  RunInfo info;
  info.events = events_json({{"plant", {{"foreign_commands", 2}}}});
  const auto why = why_not_converged(sc, m, info);
  ASSERT_EQ(why.size(), 3u);
  EXPECT_EQ(why[0].text, "robot 2 final |e_2| 0.05 m >= threshold 0.05 m (the formation never completed)");
  EXPECT_EQ(why[1].text, "robot 4 final |e_4| 0.3 m > threshold 0.05 m (the formation never completed)");
  EXPECT_EQ(why[2].criterion, "attack");
  EXPECT_EQ(why[2].value, 2.0);
  m.converged = true;
  m.formation_time_s = 3.0;
  m.final_error = {0.0, 0.01, 0.01, 0.01, 0.01};
  EXPECT_TRUE(why_not_converged(sc, m, RunInfo{}).empty());
  EXPECT_TRUE(summary_json(sc, m, RunInfo{})["why_not_converged"].empty());
  RunInfo nonfinite;
  nonfinite.nonfinite_steps = 4;
  const auto nf = why_not_converged(sc, m, nonfinite);
  ASSERT_EQ(nf.size(), 1u);
  EXPECT_EQ(nf[0].text, "not finite: 4 law call(s) rejected non-finite input");
  EXPECT_EQ(why_not_converged(sc, std::nullopt, RunInfo{})[0].criterion, "metrics");
}

TEST(Report, NamesTheMetrics) {
  const fs::path dir = temp_dir("report");
  const fs::path file = write_report_md(dir, core::Scenario{}, some_metrics(), RunInfo{});
  std::ifstream in(file);
  std::stringstream s;
  s << in.rdbuf();
  EXPECT_NE(s.str().find("11.41 s"), std::string::npos) << s.str();
  EXPECT_NE(s.str().find("leader IAE"), std::string::npos);
  EXPECT_NE(s.str().find("coupled"), std::string::npos);
}

TEST(Figures, AMissingPythonIsReportedNotFatal) {
  const fs::path dir = temp_dir("figures");
  const FigureResult r = make_figures(dir, "/nonexistent/python3", CEFC_PLOT_SCRIPT);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.message.find("/nonexistent/python3"), std::string::npos) << r.message;
}

TEST(Figures, AFailingScriptIsReportedWithItsLastLine) {
  const fs::path dir = temp_dir("figures_fail");
  // No trajectory.csv in dir: plot_run.py exits 1 with a one-line reason.
  const FigureResult r = make_figures(dir, CEFC_PY_PATH, CEFC_PLOT_SCRIPT);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.message.find("plot_run.py"), std::string::npos) << r.message;
}

}  // namespace
}  // namespace cefc::io
