// A stalled agent is not a silent plant, with real processes: in a realtime `cefc run`
// agent 1 is frozen (SIGSTOP ... SIGCONT) for 0.5, 1.2 and 2 s, twice over, while its
// robot moves; two such runs. Every run exits 0, agent 1 never reports the plant silent
// (the rule counts only the agent's own running time: agent/realtime_loop.hpp), counts
// each stall as late periods, and its robot is in formation at the end. Before the rule
// a 2 s freeze ended about one run in four with "the plant has been silent for 2008 ms".
// Domains 64-65.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "io/trajectory_csv.hpp"
#include "run_test_support.hpp"
#include "safety_support.hpp"

namespace cefc::it {
namespace {

using std::chrono::milliseconds;

TEST(Fault, RepeatedStallsOfAnAgentDoNotEndTheRun) {
  for (int round = 0; round < 2; ++round) {
    TempDir dir("stall_" + std::to_string(round));
    const fs::path out = dir.path() / "run";
    runtime::ProcessSupervisor sup;
    const std::vector<milliseconds> freezes{milliseconds(500), milliseconds(1200), milliseconds(2000),
                                            milliseconds(500), milliseconds(1200), milliseconds(2000)};
    const size_t run = run_freezing_agent1(sup, dir.path(), 64 + round, 24.0, freezes, milliseconds(1000));
    ASSERT_TRUE(sup.wait(run, milliseconds(90000))) << "cefc run did not finish";
    ASSERT_TRUE(sup.child(run).exit.has_value());
    EXPECT_EQ(sup.child(run).exit->code, 0) << "round " << round << ": " << sup.child(run).exit->describe()
                                            << "\n" << file_text(out / "logs" / "agent_1.log");
    const auto a1 = agent_json(out, 1);
    EXPECT_EQ(a1["exit_code"].get<int>(), 0) << a1.dump(2);
    EXPECT_EQ(a1["events"]["plant_silent"].get<int>(), 0) << a1.dump(2);
    // Each freeze is a late wake-up of at least its length (less the period it was in).
    int long_lates = 0;
    for (const auto& e : a1["late_events"]) long_lates += e["late_us"].get<std::int64_t>() >= 400000 ? 1 : 0;
    EXPECT_GE(long_lates, 6) << a1["late_events"].dump();
    const auto rows = io::read_trajectory_csv(out / "robot_1.csv");
    ASSERT_FALSE(rows.empty());
    EXPECT_LT(rows.back().e.norm(), 0.05) << "round " << round << ": robot 1 not in formation at the end";
    std::printf("round %d: 6 freezes of agent 1 (0.5, 1.2, 2 s, twice): exit 0, %d late wake-ups >= 0.4 s, "
                "missed_periods %lld, final |e_1| %.4f m\n",
                round, long_lates, static_cast<long long>(a1["missed_periods"].get<std::int64_t>()),
                rows.back().e.norm());
    expect_nothing_left(out, sup);
  }
}

}  // namespace
}  // namespace cefc::it
