// The plan stage of `cefc run` (plan -> launch -> collect -> report): which processes a
// run starts, with which arguments, configs, domain, enclave and network namespace.
// Plain data, made by a pure function (plan_run: no process, no file) so it is
// unit-tested on its own; write_plan_files then writes the files the plan names.
//
//   RunPlan p = plan_run(options, scenario, inputs);   // inputs: paths, domain, layout
//   write_plan_files(p, secure);                         // scenario.yaml, dds.xml, dds/*.xml
//
// Processes: the plant (robot 0, name "plant", --robots all) first, then agent i for
// robots 1..n (name "agent_<i>", --id i, restartable), then the ready waiter (`cefc
// wait-ready` where the plant is). Every child reads DIR/scenario.yaml (the scenario
// after --set; in packet mode without its network section: the packets carry the
// impairment). Configs: one DIR/dds.xml (127.0.0.1, no multicast, plant + n agents +
// the waiter) for every process; --net packet: DIR/dds/r<r>.xml per robot (its
// namespace's address, every robot's address as peers); --secure: DIR/dds/<enclave>.xml
// per process (plant, robot_<i>, supervisor for the waiter) with its own <Security>.
// In packet mode every argv starts with `ip netns exec <robot's namespace>`.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/scenario.hpp"
#include "dds/config.hpp"
#include "runtime/options.hpp"
#include "tools/run/run_options.hpp"

namespace cefc::tools {
class SecureRun;
}  // namespace cefc::tools

namespace cefc::tools::run {

/// The packet router's namespaces and addresses by robot 0..n (`cefc-netem layout`).
struct PacketLayout {
  std::vector<std::string> netns, address;
};

/// What plan_run needs from outside: where the executables and the results are, the
/// domain picked, the router's layout (--net packet only).
struct PlanInputs {
  std::filesystem::path out;  ///< the directory the run writes (absolute)
  std::filesystem::path agent_exe, plant_exe, self_exe, ip_exe;
  int domain = 0;
  std::optional<PacketLayout> layout;  ///< required when options.net == "packet"
};

/// One Cyclone config file of the run.
struct ConfigFile {
  std::filesystem::path path;
  dds::ConfigOptions options;
  std::string enclave;  ///< "" plain; else written with this enclave's <Security>
};

/// One process of the run.
struct ProcessPlan {
  std::string name;  ///< "plant", "agent_<i>", "wait_ready"
  int robot = 0;     ///< 0 for the plant and the waiter
  std::vector<std::string> argv;
  std::filesystem::path log;         ///< DIR/logs/<name>.log
  std::filesystem::path dds_config;  ///< its config (one of RunPlan::configs)
  std::string enclave;               ///< "" without --secure
  std::string netns;                 ///< "" without --net packet
  bool restartable = false;          ///< the agents (--supervise restart)
};

struct RunPlan {
  runtime::Mode mode = runtime::Mode::kLockstep;
  bool packet = false;
  bool secure = false;
  int n = 0;
  int domain = 0;
  std::filesystem::path out, logs, scenario_file;
  core::Scenario child_scenario;     ///< what DIR/scenario.yaml holds
  dds::ConfigOptions base_config;    ///< DIR/dds.xml's options
  std::vector<ConfigFile> configs;   ///< every config file to write, DIR/dds.xml first
  std::vector<ProcessPlan> processes;  ///< plant, agent_1..agent_n
  ProcessPlan ready_waiter;
  double control_period_s = 0.0;     ///< dt (lockstep) or 1 / realtime.control_hz
  double record_period_s = 0.0;      ///< control_period_s * max(record.every, 1)
  double total_s = 0.0;              ///< the scenario's simulated time
  /// summary.json extra.distributed's "dds_config": "dds.xml", or "dds" (secure).
  std::string dds_config_name() const { return secure ? "dds" : "dds.xml"; }
};

/// The plan of a run (see above). Throws std::invalid_argument when --net packet is
/// given without a layout of n + 1 robots.
RunPlan plan_run(const RunOptions& o, const core::Scenario& sc, const PlanInputs& in);

/// Writes DIR/scenario.yaml and every config of the plan (`secure` for the enclave
/// configs; required when the plan is secure). Creates DIR/logs. Throws
/// std::runtime_error naming the file on I/O errors.
void write_plan_files(const RunPlan& p, const SecureRun* secure);

}  // namespace cefc::tools::run
