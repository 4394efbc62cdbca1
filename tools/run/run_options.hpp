// `cefc run`'s options as parsed (RunOptions) and their checks against the scenario
// and the mode, made before any process starts (check_options).
// Errors: check_options throws std::invalid_argument naming the option and the rule.
#pragma once

#include <string>
#include <vector>

#include "core/scenario.hpp"
#include "runtime/options.hpp"

namespace CLI {
class Option;
}  // namespace CLI

namespace cefc::tools::run {

struct RunOptions {
  std::string scenario;
  std::string out;
  std::string mode_name = "lockstep";  // parsed once into runtime::Mode
  std::string net = "sample";  // sample: the scenario's network in the agents; packet: cefc-netem
  std::vector<std::string> sets;
  int domain = -1;                // not given (domain_opt unset): a free one derived from the pid
  CLI::Option* domain_opt = nullptr;
  double timeout_s = 0.0;         // whole run, wall clock; 0 = none
  double start_timeout_s = 30.0;  // until every process announced readiness
  double stop_grace_s = 3.0;
  bool no_figures = false;
  bool quiet = false;
  bool secure = false;          // --secure given
  std::string keystore;         // its value; "" = a fresh temporary keystore
  bool force = false;  // write a trajectory above io::kMaxTrajectoryBytes
  std::string supervise = "abort";  // run::Supervision: abort | restart (realtime)
  int max_restarts = 3;
};


/// Rejects what cannot run: `reading: exact`, bad timeouts, --net packet outside
/// realtime or without root, and the like (packet: --net packet given).
void check_options(const RunOptions& o, const core::Scenario& sc, runtime::Mode mode, bool packet);

}  // namespace cefc::tools::run
