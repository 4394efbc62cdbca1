// cefc-plant and cefc-agent as real processes over DDS on loopback (each test its own
// domain id in 95-97 (ids 102-214 collide with Linux's ephemeral ports), generated loopback config, its own temp dir):
//   - lockstep smoke on the paper scenario (5 s): exit codes 0, one row per step per
//     robot, and the merged rows equal the in-process Simulator's bit for bit;
//   - each agent's state reader is matched to exactly its neighbours' writers (n = 3);
//   - SIGTERM stops every process promptly (< 1 s) with exit 0 and rows on disk.
// Only the pids a test spawned are ever signalled.
#include <signal.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "io/scenario_io.hpp"
#include "io/trajectory_csv.hpp"
#include "process_run.hpp"
#include "sim/simulator.hpp"

namespace cefc::it {
namespace {

using Clock = std::chrono::steady_clock;

const fs::path kPaper = kScenarios / "paper.yaml";

TEST(AgentPlantLockstep, PaperScenarioEqualsSimulatorBitForBit) {
  const std::vector<std::string> sets{"time.duration=5"};
  ProcessRun run("agent_smoke", kPaper, 2, 95, sets);
  ASSERT_TRUE(run.wait_all(std::chrono::seconds(60))) << run.logs();
  for (const auto& c : run.children()) ASSERT_EQ(c.status, 0) << run.logs();

  const auto sc = cefc::io::load_scenario(kPaper.string(), sets);
  RowSink sink;
  cefc::sim::Simulator(sc).run(&sink);
  ASSERT_EQ(sink.rows.size(), 3u * 500u);

  // Merge the per-process files by (step, robot), as `cefc run` does.
  Rows merged;
  for (int i = 0; i <= 2; ++i) {
    const auto rows =
        cefc::io::read_trajectory_csv(run.dir() / ("robot_" + std::to_string(i) + ".csv"));
    ASSERT_EQ(rows.size(), 500u) << "robot " << i;
    for (const auto& r : rows) {
      ASSERT_EQ(r.robot, i);
      merged[{std::llround(r.t / sc.dt), r.robot}] = r;
    }
  }
  ASSERT_EQ(merged.size(), sink.rows.size());
  for (const auto& s : sink.rows) {
    const auto it = merged.find({std::llround(s.t / sc.dt), s.robot});
    ASSERT_NE(it, merged.end());
    expect_same_bits(it->second, s);
  }
  const auto plant = nlohmann::json::parse(std::ifstream(run.dir() / "plant.json"));
  EXPECT_EQ(plant["steps"], 500);
  EXPECT_EQ(plant["command_timeouts"], 0);
}

TEST(AgentPlantLockstep, EachStateReaderMatchesExactlyItsNeighbours) {
  const fs::path sc = write_temp_scenario("agent_chain3", "chain: {n: 3}\ntime: {dt: 0.01, duration: 0.5}\n");
  ProcessRun run("agent_match", sc, 3, 96, {});
  ASSERT_TRUE(run.wait_all(std::chrono::seconds(60))) << run.logs();
  for (const auto& c : run.children()) ASSERT_EQ(c.status, 0) << run.logs();
  const std::map<int, std::vector<int>> expected{{1, {0, 2}}, {2, {1, 3}}, {3, {2}}};
  for (const auto& [i, ids] : expected) {
    const auto j = run.agent_json(i);
    auto robots = j["matched_neighbour_writers"]["robots"].get<std::vector<int>>();
    std::sort(robots.begin(), robots.end());
    EXPECT_EQ(robots, ids) << "agent " << i;
    EXPECT_EQ(j["steps"], 50) << "agent " << i;
    for (const auto& nb : j["neighbours"]) {
      EXPECT_EQ(nb["samples_received"], 50);
      EXPECT_EQ(nb["dropped_nonfinite"], 0);
      EXPECT_EQ(nb["dropped_out_of_order"], 0);
    }
  }
  fs::remove(sc);
}

TEST(AgentPlantLockstep, SigtermStopsEveryProcessPromptlyWithRecords) {
  ProcessRun run("agent_sigterm", kPaper, 2, 97, {"time.duration=100000"});
  // Running once the plant has started and some rows are flushed.
  const auto end = Clock::now() + std::chrono::seconds(30);
  while (!run.exists("ready/plant") && Clock::now() < end) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_TRUE(run.exists("ready/plant")) << run.logs();
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  const auto t0 = Clock::now();
  run.signal_all(SIGTERM);
  ASSERT_TRUE(run.wait_all(std::chrono::seconds(1))) << "not stopped within 1 s\n" << run.logs();
  EXPECT_LT(Clock::now() - t0, std::chrono::seconds(1));
  for (const auto& c : run.children()) EXPECT_EQ(c.status, 0) << run.logs();
  for (int i = 0; i <= 2; ++i) {
    const auto rows =
        cefc::io::read_trajectory_csv(run.dir() / ("robot_" + std::to_string(i) + ".csv"));
    EXPECT_GT(rows.size(), 10u) << "robot " << i;
  }
  EXPECT_TRUE(run.exists("agent_1.json"));
  EXPECT_TRUE(run.exists("plant.json"));
}

}  // namespace
}  // namespace cefc::it
