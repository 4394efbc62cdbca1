// cefc-agent --scenario FILE --id I --out DIR [--mode lockstep|realtime] [--domain D]
//            [--dds-config XML_FILE] [--set key=value ...] [--ready-dir DIR]
//            [--control-hz HZ] [--plant-hz HZ]   (defaults: the scenario's `realtime`)
// Exit codes: 0 done (stop tick or SIGTERM/SIGINT), 2 bad input, 4 lockstep timeout,
// 1 other errors.
#include <CLI/CLI.hpp>

#include "agent/agent.hpp"
#include "io/scenario_io.hpp"

namespace {
void on_signal(int /*sig*/) { cefc::agent::request_stop(); }
}  // namespace

int main(int argc, char** argv) {
  using namespace cefc::agent;
  CLI::App app{"cefc-agent: robot I's control loop over Cyclone DDS"};
  std::string scenario_path, out_dir, mode = "lockstep", dds_config, ready_dir;
  int id = 0;
  int domain = -1;
  double control_hz = 50.0;
  double plant_hz = 200.0;
  std::int64_t step_timeout_ms = 60000;
  std::vector<std::string> sets;
  app.add_option("--scenario", scenario_path, "scenario YAML")->required();
  app.add_option("--id", id, "robot index I in [1, n]")->required();
  app.add_option("--out", out_dir, "directory for robot_<I>.csv and agent_<I>.json")->required();
  app.add_option("--mode", mode, "lockstep | realtime");
  app.add_option("--domain", domain, "DDS domain id (default 0)");
  app.add_option("--dds-config", dds_config, "Cyclone XML made by make_config_xml");
  app.add_option("--set", sets, "scenario override key=value (repeatable)");
  app.add_option("--ready-dir", ready_dir, "directory for the readiness file agent_<I>");
  auto* control_hz_opt = app.add_option(
      "--control-hz", control_hz, "realtime control rate [Hz] (default: scenario realtime.control_hz)");
  auto* plant_hz_opt = app.add_option(
      "--plant-hz", plant_hz,
      "the plant's realtime pose rate [Hz], bounds the pose wait (default: realtime.plant_hz)");
  app.add_option("--step-timeout-ms", step_timeout_ms,
                 "lockstep: longest wait for a pose or a neighbour state [ms]");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? kExitOk : kExitBadInput;
  }
  cefc::process::on_stop_signals(on_signal);
  return cefc::process::run_guarded("cefc-agent", [&] {
    const auto sc = cefc::io::load_scenario(scenario_path, sets);
    AgentOptions o;
    o.id = id;
    o.out_dir = out_dir;
    o.mode = mode_from_string(mode);
    o.domain = domain < 0 ? 0 : domain;
    if (!dds_config.empty()) o.config_xml = cefc::process::read_text_file(dds_config, "--dds-config");
    o.ready_dir = ready_dir;
    o.control_hz = control_hz_opt->count() > 0 ? control_hz : sc.realtime.control_hz;
    o.plant_hz = plant_hz_opt->count() > 0 ? plant_hz : sc.realtime.plant_hz;
    o.step_timeout_ms = step_timeout_ms;
    return run_agent(sc, o);
  });
}
