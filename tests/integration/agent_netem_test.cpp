// The sample-level network in each agent's receive path is the simulator's: cefc-plant
// and cefc-agent as real processes over DDS on loopback (domains 91-96, each test its
// own; generated loopback config; own temp dir), lockstep, with a scenario `network`
// section and seed:
//   - the paper scenario and a chain of n = 5 under "delay 30ms 10ms loss 10%", a bursty
//     Gilbert-Elliott override on 2->1 and a 1 s blackout of every link: every row
//     equals the in-process Simulator's with NetemSampleNetwork bit for bit, and so do
//     every link's counters and the hold / tail step counts;
//   - another seed: still equal to the simulator with that seed, and different from the
//     first seed's trajectory (so the comparison can fail);
//   - in process: calling the links in another order than the simulator's (as separate
//     agents do) changes nothing, since each link has its own stream;
//   - realtime: the model in wall time (a dead link 0->1 makes robot 1 hold throughout;
//     a 100 ms delay shows in the sample age).
// Only the pids a test spawned are ever signalled.
#include <gtest/gtest.h>
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <bit>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "io/scenario_io.hpp"
#include "io/trajectory_csv.hpp"
#include "sim/netem_network.hpp"
#include "sim/simulator.hpp"

extern char** environ;

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using nlohmann::json;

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

// A plant and n agents on `scenario`; SIGKILLs whatever it started that is still alive
// when it goes out of scope (only its own pids), so no process outlives a failing test.
class ProcessRun {
 public:
  ProcessRun(const std::string& name, const fs::path& scenario, int n, int domain,
             const std::vector<std::string>& sets, const std::string& mode = "lockstep")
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
    pids_.push_back(spawn(plant, dir_ / "logs" / "plant.log"));
    for (int i = 1; i <= n; ++i) {
      std::vector<std::string> agent{CEFC_AGENT_EXE, "--id", std::to_string(i)};
      agent.insert(agent.end(), common.begin(), common.end());
      pids_.push_back(spawn(agent, dir_ / "logs" / ("agent_" + std::to_string(i) + ".log")));
    }
    status_.assign(pids_.size(), -1);
  }
  ProcessRun(const ProcessRun&) = delete;
  ProcessRun& operator=(const ProcessRun&) = delete;
  ~ProcessRun() {
    for (std::size_t c = 0; c < pids_.size(); ++c) {
      if (pids_[c] > 0 && status_[c] == -1) {
        kill(pids_[c], SIGKILL);
        waitpid(pids_[c], nullptr, 0);
      }
    }
    if (!::testing::Test::HasFailure()) fs::remove_all(dir_);
  }
  /// Reaps every child within timeout; true if all exited with 0.
  bool wait_all_ok(std::chrono::milliseconds timeout) {
    const auto end = Clock::now() + timeout;
    for (;;) {
      bool all = true;
      for (std::size_t c = 0; c < pids_.size(); ++c) {
        if (pids_[c] <= 0 || status_[c] != -1) continue;
        int st = 0;
        if (waitpid(pids_[c], &st, WNOHANG) == pids_[c]) {
          status_[c] = WIFEXITED(st) ? WEXITSTATUS(st) : -2;
        } else {
          all = false;
        }
      }
      if (all) break;
      if (Clock::now() > end) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    for (std::size_t c = 0; c < pids_.size(); ++c) {
      if (pids_[c] <= 0 || status_[c] != 0) return false;
    }
    return true;
  }
  const fs::path& dir() const { return dir_; }
  json agent_json(int i) const {
    return json::parse(std::ifstream(dir_ / ("agent_" + std::to_string(i) + ".json")));
  }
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
  std::vector<pid_t> pids_;
  std::vector<int> status_;  // exit code once reaped; -1 running, -2 killed by a signal
};

using RowKey = std::pair<std::int64_t, int>;  // (step, robot)
using Rows = std::map<RowKey, cefc::io::TrajectoryRow>;

class RowSink : public cefc::sim::StepSink {
 public:
  explicit RowSink(double dt) : dt_(dt) {}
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
      rows[{std::llround(s.t / dt_), i}] = r;
    }
  }
  Rows rows;

 private:
  double dt_;
};

