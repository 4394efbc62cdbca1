// cefc-plant and cefc-agent as real processes over DDS on loopback (each test its own
// domain id in 95-97 (ids 102-214 collide with Linux's ephemeral ports), generated loopback config, its own temp dir):
//   - lockstep smoke on the paper scenario (5 s): exit codes 0, one row per step per
//     robot, and the merged rows equal the in-process Simulator's bit for bit;
//   - each agent's state reader is matched to exactly its neighbours' writers (n = 3);
//   - SIGTERM stops every process promptly (< 1 s) with exit 0 and rows on disk.
// Only the pids a test spawned are ever signalled.
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "io/scenario_io.hpp"
#include "io/trajectory_csv.hpp"
#include "sim/simulator.hpp"

extern char** environ;

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

struct Child {
  pid_t pid = -1;
  int status = -1;  // exit code once reaped; -1 running, -2 killed by a signal
};

pid_t spawn(const std::vector<std::string>& args, const fs::path& log) {
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 2, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  return rc == 0 ? pid : -1;
}

// Starts a plant and n agents; kills (SIGKILL) whatever it started that is still
// alive when it goes out of scope, so no process outlives a failing test.
class ProcessRun {
 public:
  ProcessRun(const std::string& name, const fs::path& scenario, int n, int domain,
      std::vector<std::string> sets, const std::string& mode = "lockstep")
      : dir_(fs::temp_directory_path() / ("cefc_" + name + "_" + std::to_string(getpid()))) {
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "logs");
    std::vector<std::string> common{"--scenario", scenario.string(), "--out", dir_.string(),
                                    "--domain", std::to_string(domain), "--ready-dir",
                                    (dir_ / "ready").string(), "--mode", mode};
    for (const auto& s : sets) {
      common.push_back("--set");
      common.push_back(s);
    }
    std::vector<std::string> plant{CEFC_PLANT_EXE};
    plant.insert(plant.end(), common.begin(), common.end());
    plant.insert(plant.end(), {"--start-timeout-ms", "20000"});
    children_.push_back({spawn(plant, dir_ / "logs" / "plant.log")});
    for (int i = 1; i <= n; ++i) {
      std::vector<std::string> agent{CEFC_AGENT_EXE, "--id", std::to_string(i)};
      agent.insert(agent.end(), common.begin(), common.end());
      children_.push_back(
          {spawn(agent, dir_ / "logs" / ("agent_" + std::to_string(i) + ".log"))});
    }
  }
  ~ProcessRun() {
    for (auto& c : children_) {
      if (c.pid > 0 && c.status == -1) {
        kill(c.pid, SIGKILL);
        waitpid(c.pid, nullptr, 0);
      }
    }
    if (!::testing::Test::HasFailure()) fs::remove_all(dir_);
  }
  /// Reaps every child within timeout; true if all exited.
  bool wait_all(std::chrono::milliseconds timeout) {
    const auto end = Clock::now() + timeout;
    for (;;) {
      bool all = true;
      for (auto& c : children_) {
        if (c.pid <= 0 || c.status != -1) continue;
        int st = 0;
        if (waitpid(c.pid, &st, WNOHANG) == c.pid) {
          c.status = WIFEXITED(st) ? WEXITSTATUS(st) : -2;
        } else {
          all = false;
        }
      }
      if (all) return true;
      if (Clock::now() > end) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }
  void signal_all(int sig) {
    for (auto& c : children_) {
      if (c.pid > 0 && c.status == -1) kill(c.pid, sig);
    }
  }
  bool exists(const std::string& rel) const { return fs::exists(dir_ / rel); }
  const std::vector<Child>& children() const { return children_; }
  const fs::path& dir() const { return dir_; }
  std::string logs() const {
    std::string s;
    for (const auto& e : fs::directory_iterator(dir_ / "logs")) {
      std::ifstream f(e.path());
      s += "--- " + e.path().filename().string() + "\n" +
           std::string(std::istreambuf_iterator<char>(f), {});
    }
    return s;
  }

 private:
  fs::path dir_;
  std::vector<Child> children_;
};

// Collects the simulator's rows, keyed by (step, robot).
class RowSink : public cefc::sim::StepSink {
 public:
  void on_step(const cefc::sim::StepView& s) override {
    for (int i = 0; i <= s.n; ++i) {
      cefc::io::TrajectoryRow r;
      r.t = s.t;
      r.robot = i;
      r.pose = s.poses[i];
      r.v = s.v_applied[i];
      r.e = s.law[i].e;
      r.E = s.law[i].E;
      r.q = s.law[i].q;
      rows.push_back(r);
    }
  }
  std::vector<cefc::io::TrajectoryRow> rows;
};

std::uint64_t bits(double x) { return std::bit_cast<std::uint64_t>(x); }

void expect_same_bits(const cefc::io::TrajectoryRow& a, const cefc::io::TrajectoryRow& b) {
  const double da[] = {a.t, a.pose.x, a.pose.y, a.pose.theta, a.v.x(), a.v.y(),
                       a.e.x(), a.e.y(), a.E.x(), a.E.y(), a.q};
  const double db[] = {b.t, b.pose.x, b.pose.y, b.pose.theta, b.v.x(), b.v.y(),
                       b.e.x(), b.e.y(), b.E.x(), b.E.y(), b.q};
  for (int c = 0; c < 11; ++c) {
    ASSERT_EQ(bits(da[c]), bits(db[c]))
        << "robot " << a.robot << " t " << a.t << " column " << c << ": " << da[c] << " vs "
        << db[c];
  }
}

const fs::path kPaper = fs::path(CEFC_SOURCE_DIR) / "scenarios" / "paper.yaml";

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
  std::map<std::pair<std::int64_t, int>, cefc::io::TrajectoryRow> merged;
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
  const fs::path sc = fs::temp_directory_path() / ("cefc_agent_chain3_" + std::to_string(getpid()) + ".yaml");
  std::ofstream(sc) << "chain: {n: 3}\ntime: {dt: 0.01, duration: 0.5}\n";
  ProcessRun run("agent_match", sc, 3, 96, {});
  ASSERT_TRUE(run.wait_all(std::chrono::seconds(60))) << run.logs();
  for (const auto& c : run.children()) ASSERT_EQ(c.status, 0) << run.logs();
  const std::map<int, std::vector<int>> expected{{1, {0, 2}}, {2, {1, 3}}, {3, {2}}};
  for (const auto& [i, ids] : expected) {
    const auto j = nlohmann::json::parse(
        std::ifstream(run.dir() / ("agent_" + std::to_string(i) + ".json")));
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
