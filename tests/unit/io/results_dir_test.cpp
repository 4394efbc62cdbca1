// ResultsDir (old or new, never mixed), check_output_size, the events section and
// the non-finite rule of summary.json.
#include "io/results_dir.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include "io/results.hpp"
#include "io/run_events.hpp"

namespace cefc::io {
namespace {

namespace fs = std::filesystem;

fs::path temp_dir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("cefc_results_dir_test_" + std::to_string(::getpid())) / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

void write(const fs::path& f, const std::string& text) { std::ofstream(f) << text; }

TEST(ResultsDir, ACommittedRunReplacesThePreviousWhole) {
  const fs::path out = temp_dir("commit") / "out";
  fs::create_directories(out);
  write(out / "summary.json", "{\"old\": 1}");
  write(out / "report.md", "old");
  {
    ResultsDir r(out);
    EXPECT_TRUE(fs::is_empty(r.path()));  // nothing old beside the new files
    EXPECT_TRUE(fs::exists(out / "report.md"));  // the previous run stays whole meanwhile
    write(r.path() / "summary.json", "{\"new\": 1}");
    r.commit();
  }
  EXPECT_FALSE(fs::exists(out / "report.md"));
  std::ifstream in(out / "summary.json");
  std::string s((std::istreambuf_iterator<char>(in)), {});
  EXPECT_EQ(s, "{\"new\": 1}");
  for (const auto& e : fs::directory_iterator(out.parent_path())) EXPECT_EQ(e.path(), out);  // nothing aside
}

TEST(ResultsDir, AFailedRunLeavesThePreviousAsItWas) {
  const fs::path out = temp_dir("fail") / "out";
  fs::create_directories(out);
  write(out / "summary.json", "old");
  write(out / "report.md", "old");
  try {
    ResultsDir r(out);
    write(r.path() / "trajectory.csv", "t,robot\n0,");  // a truncated CSV, then a full disk
    throw std::runtime_error("disk full");
  } catch (const std::runtime_error&) {
  }
  EXPECT_TRUE(fs::exists(out / "summary.json"));
  EXPECT_TRUE(fs::exists(out / "report.md"));
  EXPECT_FALSE(fs::exists(out / "trajectory.csv"));
}

// While a run writes, the previous run stays in `out` untouched: the new files are in
// a temporary directory beside it, swapped in by commit().
TEST(ResultsDir, ThePreviousRunStaysWholeWhileTheNewOneWrites) {
  const fs::path out = temp_dir("during") / "out";
  fs::create_directories(out);
  write(out / "summary.json", "old");
  ResultsDir r(out);
  EXPECT_NE(r.path(), out);
  EXPECT_EQ(r.path().parent_path(), out.parent_path());
  EXPECT_EQ(r.final_path(), out);
  write(r.path() / "trajectory.csv", "new");
  EXPECT_TRUE(fs::exists(out / "summary.json"));
  EXPECT_FALSE(fs::exists(out / "trajectory.csv"));
  r.commit();
  EXPECT_FALSE(fs::exists(out / "summary.json"));
  EXPECT_TRUE(fs::exists(out / "trajectory.csv"));
  EXPECT_FALSE(fs::exists(r.path()));
}

// A first run: `out` is a link to the temporary directory while it runs (its files can
// be watched), a directory after commit(). A run killed -9 before its commit leaves the
// link and its temporary directory; the next run into `out` removes both.
TEST(ResultsDir, AFirstRunIsWatchableAndAKilledOneIsCleanedUpNextTime) {
  const fs::path parent = temp_dir("first");
  const fs::path out = parent / "out";
  {
    ResultsDir r(out);
    ASSERT_TRUE(fs::is_symlink(out));
    write(r.path() / "robot_1.csv", "rows");
    EXPECT_TRUE(fs::exists(out / "robot_1.csv"));
    r.commit();
  }
  EXPECT_FALSE(fs::is_symlink(out));
  EXPECT_TRUE(fs::is_directory(out));
  fs::remove_all(out);
  fs::create_directories(out);  // an empty directory the caller made: watchable the same way
  {
    ResultsDir r(out);
    EXPECT_TRUE(fs::is_symlink(out));
  }
  EXPECT_FALSE(fs::exists(out));  // not committed: nothing left, not even the link
  // What kill -9 leaves: pid 2^22 + 1 is above Linux's pid_max limit, so never running.
  const fs::path stale = parent / ".out.partial-4194305";
  fs::create_directories(stale);
  write(stale / "scenario.yaml", "partial");
  fs::create_directory_symlink(stale.filename(), out);
  {
    ResultsDir r(out);
    EXPECT_FALSE(fs::exists(stale));
    write(r.path() / "summary.json", "new");
    r.commit();
  }
  EXPECT_TRUE(fs::is_directory(out) && !fs::is_symlink(out));
  EXPECT_FALSE(fs::exists(out / "scenario.yaml"));
  for (const auto& e : fs::directory_iterator(parent)) EXPECT_EQ(e.path(), out);  // nothing left beside
  // Any suffix: 20 digits (beyond every pid: stale, removed; std::stol threw here once),
  // 0 (no process), and names that are no pid at all (not ours: left alone).
  for (const char* suffix : {"12345678901234567890", "0", "99999999999999999999999999999999"}) {
    const fs::path huge = parent / (std::string(".out.partial-") + suffix);
    fs::create_directories(huge);
    {
      ResultsDir r(out);
      EXPECT_FALSE(fs::exists(huge)) << suffix;
      write(r.path() / "summary.json", "again");
      r.commit();
    }
  }
  for (const char* suffix : {"x", "-1", "12a", ""}) {
    const fs::path odd = parent / (std::string(".out.partial-") + suffix);
    fs::create_directories(odd);
    {
      ResultsDir r(out);
      write(r.path() / "summary.json", "odd");
      r.commit();
    }
    EXPECT_TRUE(fs::exists(odd)) << "removed a directory that names no process: " << odd;
    fs::remove_all(odd);
  }
  // A link the user made is never replaced.
  fs::create_directories(parent / "elsewhere");
  fs::create_directory_symlink("elsewhere", parent / "link");
  EXPECT_THROW(ResultsDir{parent / "link"}, std::invalid_argument);
}

TEST(ResultsDir, RefusesADirectoryThatIsNotAResultsDirectory) {
  const fs::path dir = temp_dir("foreign");
  write(dir / "precious.txt", "keep");
  EXPECT_THROW(ResultsDir{dir}, std::invalid_argument);
  EXPECT_TRUE(fs::exists(dir / "precious.txt"));
  write(dir / "file", "x");
  EXPECT_THROW(ResultsDir{dir / "file"}, std::invalid_argument);
}

TEST(OutputSize, RefusedAboveTheLimitUnlessForced) {
  // 1e9 recorded steps x 3 robots x 200 B = 600 GB > 4 GB.
  EXPECT_THROW(check_output_size(1e9, 2, false), std::invalid_argument);
  EXPECT_NO_THROW(check_output_size(1e9, 2, true));
  // 8000 steps x 51 robots x 200 B = 81.6 MB: fine.
  EXPECT_NO_THROW(check_output_size(8000, 50, false));
  // 4e9 / (200 B x 3) = 6.67e6 steps is the edge.
  EXPECT_NO_THROW(check_output_size(6.6e6, 2, false));
  EXPECT_THROW(check_output_size(6.7e6, 2, false), std::invalid_argument);
}

TEST(Events, ClassifiedByKindAndTotalled) {
  EXPECT_EQ(classify_event("foreign_commands"), EventClass::kAttack);
  EXPECT_EQ(classify_event("foreign_writer_samples"), EventClass::kAttack);
  EXPECT_EQ(classify_event("implausible_samples"), EventClass::kAttack);
  EXPECT_EQ(classify_event("ticks_rejected"), EventClass::kAttack);
  EXPECT_EQ(classify_event("rejected_stop_ticks"), EventClass::kAttack);
  EXPECT_EQ(classify_event("watchdog_stops"), EventClass::kFault);
  EXPECT_EQ(classify_event("clamped_commands"), EventClass::kFault);
  EXPECT_EQ(classify_event("hold_periods"), EventClass::kFault);
  EventCounts agent;
  add_numeric_counters(nlohmann::json{{"foreign_writer_samples", 2}, {"plant_silent", 1}, {"note", "x"}}, agent);
  add_numeric_counters(nlohmann::json{{"plant_silent", 4}}, agent);
  const auto e = events_json({{"plant", {{"watchdog_stops", 3}, {"ticks_rejected", 5}}}, {"agent_1", agent}});
  // attack: 5 rejected ticks + 2 foreign samples = 7; fault: 3 stops + 1 + 4 silent = 8.
  EXPECT_EQ(e["totals"]["attack"].get<long>(), 7);
  EXPECT_EQ(e["totals"]["fault"].get<long>(), 8);
  EXPECT_EQ(e["processes"]["agent_1"]["plant_silent"].get<long>(), 5);
  EXPECT_FALSE(e["processes"]["agent_1"].contains("note"));
  EXPECT_TRUE(e["unknown_kinds"].empty());
  EXPECT_EQ(attack_events(e), 7);
  EXPECT_EQ(attack_events(nullptr), 0);
}

// The class of a kind is the table's (kEventKinds), not a word in its name: each kind
// alone gives exactly its class's total; names are unique and find their kind.
TEST(Events, TheTableDecidesEveryKind) {
  int attacks = 0;
  for (const EventKindInfo& k : kEventKinds) {
    EXPECT_EQ(find_event(k.name), k.kind) << k.name;
    EXPECT_EQ(event_name(k.kind), k.name);
    const auto e = events_json({{"p", {{std::string(k.name), 3}}}});
    const bool attack = k.cls == EventClass::kAttack;
    EXPECT_EQ(e["totals"]["attack"].get<long>(), attack ? 3 : 0) << k.name;
    EXPECT_EQ(e["totals"]["fault"].get<long>(), attack ? 0 : 3) << k.name;
    attacks += attack ? 1 : 0;
  }
  // By hand: the commands' implausible, foreign, foreign_partition and
  // implausible_command_rate, ticks_rejected, the two foreign announcements, the four
  // foreign_* and the implausible samples, rejected_stop_ticks, the foreign and
  // implausible poses = 15 attack kinds of 35.
  EXPECT_EQ(attacks, 15);
  EXPECT_EQ(kEventKinds.size(), 35u);
  EXPECT_EQ(event_class(EventKind::kAgentRestarts), EventClass::kFault);
  EXPECT_EQ(event_class(EventKind::kNonfiniteCommands), EventClass::kFault);
  EXPECT_EQ(event_class(EventKind::kForeignPartitionSamples), EventClass::kAttack);
  EXPECT_EQ(event_class(EventKind::kWriterLosses), EventClass::kFault);
}

// A counter renamed by hand in one producer (not in the table) cannot turn an attack
// into a fault: it is counted as an attack and named in unknown_kinds.
TEST(Events, AnUnknownCounterFailsClosed) {
  EXPECT_FALSE(find_event("commands_from_strangers"));
  EXPECT_EQ(classify_event("commands_from_strangers"), EventClass::kAttack);
  // No word decides: a made-up name with "fault"-looking words is still no fault.
  EXPECT_EQ(classify_event("clamped_commands_v2"), EventClass::kAttack);
  const auto e = events_json({{"plant", {{"commands_from_strangers", 2}, {"watchdog_stops", 1}}}});
  EXPECT_EQ(e["totals"]["attack"].get<long>(), 2);
  EXPECT_EQ(e["totals"]["fault"].get<long>(), 1);
  EXPECT_EQ(e["unknown_kinds"], nlohmann::json::array({"commands_from_strangers"}));
}

core::Metrics finite_metrics() {
  core::Metrics m;
  m.formation_time_s = 3.0;
  m.max_error = {0.0, 0.0, 0.0};
  m.final_error = {0.0, 0.0, 0.0};
  m.converged = true;
  return m;
}

TEST(Summary, ANonFiniteRunReportsNullNeverZero) {
  RunInfo info;
  info.nonfinite_steps = 8000;
  const auto j = summary_json(core::Scenario{}, finite_metrics(), info);
  for (const char* k : {"formation_time_s", "leader_iae", "max_error", "final_error", "V_final"}) {
    EXPECT_TRUE(j[k].is_null()) << k;
  }
  EXPECT_FALSE(j["finite"].get<bool>());
  EXPECT_FALSE(j["converged"].get<bool>());
}

TEST(Summary, AttackEventsMeanNotConverged) {
  RunInfo info;
  info.events = events_json({{"plant", {{"foreign_commands", 1}}}});
  const auto j = summary_json(core::Scenario{}, finite_metrics(), info);
  EXPECT_FALSE(j["converged"].get<bool>());
  EXPECT_EQ(j["events"]["totals"]["attack"].get<long>(), 1);
  info.events = events_json({{"plant", {{"watchdog_stops", 1}}}});
  EXPECT_TRUE(summary_json(core::Scenario{}, finite_metrics(), info)["converged"].get<bool>());
}

TEST(Summary, StepsAreControlStepsCompleted) {
  RunInfo info;
  info.steps_completed = 150;
  info.control_period_s = 0.02;
  const auto j = summary_json(core::Scenario{}, finite_metrics(), info);
  EXPECT_EQ(j["steps"].get<long>(), 150);
  EXPECT_DOUBLE_EQ(j["simulated_time_s"].get<double>(), 3.0);  // 150 x 20 ms
}

}  // namespace
}  // namespace cefc::io
