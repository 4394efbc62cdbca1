// `cefc run` with a network section: the sample-level model in the agents' receive paths
// (lockstep) gives `cefc sim`'s trajectory, metrics (both on TRUE errors) and per-link
// counters (summary.json's top-level "network" section). Domain ids 10-19 only (0-9 and
// 20-99 are other tests' and cefc run's automatic ones; 102-214 fall in Linux's ephemeral
// port range).
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <chrono>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "run_test_support.hpp"

namespace cefc::it {
namespace {

using std::chrono::milliseconds;

// --net packet needs root (network namespaces) and a usable /dev/net/tun: the reason to
// skip, empty when the test can run.
std::string packet_skip_reason() {
  if (::geteuid() != 0) return "needs root (network namespaces and TUN devices)";
  if (::access("/dev/net/tun", R_OK | W_OK) != 0) return "no usable /dev/net/tun";
  return {};
}

// No network namespace of router run `run` (cefc<run>_r<i>) is left.
void expect_no_netns_of(const std::string& run) {
  std::error_code ec;
  for (const auto& e : fs::directory_iterator("/run/netns", ec)) {
    EXPECT_NE(e.path().filename().string().rfind("cefc" + run + "_", 0), 0u) << e.path() << " left behind";
  }
}

// Runs `cefc run` on near_chain_yaml(2, 9 s), seed 5, network.default `net_default`, in
// realtime with --net packet (and `extra` arguments) into DIR/run; asserts it exited 0
// and returns its summary.json (null when it failed).
nlohmann::json packet_run(const TempDir& dir, const std::string& net_default, int domain,
                          const std::vector<std::string>& extra) {
  const fs::path sc = write_file(dir.path() / "chain.yaml", near_chain_yaml(2, 9) + "seed: 5\n"
                                 "network: {default: \"" + net_default + "\"}\n");
  const fs::path out = dir.path() / "run";
  runtime::ProcessSupervisor sup;
  std::vector<std::string> argv{kCefc, "run", sc.string(), "--out", out.string(), "--mode", "realtime",
                                "--net", "packet"};
  argv.insert(argv.end(), extra.begin(), extra.end());
  const std::vector<std::string> tail{"--domain", std::to_string(domain), "--no-figures", "--quiet",
                                      "--timeout", "60"};
  argv.insert(argv.end(), tail.begin(), tail.end());
  const auto ex = run_to_end(sup, "run", argv, dir.path() / "run.log", milliseconds(90000));
  EXPECT_TRUE(ex.ok()) << ex.describe() << "\n" << file_text(dir.path() / "run.log");
  expect_all_gone(sup);
  return ex.ok() ? read_json(out / "summary.json") : nlohmann::json();
}

TEST(RunNetLockstep, EqualsSimWithDelayAndLossOnPaperScenario) {
  TempDir dir("net_lockstep");
  const fs::path scenario = kScenarios / "paper.yaml";
  const std::vector<std::string> sets{"--set", "network.default=delay 30ms loss 10%", "--set", "seed=7"};
  runtime::ProcessSupervisor sup;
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


// --net packet: every robot in its own namespace behind cefc-netem; the impairment on
// the real DDS packets, the agents' sample-level model off. Root and /dev/net/tun.
TEST(RunNetPacket, ShortRealtimeRunThroughTheRouter) {
  if (const std::string why = packet_skip_reason(); !why.empty()) GTEST_SKIP() << why;
  TempDir dir("net_packet");
  const fs::path out = dir.path() / "run";
  const auto s = packet_run(dir, "delay 20ms loss 5%", 12, {});
  ASSERT_FALSE(s.is_null());
  EXPECT_TRUE(s["finite"].get<bool>()) << s.dump(1);
  const auto rows = io::read_trajectory_csv(out / "trajectory.csv");
  EXPECT_GT(rows.size(), 500u);
  EXPECT_TRUE(rows_finite(rows));
  // Bounded: nobody further than its start (leader 1.12 m, follower 0.5 m off); the
  // formation comes together (final errors well below the start).
  for (const auto& e : s["max_error"]) EXPECT_LE(e.get<double>(), 1.3);
  for (const auto& e : s["final_error"]) EXPECT_LT(e.get<double>(), 0.35);
  std::printf("packet run: converged %s, formation time %s, final errors %s\n",
              s["converged"].dump().c_str(), s["formation_time_s"].dump().c_str(),
              s["final_error"].dump().c_str());

  // The agents ran without the sample-level model (the packets carried it).
  for (int i = 1; i <= 2; ++i) {
    const auto a = read_json(out / ("agent_" + std::to_string(i) + ".json"));
    EXPECT_TRUE(a["network"].empty()) << "agent " << i << ": " << a["network"].dump();
  }
  const auto& net = s["network"];
  ASSERT_TRUE(net.is_object()) << s.dump(1);
  EXPECT_EQ(net["level"], "packet");
  EXPECT_EQ(net["default"], "delay 20ms loss 5%");
  EXPECT_EQ(net["seed"], 5);
  const auto& c = net["counters"];
  for (const char* key : {"0->1", "1->2", "2->1"}) {  // the state links: impaired
    ASSERT_TRUE(c.contains(key)) << key << " in " << c.dump();
    const auto& l = c[key];
    EXPECT_GT(l["sent"].get<long>(), 100) << key;
    EXPECT_GT(l["dropped"].get<long>(), 0) << key;
    EXPECT_EQ(l["duplicated"].get<long>(), 0) << key;
    EXPECT_EQ(l["sent"].get<long>(), l["delivered"].get<long>() + l["dropped"].get<long>()) << key;
    EXPECT_EQ(l["delayed"].get<long>(), l["delivered"].get<long>()) << key;
    // Loss 5 %: far inside [1 %, 12 %] for a few hundred packets.
    const double f = static_cast<double>(l["dropped"].get<long>()) / l["sent"].get<double>();
    EXPECT_GT(f, 0.01) << key;
    EXPECT_LT(f, 0.12) << key;
  }
  for (const char* key : {"0->2", "1->0", "2->0"}) {  // the plant's poses and commands: not
    ASSERT_TRUE(c.contains(key)) << key << " in " << c.dump();
    EXPECT_GT(c[key]["sent"].get<long>(), 100) << key;
    EXPECT_EQ(c[key]["dropped"].get<long>(), 0) << key;
    EXPECT_EQ(c[key]["delayed"].get<long>(), 0) << key;
  }
  // Nothing left: no namespace of the run, no state file, no process.
  const std::string run = net["run"].get<std::string>();
  ASSERT_FALSE(run.empty());
  expect_no_netns_of(run);
  EXPECT_FALSE(fs::exists("/run/cefc-netem/" + run + ".json"));
  expect_run_children_gone(out);
}

// --secure with --net packet: each process in its namespace with its own enclave's
// config carrying its namespace's address and the peers; the router relays the
// (encrypted) datagrams. The run completes with the plain packet run's summary.
TEST(RunNetPacket, SecureShortRealtimeRunThroughTheRouter) {
  if (const std::string why = packet_skip_reason(); !why.empty()) GTEST_SKIP() << why;
  TempDir dir("net_packet_secure");
  const fs::path out = dir.path() / "run";
  const auto s = packet_run(dir, "delay 10ms loss 2%", 13, {"--secure"});
  ASSERT_FALSE(s.is_null());
  EXPECT_EQ(s["extra"]["distributed"]["secure"], "temporary keystore");
  EXPECT_EQ(s["extra"]["distributed"]["net"], "packet");
  EXPECT_TRUE(s["finite"].get<bool>()) << s.dump(1);
  // Every control period of the 9 s ran (realtime.control_hz, the control grid).
  EXPECT_EQ(s["steps"].get<long>(), std::lround(9.0 / s["control_period_s"].get<double>())) << s.dump(1);
  EXPECT_EQ(s["events"]["totals"]["attack"], 0) << s["events"].dump(1);
  const auto rows = io::read_trajectory_csv(out / "trajectory.csv");
  EXPECT_GT(rows.size(), 500u);
  EXPECT_TRUE(rows_finite(rows));
  for (const auto& e : s["max_error"]) EXPECT_LE(e.get<double>(), 1.3);
  for (const auto& e : s["final_error"]) EXPECT_LT(e.get<double>(), 0.35);
  std::printf("secure packet run: converged %s, formation time %s, final errors %s\n",
              s["converged"].dump().c_str(), s["formation_time_s"].dump().c_str(),
              s["final_error"].dump().c_str());
  // Each process: its enclave, its namespace's address, every robot's address as a peer.
  const auto& net = s["network"];
  ASSERT_TRUE(net.is_object()) << s.dump(1);
  EXPECT_EQ(net["level"], "packet");
  const auto addr = net["addresses"].get<std::vector<std::string>>();
  ASSERT_EQ(addr.size(), 3u);
  const std::vector<std::pair<std::string, int>> files = {
      {"plant", 0}, {"robot_1", 1}, {"robot_2", 2}, {"supervisor", 0}};
  for (const auto& [name, r] : files) {
    const std::string xml = file_text(out / "dds" / (name + ".xml"));
    EXPECT_NE(xml.find("<Permissions>file:"), std::string::npos) << name;
    EXPECT_NE(xml.find("enclaves/" + name + "/"), std::string::npos) << name << ": " << xml;
    EXPECT_NE(xml.find("address=\"" + addr[static_cast<size_t>(r)] + "\""), std::string::npos) << name << ": " << xml;
    for (const auto& a : addr) EXPECT_NE(xml.find("<Peer Address=\"" + a + "\""), std::string::npos) << name;
  }
  const auto& c = net["counters"];
  for (const char* key : {"0->1", "1->2", "2->1", "1->0", "2->0"}) {  // secured DDS, relayed
    ASSERT_TRUE(c.contains(key)) << key << " in " << c.dump();
    EXPECT_GT(c[key]["sent"].get<long>(), 100) << key;
  }
  const std::string run = net["run"].get<std::string>();
  expect_no_netns_of(run);
  expect_run_children_gone(out);
}

// Packet mode refuses what the router cannot do, before creating anything.
TEST(RunNetPacket, RejectsWindowsAndLockstep) {
  TempDir dir("net_packet_reject");
  const fs::path scenario = kScenarios / "paper.yaml";
  runtime::ProcessSupervisor sup;
  const auto lock = run_to_end(sup, "lockstep", {kCefc, "run", scenario.string(), "--out",
                                                 (dir.path() / "a").string(), "--net", "packet", "--quiet"},
                               dir.path() / "a.log", milliseconds(20000));
  EXPECT_FALSE(lock.ok());
  EXPECT_NE(file_text(dir.path() / "a.log").find("--mode realtime"), std::string::npos)
      << file_text(dir.path() / "a.log");
  const auto win = run_to_end(sup, "windows",
                              {kCefc, "run", scenario.string(), "--out", (dir.path() / "b").string(), "--mode",
                               "realtime", "--net", "packet", "--quiet", "--set",
                               "network.windows=[{from: 1, to: 2, links: all, spec: \"loss 100%\"}]"},
                              dir.path() / "b.log", milliseconds(20000));
  EXPECT_FALSE(win.ok());
  EXPECT_NE(file_text(dir.path() / "b.log").find("windows are not supported"), std::string::npos)
      << file_text(dir.path() / "b.log");
  expect_all_gone(sup);
}

}  // namespace
}  // namespace cefc::it
