// cefc-plant --scenario FILE --out DIR [--robots LIST|all] [--mode lockstep|realtime]
//            [--domain D] [--dds-config XML_FILE] [--set key=value ...] [--ready-dir DIR]
//            [--command-timeout-ms 5000] [--start-timeout-ms 30000]
//            [--plant-hz HZ] [--control-hz HZ]   (defaults: the scenario's `realtime`)
// Exit codes: 0 done (or SIGTERM/SIGINT), 2 bad input, 3 start timeout, 4 command
// timeout in lockstep, 1 other errors.
#include <cmath>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

#include "io/scenario_io.hpp"
#include "cli/program.hpp"
#include "daemon/cli.hpp"
#include "runtime/options.hpp"
#include "runtime/stop_signal.hpp"
#include "plant/plant.hpp"

namespace {
// `--robots 1,1`: a robot named twice is a typo, not a wish (parse_robot_list merges).
void reject_repeated_robots(const std::string& list) {
  std::set<std::string> seen;
  std::stringstream ss(list);
  for (std::string item; std::getline(ss, item, ',');) {
    if (!seen.insert(item).second) {
      throw std::invalid_argument("--robots = \"" + list + "\": robot " + item + " is listed twice");
    }
  }
}
}  // namespace

int main(int argc, char** argv) {
  using namespace cefc::plant;
  CLI::App app{"cefc-plant: the robots' kinematics, robot 0's reference and the lockstep clock"};
  cefc::cli::setup(app, "cefc-plant");
  cefc::daemon::CommonArgs common;
  std::string robots = "all";
  std::int64_t command_timeout_ms = 5000, start_timeout_ms = 30000;
  double watchdog_periods = PlantOptions{}.watchdog_periods;
  cefc::daemon::add_common_options(
      app, common, "directory for robot_0.csv and plant.json",
      "also create the file plant here once started (the agents' readiness comes over DDS)",
      "realtime control rate [Hz] (default: realtime.control_hz)",
      "realtime integration rate [Hz] (default: scenario realtime.plant_hz)");
  app.add_option("--robots", robots, "robots to simulate: all or a list like 0,1,2");
  app.add_option("--command-timeout-ms", command_timeout_ms, "lockstep command timeout [ms]");
  app.add_option("--start-timeout-ms", start_timeout_ms, "longest wait for the agents [ms]");
  app.add_option("--watchdog-periods", watchdog_periods,
                 "realtime: stop a robot whose command is older than this many control periods");
  cefc::cli::finish(app, {{0, "done (the run's end, or SIGTERM/SIGINT)"},
                          {1, "an error"},
                          {2, "bad input (an option or the scenario)"},
                          {3, "the agents did not start within --start-timeout-ms"},
                          {4, "lockstep: a command did not come within --command-timeout-ms"}});
  if (const auto rc = cefc::cli::parse(app, argc, argv)) return *rc;
  cefc::runtime::install_stop_handlers(cefc::runtime::SecondSignal::kStopAgain);
  return cefc::runtime::run_guarded("cefc-plant", [&] {
    for (const auto& [name, ms] : {std::pair{"--command-timeout-ms", command_timeout_ms},
                                   std::pair{"--start-timeout-ms", start_timeout_ms}}) {
      if (ms <= 0) throw std::invalid_argument(std::string(name) + " = " + std::to_string(ms) + " (must be > 0)");
    }
    if (!(watchdog_periods > 0) || !std::isfinite(watchdog_periods)) {
      throw std::invalid_argument("--watchdog-periods = " + std::to_string(watchdog_periods) +
                                  " (must be finite and > 0)");
    }
    reject_repeated_robots(robots);
    const auto sc = cefc::io::load_scenario(common.scenario, common.sets);
    PlantOptions o;
    cefc::daemon::fill_common(common, sc, o);
    o.robots = parse_robot_list(robots, sc.n());
    o.command_timeout_ms = command_timeout_ms;
    o.start_timeout_ms = start_timeout_ms;
    o.watchdog_periods = watchdog_periods;
    return run_plant(sc, o);
  });
}
