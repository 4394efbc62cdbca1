// cefc-plant --scenario FILE --out DIR [--robots LIST|all] [--mode lockstep|realtime]
//            [--domain D] [--dds-config XML_FILE] [--set key=value ...] [--ready-dir DIR]
//            [--command-timeout-ms 5000] [--start-timeout-ms 30000]
//            [--plant-hz HZ] [--control-hz HZ]   (defaults: the scenario's `realtime`)
// Exit codes: 0 done (or SIGTERM/SIGINT), 2 bad input, 3 start timeout, 4 command
// timeout in lockstep, 1 other errors.
#include <CLI/CLI.hpp>

#include "io/scenario_io.hpp"
#include "plant/plant.hpp"

namespace {
void on_signal(int /*sig*/) { cefc::plant::request_stop(); }
}  // namespace

int main(int argc, char** argv) {
  using namespace cefc::plant;
  CLI::App app{"cefc-plant: the robots' kinematics, robot 0's reference and the lockstep clock"};
  std::string scenario_path, out_dir, mode = "lockstep", dds_config, ready_dir, robots = "all";
  int domain = -1;
  std::int64_t command_timeout_ms = 5000, start_timeout_ms = 30000;
  double plant_hz = 200.0, control_hz = 50.0;
  std::vector<std::string> sets;
  app.add_option("--scenario", scenario_path, "scenario YAML")->required();
  app.add_option("--out", out_dir, "directory for robot_0.csv and plant.json")->required();
  app.add_option("--robots", robots, "robots to simulate: all or a list like 0,1,2");
  app.add_option("--mode", mode, "lockstep | realtime");
  app.add_option("--domain", domain, "DDS domain id (default 0)");
  app.add_option("--dds-config", dds_config, "Cyclone XML made by make_config_xml");
  app.add_option("--set", sets, "scenario override key=value (repeatable)");
  app.add_option("--ready-dir", ready_dir, "wait for agent_<i> files here, then create plant");
  app.add_option("--command-timeout-ms", command_timeout_ms, "lockstep command timeout [ms]");
  app.add_option("--start-timeout-ms", start_timeout_ms, "longest wait for the agents [ms]");
  auto* plant_hz_opt = app.add_option(
      "--plant-hz", plant_hz, "realtime integration rate [Hz] (default: scenario realtime.plant_hz)");
  auto* control_hz_opt = app.add_option(
      "--control-hz", control_hz, "realtime control rate [Hz] (default: realtime.control_hz)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? kExitOk : kExitBadInput;
  }
  cefc::process::on_stop_signals(on_signal);
  return cefc::process::run_guarded("cefc-plant", [&] {
    const auto sc = cefc::io::load_scenario(scenario_path, sets);
    PlantOptions o;
    o.robots = parse_robot_list(robots, sc.n());
    o.out_dir = out_dir;
    o.mode = mode_from_string(mode);
    o.domain = domain < 0 ? 0 : domain;
    if (!dds_config.empty()) o.config_xml = cefc::process::read_text_file(dds_config, "--dds-config");
    o.ready_dir = ready_dir;
    o.command_timeout_ms = command_timeout_ms;
    o.start_timeout_ms = start_timeout_ms;
    o.plant_hz = plant_hz_opt->count() > 0 ? plant_hz : sc.realtime.plant_hz;
    o.control_hz = control_hz_opt->count() > 0 ? control_hz : sc.realtime.control_hz;
    return run_plant(sc, o);
  });
}