// The in-process reference: Simulator with the scenario's NetemSampleNetwork.
struct SimRun {
  Rows rows;
  cefc::sim::RunResult result;
  std::map<std::string, cefc::netem::LinkCounters> counters;
};

SimRun simulate(const cefc::core::Scenario& sc) {
  SimRun out;
  RowSink sink(sc.dt);
  auto net = cefc::sim::make_sample_network(sc);
  EXPECT_NE(net, nullptr);
  out.result = cefc::sim::Simulator(sc).run(&sink, net.get());
  out.rows = std::move(sink.rows);
  if (net) out.counters = net->counters();
  return out;
}

// robot_0.csv .. robot_n.csv merged by (step, robot), as `cefc run` does.
Rows read_rows(const fs::path& dir, int n, double dt) {
  Rows rows;
  for (int i = 0; i <= n; ++i) {
    for (const auto& r :
         cefc::io::read_trajectory_csv(dir / ("robot_" + std::to_string(i) + ".csv"))) {
      rows[{std::llround(r.t / dt), r.robot}] = r;
    }
  }
  return rows;
}

std::uint64_t bits(double x) { return std::bit_cast<std::uint64_t>(x); }

std::vector<double> columns(const cefc::io::TrajectoryRow& r) {
  return {r.t, r.pose.x, r.pose.y, r.pose.theta, r.v.x(), r.v.y(),
          r.e.x(), r.e.y(), r.E.x(), r.E.y(), r.q};
}

// Rows (step, robot) whose 11 columns differ in any bit; the first one described.
std::int64_t count_differing(const Rows& a, const Rows& b, std::string* first) {
  std::int64_t n = 0;
  for (const auto& [key, ra] : a) {
    const auto it = b.find(key);
    if (it == b.end()) {
      if (n++ == 0 && first) *first = "row missing";
      continue;
    }
    const auto ca = columns(ra), cb = columns(it->second);
    for (std::size_t c = 0; c < ca.size(); ++c) {
      if (bits(ca[c]) != bits(cb[c])) {
        if (n == 0 && first) {
          std::ostringstream os;
          os.precision(17);
          os << "step " << key.first << " robot " << key.second << " column " << c << ": "
             << ca[c] << " vs " << cb[c];
          *first = os.str();
        }
        ++n;
        break;
      }
    }
  }
  return n;
}

constexpr const char* kNetwork =
    "seed: 7\n"
    "network:\n"
    "  default: \"delay 30ms 10ms loss 10%\"\n"
    "  links: {\"2->1\": \"loss gemodel 5% 30%\"}\n"
    "  windows: [{from: 2, to: 3, links: all, spec: \"loss 100%\"}]\n";

const fs::path kPaper = fs::path(CEFC_SOURCE_DIR) / "scenarios" / "paper.yaml";

fs::path write_scenario(const std::string& name, const std::string& text) {
  const fs::path p =
      fs::temp_directory_path() / ("cefc_" + name + "_" + std::to_string(getpid()) + ".yaml");
  std::ofstream(p) << text;
  return p;
}

std::string paper_with_network() {
  std::ifstream f(kPaper);
  return std::string(std::istreambuf_iterator<char>(f), {}) + "\n" + kNetwork;
}

