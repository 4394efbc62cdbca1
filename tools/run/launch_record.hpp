// The launch stage's record (tools/run/launch.hpp), DIR/launch.json: what only the
// launcher knows (the processes' exits, readiness, the domain, the layout), so the
// collect stage (tools/run/collect.hpp) reads the same facts inside `cefc run` and in
// `cefc collect DIR` later.
//
// launch.json: {"command": "run", "mode", "net", "domain", "dds_config", "secure",
// "supervise", "readiness": "dds", "wall_time_s" (start to every process stopped),
// "start_to_ready_s" (null: never ready), "run_s", "interrupted", "failed", "error"
// (null or the first failure, one line plus a log tail), "processes": [{"name", "pid",
// "exit", "exit_code", "signal", "stopped_by_run", "log" (relative to DIR),
// "earlier_incarnations" (restarts only)}], "packet" (null, or {"run", "netns",
// "addresses"}), "scenario": the run's scenario as YAML (io::scenario_to_yaml; with
// --net packet the children's DIR/scenario.yaml lacks its network section)}.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace cefc::tools::run {

struct ProcessRecord {
  std::string name;
  int pid = -1;
  std::string exit = "not started";  ///< runtime::ChildExit::describe()
  int exit_code = -1;
  int signal = 0;
  bool stopped_by_run = false;
  std::string log;                   ///< relative to the results directory
  std::vector<std::string> earlier;  ///< how each earlier incarnation ended (restarts)
};

struct LaunchRecord {
  std::string command = "run";
  std::string mode = "lockstep", net = "sample", supervise = "abort";
  int domain = 0;
  std::string dds_config = "dds.xml";
  nlohmann::json secure = false;  ///< false, "temporary keystore" or the keystore's path
  double wall_time_s = 0.0;
  double ready_s = -1.0;
  double run_s = 0.0;
  bool interrupted = false;
  bool failed = false;
  std::string error;
  std::vector<ProcessRecord> processes;  ///< plant, agent_1..n, then the router
  nlohmann::json packet = nullptr;
  std::string scenario_yaml;  ///< the run's scenario (exact round trip)
};

nlohmann::json to_json(const LaunchRecord& r);
/// The record from launch.json's document; std::invalid_argument naming `file` and the
/// field that is missing or of the wrong type.
LaunchRecord launch_record_from_json(const nlohmann::json& j, const std::string& file);

}  // namespace cefc::tools::run
