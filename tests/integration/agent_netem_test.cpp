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
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "io/scenario_io.hpp"
#include "io/trajectory_csv.hpp"
#include "process_run.hpp"
#include "sim/netem_network.hpp"
#include "sim/simulator.hpp"

namespace cefc::it {
namespace {

using nlohmann::json;

// The in-process reference: Simulator with the scenario's NetemSampleNetwork.
struct SimRun {
  Rows rows;
  cefc::sim::RunResult result;
  std::map<std::string, cefc::netem::LinkCounters> counters;
};

SimRun simulate(const cefc::core::Scenario& sc) {
  SimRun out;
  RowSink sink;
  auto net = cefc::sim::make_sample_network(sc);
  EXPECT_NE(net, nullptr);
  out.result = cefc::sim::Simulator(sc).run(&sink, net.get());
  out.rows = by_step(sink.rows, sc.dt);
  if (net) out.counters = net->counters();
  return out;
}

constexpr const char* kNetwork =
    "seed: 7\n"
    "network:\n"
    "  default: \"delay 30ms 10ms loss 10%\"\n"
    "  links: {\"2->1\": \"loss gemodel 5% 30%\"}\n"
    "  windows: [{from: 2, to: 3, links: all, spec: \"loss 100%\"}]\n";

const fs::path kPaper = kScenarios / "paper.yaml";

std::string paper_with_network() {
  return file_text(kPaper) + "\n" + kNetwork;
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
  cefc::netem::Network net(cefc::netem::network_config(sc), n);
  std::vector<std::unique_ptr<cefc::netem::LinkReceiver>> reversed;
  for (int i = n; i >= 1; --i) {
    if (i < n) reversed.push_back(std::make_unique<cefc::netem::LinkReceiver>(net, i + 1, i, sc.dt));
    reversed.push_back(std::make_unique<cefc::netem::LinkReceiver>(net, i - 1, i, sc.dt));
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
  const fs::path sc = write_temp_scenario("agent_netem_paper", paper_with_network());
  expect_lockstep_equals_sim("agent_netem_paper", sc, 91, {"time.duration=6"});
  fs::remove(sc);
}

TEST(AgentNetemLockstep, ChainOfFiveEqualsSimulatorBitForBit) {
  const fs::path sc = write_temp_scenario(
      "agent_netem_chain5",
      std::string("chain: {n: 5}\ntime: {dt: 0.01, duration: 6}\n") + kNetwork);
  expect_lockstep_equals_sim("agent_netem_chain5", sc, 92, {});
  fs::remove(sc);
}

TEST(AgentNetemLockstep, AnotherSeedEqualsItsSimulatorAndDiffersFromTheFirst) {
  const fs::path path = write_temp_scenario("agent_netem_seed", paper_with_network());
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
  const fs::path path = write_temp_scenario(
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
}  // namespace cefc::it
