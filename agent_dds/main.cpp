// cefc-agent --scenario FILE --id I --out DIR [--mode lockstep|realtime] [--domain D]
//            [--dds-config XML_FILE] [--set key=value ...] [--ready-dir DIR]
//            [--control-hz HZ] [--plant-hz HZ]   (defaults: the scenario's `realtime`)
//            [--step-timeout-ms MS] [--plant-silence-ms MS]
// Exit codes: 0 done (stop tick or SIGTERM/SIGINT), 2 bad input, 4 lockstep timeout,
// 1 plant silent (robot stopped) and other errors.
// Dies with its launcher: runtime::ProcessSupervisor sets PR_SET_PDEATHSIG (SIGTERM).
#include <stdexcept>
#include <string>

#include "agent_dds/agent.hpp"
#include "cli/program.hpp"
#include "daemon/cli.hpp"
#include "runtime/options.hpp"
#include "runtime/stop_signal.hpp"
#include "io/scenario_io.hpp"

int main(int argc, char** argv) {
  using namespace cefc::agent_dds;
  CLI::App app{"cefc-agent: robot I's control loop over Cyclone DDS"};
  cefc::cli::setup(app, "cefc-agent");
  cefc::daemon::CommonArgs common;
  int id = 0;
  std::int64_t step_timeout_ms = 60000;
  std::int64_t plant_silence_ms = 0;
  cefc::daemon::add_common_options(
      app, common, "directory for robot_<I>.csv and agent_<I>.json",
      "directory for the readiness file agent_<I>",
      "realtime control rate [Hz] (default: scenario realtime.control_hz)",
      "the plant's realtime pose rate [Hz], bounds the pose wait (default: realtime.plant_hz)");
  app.add_option("--id", id, "robot index I in [1, n]")->required();
  app.add_option("--step-timeout-ms", step_timeout_ms,
                 "lockstep: longest wait for a pose or a neighbour state [ms]");
  app.add_option("--plant-silence-ms", plant_silence_ms,
                 "no pose for this long: stop the robot and exit 1 [ms] (0: lockstep 8000, "
                 "realtime 1000)");
  cefc::cli::finish(app, {{0, "done (stop tick, or SIGTERM/SIGINT)"},
                          {1, "the plant fell silent (robot stopped) or another error"},
                          {2, "bad input (an option or the scenario)"},
                          {4, "lockstep: no pose or neighbour state within --step-timeout-ms"}});
  if (const auto rc = cefc::cli::parse(app, argc, argv)) return *rc;
  cefc::runtime::install_stop_handlers(cefc::runtime::SecondSignal::kStopAgain);
  return cefc::runtime::run_guarded("cefc-agent", [&] {
    if (step_timeout_ms <= 0) {
      throw std::invalid_argument("--step-timeout-ms = " + std::to_string(step_timeout_ms) + " (must be > 0)");
    }
    const auto sc = cefc::io::load_scenario(common.scenario, common.sets);
    AgentOptions o;
    cefc::daemon::fill_common(common, sc, o);
    o.id = id;
    o.step_timeout_ms = step_timeout_ms;
    o.plant_silence_ms = plant_silence_ms;
    return run_agent(sc, o);
  });
}
