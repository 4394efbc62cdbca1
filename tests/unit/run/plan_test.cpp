// The plan stage of `cefc run` (tools/run/plan.hpp) without a process: which processes,
// with which argv, config files, enclaves and namespaces, for plain, packet and secure
// runs; and the launch record's launch.json round trip (tools/run/launch_record.hpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "tools/run/launch_record.hpp"
#include "tools/run/plan.hpp"

namespace cefc::tools::run {
namespace {

namespace fs = std::filesystem;

core::Scenario three_followers() {
  core::Scenario sc;
  sc.robots = {{0, 0, 0}, {-1, 0, 0}, {-2, 0, 0}, {-3, 0, 0}};
  sc.formation = {{1.0, 0.0}, {1.0, 0.0}};
  sc.duration = 12.0;
  sc.network.default_spec = "delay 20ms";
  return sc;
}

PlanInputs inputs() {
  PlanInputs in;
  in.out = "/r/out";
  in.agent_exe = "/b/cefc-agent";
  in.plant_exe = "/b/cefc-plant";
  in.self_exe = "/b/cefc";
  in.ip_exe = "/sbin/ip";
  in.domain = 42;
  return in;
}

std::string arg_after(const std::vector<std::string>& argv, const std::string& flag) {
  const auto it = std::find(argv.begin(), argv.end(), flag);
  return it == argv.end() || it + 1 == argv.end() ? "" : *(it + 1);
}

TEST(RunPlan, LockstepIsThePlantThenEveryAgentOnOneConfig) {
  RunOptions o;
  o.start_timeout_s = 30.0;
  const RunPlan p = plan_run(o, three_followers(), inputs());
  ASSERT_EQ(p.processes.size(), 4u);
  EXPECT_EQ(p.processes[0].name, "plant");
  EXPECT_EQ(p.processes[0].argv[0], "/b/cefc-plant");
  EXPECT_EQ(arg_after(p.processes[0].argv, "--robots"), "all");
  EXPECT_EQ(arg_after(p.processes[0].argv, "--start-timeout-ms"), "35000");  // the waiter's 30 s + 5 s
  EXPECT_FALSE(p.processes[0].restartable);
  for (int i = 1; i <= 3; ++i) {
    const ProcessPlan& a = p.processes[static_cast<size_t>(i)];
    EXPECT_EQ(a.name, "agent_" + std::to_string(i));
    EXPECT_EQ(a.argv[0], "/b/cefc-agent");
    EXPECT_EQ(arg_after(a.argv, "--id"), std::to_string(i));
    EXPECT_EQ(arg_after(a.argv, "--mode"), "lockstep");
    EXPECT_EQ(arg_after(a.argv, "--domain"), "42");
    EXPECT_EQ(arg_after(a.argv, "--scenario"), "/r/out/scenario.yaml");
    EXPECT_EQ(a.dds_config, fs::path("/r/out/dds.xml"));
    EXPECT_EQ(a.log, fs::path("/r/out/logs/agent_" + std::to_string(i) + ".log"));
    EXPECT_TRUE(a.restartable);
    EXPECT_TRUE(a.netns.empty());
  }
  ASSERT_EQ(p.configs.size(), 1u);
  EXPECT_EQ(p.configs[0].options.domain_id, 42);
  EXPECT_EQ(p.configs[0].options.participants, 5);  // plant + 3 agents + cefc wait-ready
  EXPECT_EQ(p.ready_waiter.argv[0], "/b/cefc");
  EXPECT_EQ(p.ready_waiter.argv[1], "wait-ready");
  EXPECT_EQ(arg_after(p.ready_waiter.argv, "--robots"), "3");
  EXPECT_EQ(arg_after(p.ready_waiter.argv, "--timeout"), "30");
  EXPECT_DOUBLE_EQ(p.control_period_s, 0.01);
  EXPECT_DOUBLE_EQ(p.total_s, 12.0);
  EXPECT_FALSE(p.child_scenario.network.empty());  // sample level: the agents apply it
}

TEST(RunPlan, PacketPutsEachRobotInItsNamespaceWithItsAddress) {
  RunOptions o;
  o.mode_name = "realtime";
  o.net = "packet";
  PlanInputs in = inputs();
  EXPECT_THROW(plan_run(o, three_followers(), in), std::invalid_argument);  // no layout
  in.layout = PacketLayout{{"ns0", "ns1", "ns2", "ns3"}, {"10.213.1.1", "10.213.1.2", "10.213.1.3", "10.213.1.4"}};
  const RunPlan p = plan_run(o, three_followers(), in);
  EXPECT_TRUE(p.child_scenario.network.empty());  // the packets carry the impairment
  EXPECT_DOUBLE_EQ(p.control_period_s, 0.02);
  ASSERT_EQ(p.configs.size(), 5u);  // dds.xml and r0..r3.xml
  for (int r = 0; r <= 3; ++r) {
    const ProcessPlan& c = p.processes[static_cast<size_t>(r)];
    const std::vector<std::string> prefix{"/sbin/ip", "netns", "exec", "ns" + std::to_string(r)};
    EXPECT_EQ(std::vector<std::string>(c.argv.begin(), c.argv.begin() + 4), prefix);
    EXPECT_EQ(c.dds_config, fs::path("/r/out/dds/r" + std::to_string(r) + ".xml"));
    const ConfigFile& f = p.configs[static_cast<size_t>(r) + 1];
    EXPECT_EQ(f.path, c.dds_config);
    EXPECT_EQ(f.options.interface_address, in.layout->address[static_cast<size_t>(r)]);
    EXPECT_FALSE(f.options.allow_multicast);
    EXPECT_EQ(f.options.peers, in.layout->address);
  }
  EXPECT_EQ(p.ready_waiter.argv[3], "ns0");  // where the plant is
}

TEST(RunPlan, SecureGivesEveryProcessItsEnclaveConfig) {
  RunOptions o;
  o.secure = true;
  const RunPlan p = plan_run(o, three_followers(), inputs());
  EXPECT_EQ(p.processes[0].enclave, "plant");
  EXPECT_EQ(p.processes[0].dds_config, fs::path("/r/out/dds/plant.xml"));
  EXPECT_EQ(p.processes[2].enclave, "robot_2");
  EXPECT_EQ(p.processes[2].dds_config, fs::path("/r/out/dds/robot_2.xml"));
  EXPECT_EQ(p.ready_waiter.enclave, "supervisor");
  EXPECT_EQ(arg_after(p.ready_waiter.argv, "--dds-config"), "/r/out/dds/supervisor.xml");
  std::vector<std::string> enclaves;
  for (const auto& c : p.configs) enclaves.push_back(c.enclave);
  EXPECT_EQ(enclaves, (std::vector<std::string>{"", "plant", "robot_1", "robot_2", "robot_3", "supervisor"}));
  EXPECT_EQ(p.dds_config_name(), "dds");
}

TEST(LaunchRecord, RoundTripsThroughLaunchJson) {
  LaunchRecord r;
  r.mode = "realtime";
  r.domain = 7;
  r.secure = "temporary keystore";
  r.ready_s = 0.5;
  r.run_s = 12.25;
  r.failed = true;
  r.error = "agent_2 ended early";
  r.processes.push_back({"plant", 11, "exit 0", 0, 0, false, "logs/plant.log", {}});
  r.processes.push_back({"agent_2", 12, "exit 0", 0, 0, true, "logs/agent_2.log", {"signal 9 (Killed)"}});
  r.scenario_yaml = "n: 1\n";
  const LaunchRecord b = launch_record_from_json(to_json(r), "launch.json");
  EXPECT_EQ(to_json(b), to_json(r));
  EXPECT_EQ(b.processes[1].earlier, std::vector<std::string>{"signal 9 (Killed)"});
  nlohmann::json bad = to_json(r);
  bad["processes"][1]["exit_code"] = "zero";
  try {
    launch_record_from_json(bad, "DIR/launch.json");
    FAIL() << "a wrong type was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("DIR/launch.json processes[1]: \"exit_code\""), std::string::npos) << e.what();
  }
  bad.erase("mode");
  EXPECT_THROW(launch_record_from_json(bad, "launch.json"), std::invalid_argument);
}

}  // namespace
}  // namespace cefc::tools::run