// Runs the scenario as processes in lockstep and checks rows, counters and fallback
// counts against the simulator; returns the process rows.
Rows expect_lockstep_equals_sim(const std::string& name, const fs::path& scenario, int domain,
                                const std::vector<std::string>& sets) {
  const auto sc = cefc::io::load_scenario(scenario.string(), sets);
  const int n = sc.n();
  const SimRun ref = simulate(sc);
  EXPECT_EQ(ref.rows.size(), static_cast<std::size_t>((n + 1) * sc.steps()));

  ProcessRun run(name, scenario, n, domain, sets);
  const bool ok = run.wait_all_ok(std::chrono::seconds(90));
  EXPECT_TRUE(ok) << run.logs();
  if (!ok) return {};
  const Rows rows = read_rows(run.dir(), n, sc.dt);
  EXPECT_EQ(rows.size(), ref.rows.size());
  std::string first;
  EXPECT_EQ(count_differing(ref.rows, rows, &first), 0) << "first difference: " << first;

  // The model's counters per link into each follower, and the fallback decisions.
  std::int64_t hold = 0, tail = 0, dropped = 0;
  std::size_t links = 0;
  for (int i = 1; i <= n; ++i) {
    const json j = run.agent_json(i);
    EXPECT_EQ(j["steps"], sc.steps()) << "agent " << i;
    hold += j["hold_periods"].get<std::int64_t>();
    tail += j["tail_periods"].get<std::int64_t>();
    const json& net = j["network"];
    EXPECT_EQ(net.size(), i < n ? 2u : 1u) << "agent " << i << ": " << net.dump();
    for (const auto& [key, c] : net.items()) {
      ++links;
      const auto it = ref.counters.find(key);
      if (it == ref.counters.end()) {
        ADD_FAILURE() << "agent " << i << " reports link " << key << ", not a simulator link";
        continue;
      }
      EXPECT_EQ(key.substr(key.find("->") + 2), std::to_string(i)) << "a link into robot " << i;
      EXPECT_EQ(c["sent"], it->second.sent) << key;
      EXPECT_EQ(c["sent"], sc.steps()) << key;
      EXPECT_EQ(c["delivered"], it->second.delivered) << key;
      EXPECT_EQ(c["dropped"], it->second.dropped) << key;
      EXPECT_EQ(c["duplicated"], it->second.duplicated) << key;
      EXPECT_EQ(c["reordered"], it->second.reordered) << key;
      EXPECT_EQ(c["delayed"], it->second.delayed) << key;
      dropped += c["dropped"].get<std::int64_t>();
    }
  }
  EXPECT_EQ(links, ref.counters.size());
  EXPECT_EQ(hold, ref.result.hold_steps);
  EXPECT_EQ(tail, ref.result.tail_steps);
  // The 1 s blackout alone drops 100 samples per link and silences every neighbour.
  EXPECT_GE(dropped, static_cast<std::int64_t>(100 * links));
  EXPECT_GT(hold, 0);
  std::cout << name << ": n = " << n << ", " << rows.size() << " rows bit-identical, " << links
            << " links, " << dropped << " samples dropped, " << hold << " hold and " << tail
            << " tail robot-steps\n";
  return rows;
}

// The agents call their links in no particular order relative to each other (each is
// its own process); only the per-link sequence (one call per step, k increasing) is
// what the simulator fixes. Each link's stream is seeded by (seed, from, to), so
// calling the links in the reverse of the simulator's order gives the same samples.
TEST(AgentNetemOrder, OrderBetweenLinksDoesNotChangeWhatEachLinkDelivers) {
  const auto sc = cefc::io::load_scenario_string(
      std::string("chain: {n: 4}\ntime: {dt: 0.01, duration: 4}\n") + kNetwork);
  const int n = sc.n();
  cefc::sim::NetemSampleNetwork in_order(sc);  // the simulator's order
  cefc::netem::Network net(cefc::sim::network_config(sc), n);
  std::vector<std::unique_ptr<cefc::sim::LinkReceiver>> reversed;
  for (int i = n; i >= 1; --i) {
    if (i < n) reversed.push_back(std::make_unique<cefc::sim::LinkReceiver>(net, i + 1, i, sc.dt));
    reversed.push_back(std::make_unique<cefc::sim::LinkReceiver>(net, i - 1, i, sc.dt));
  }
  std::int64_t differing = 0, held_changes = 0;
  for (std::int64_t k = 0; k < sc.steps(); ++k) {
    std::map<std::pair<int, int>, cefc::core::HeldSample> a;
    for (int i = 1; i <= n; ++i) {  // Simulator::step_networked's order
      for (int from : {i - 1, i + 1}) {
        if (from > n) continue;
        const cefc::core::HeldSample pub{{0.5 * from, static_cast<double>(k)}, {1.0, -1.0}, k, k};
        a[{from, i}] = in_order.deliver(from, i, k, pub);
      }
    }
    for (auto& r : reversed) {
      const int from = r->from();
      const cefc::core::HeldSample pub{{0.5 * from, static_cast<double>(k)}, {1.0, -1.0}, k, k};
      const cefc::core::HeldSample& b = r->on_step(k, pub);
      const cefc::core::HeldSample& ref = a[{from, r->to()}];
      if (b.tick != ref.tick || b.received != ref.received || bits(b.p.y()) != bits(ref.p.y())) {
        ++differing;
      }
      if (b.tick != k) ++held_changes;
    }
  }
  EXPECT_EQ(differing, 0);
  EXPECT_GT(held_changes, 100);  // the network did hold samples back
  const auto c = in_order.counters();
  for (const auto& r : reversed) {
    const auto& cr = r->counters();
    const auto& ci = c.at(cefc::netem::link_key(r->from(), r->to()));
    EXPECT_EQ(cr.dropped, ci.dropped);
    EXPECT_EQ(cr.delivered, ci.delivered);
  }
}

