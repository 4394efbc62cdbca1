// The command-line options cefc-agent and cefc-plant share (header-only: CLI11 is the two
// programs' dependency, not cefc_daemon's).
//   CommonArgs / add_common_options / fill_common: the options both take (--scenario
//     --out --mode --domain --dds-config --set --ready-dir --control-hz --plant-hz; the
//     rates default to the scenario's `realtime`). Parsing, --version, the exit codes in
//     --help and the one-line parse errors are every program's (cli/program.hpp).
#pragma once

#include <CLI/CLI.hpp>

#include <string>
#include <vector>

#include "core/scenario.hpp"
#include "dds/config.hpp"
#include "dds/config_check.hpp"
#include "daemon/options.hpp"
#include "runtime/files.hpp"

namespace cefc::daemon {

struct CommonArgs {
  std::string scenario, out, mode = "lockstep", dds_config, ready_dir;
  int domain = -1;  ///< -1: not given (domain 0)
  double control_hz = core::RealtimeRates{}.control_hz;  ///< used only when given
  double plant_hz = core::RealtimeRates{}.plant_hz;
  std::vector<std::string> sets;
  CLI::Option* control_hz_opt = nullptr;
  CLI::Option* plant_hz_opt = nullptr;
};

/// Adds the common options to app; the help texts that differ are the caller's.
inline void add_common_options(CLI::App& app, CommonArgs& a, const std::string& out_help,
                               const std::string& ready_help, const std::string& control_help,
                               const std::string& plant_help) {
  app.add_option("--scenario", a.scenario, "scenario YAML")->required();
  app.add_option("--out", a.out, out_help)->required();
  app.add_option("--mode", a.mode, "lockstep | realtime");
  app.add_option("--domain", a.domain, "DDS domain id")->check(CLI::Range(0, dds::kMaxDomainId))->default_str("0");
  app.add_option("--dds-config", a.dds_config, "Cyclone XML made by cefc-dds-config (default: loopback, generated)");
  app.add_option("--set", a.sets, "scenario override key=value (repeatable; default: none)");
  app.add_option("--ready-dir", a.ready_dir, ready_help + " (default: none)");
  // Their defaults are the scenario's, which the help texts name.
  a.control_hz_opt = app.add_option("--control-hz", a.control_hz, control_help)->default_str("");
  a.plant_hz_opt = app.add_option("--plant-hz", a.plant_hz, plant_help)->default_str("");
}

/// The common fields of o from the arguments and the loaded scenario. Throws
/// std::invalid_argument for a bad --mode or an unreadable or non-Cyclone --dds-config.
inline void fill_common(const CommonArgs& a, const core::Scenario& sc, CommonOptions& o) {
  o.out_dir = a.out;
  o.mode = runtime::mode_from_string(a.mode);
  o.domain = a.domain < 0 ? 0 : a.domain;
  if (!a.dds_config.empty()) {
    o.config_xml = runtime::read_text_file(a.dds_config, "--dds-config");
    dds::check_config_xml(o.config_xml, "--dds-config", a.dds_config);
  }
  o.ready_dir = a.ready_dir;
  o.control_hz = a.control_hz_opt->count() > 0 ? a.control_hz : sc.realtime.control_hz;
  o.plant_hz = a.plant_hz_opt->count() > 0 ? a.plant_hz : sc.realtime.plant_hz;
}

}  // namespace cefc::daemon