TEST(AgentNetemLockstep, PaperScenarioEqualsSimulatorBitForBit) {
  const fs::path sc = write_scenario("agent_netem_paper", paper_with_network());
  expect_lockstep_equals_sim("agent_netem_paper", sc, 91, {"time.duration=6"});
  fs::remove(sc);
}

TEST(AgentNetemLockstep, ChainOfFiveEqualsSimulatorBitForBit) {
  const fs::path sc = write_scenario(
      "agent_netem_chain5",
      std::string("chain: {n: 5}\ntime: {dt: 0.01, duration: 6}\n") + kNetwork);
  expect_lockstep_equals_sim("agent_netem_chain5", sc, 92, {});
  fs::remove(sc);
}

TEST(AgentNetemLockstep, AnotherSeedEqualsItsSimulatorAndDiffersFromTheFirst) {
  const fs::path path = write_scenario("agent_netem_seed", paper_with_network());
  const std::vector<std::string> sets{"time.duration=6", "seed=8"};
  const Rows rows = expect_lockstep_equals_sim("agent_netem_seed", path, 93, sets);
  ASSERT_FALSE(rows.empty());
  const auto sc7 = cefc::io::load_scenario(path.string(), {"time.duration=6"});
  ASSERT_EQ(sc7.seed, 7u);
  const SimRun ref7 = simulate(sc7);
  // Other drops and delays: the followers' rows move apart (robot 0's never do).
  const std::int64_t differing = count_differing(ref7.rows, rows, nullptr);
  EXPECT_GT(differing, 100) << "seed 8 gave the trajectory of seed 7";
  std::cout << "seed 8 vs seed 7: " << differing << " of " << rows.size() << " rows differ\n";
  fs::remove(path);
}

TEST(AgentNetemRealtime, ModelAppliesInWallTime) {
  // Link 0 -> 1 dead: robot 1 never hears its predecessor and holds every period;
  // every other link only delays by 100 ms, which robot 2 sees as the age of 1's samples.
  const fs::path path = write_scenario(
      "agent_netem_rt",
      "time: {dt: 0.01, duration: 2}\nrecord: {every: 1}\nseed: 3\n"
      "network: {default: \"delay 100ms\", links: {\"0->1\": \"loss 100%\"}}\n");
  ProcessRun run("agent_netem_rt", path, 2, 94, {}, "realtime");
  ASSERT_TRUE(run.wait_all_ok(std::chrono::seconds(60))) << run.logs();
  const json a1 = run.agent_json(1);
  const json a2 = run.agent_json(2);
  const json& l01 = a1["network"]["0->1"];
  EXPECT_GT(l01["sent"].get<std::int64_t>(), 50) << a1.dump();
  EXPECT_EQ(l01["dropped"], l01["sent"]);
  EXPECT_EQ(l01["delivered"], 0);
  EXPECT_EQ(a1["hold_periods"], a1["rows"]) << a1.dump();  // every period with a pose
  const json& l12 = a2["network"]["1->2"];
  EXPECT_GT(l12["sent"].get<std::int64_t>(), 50) << a2.dump();
  EXPECT_EQ(l12["dropped"], 0);
  EXPECT_EQ(l12["delivered"], l12["sent"]);
  EXPECT_EQ(l12["delayed"], l12["sent"]);
  EXPECT_EQ(a1["network"]["2->1"]["dropped"], 0);
  // Age of the held sample of robot 1 at period start: at least the model's 100 ms.
  for (const auto& nb : a2["neighbours"]) {
    if (nb["robot"] == 1) {
      EXPECT_GE(nb["max_age_ms"].get<double>(), 100.0) << a2.dump();
    }
  }
  fs::remove(path);
}

}  // namespace
