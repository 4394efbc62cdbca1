// The subcommands of `cefc`. Each lives in its own cmd_<name>.cpp and registers itself
// on the application; main() parses and runs the one chosen.
//
// Exit codes, for every subcommand: 0 success, 1 the run failed, 2 bad input (an
// invalid scenario or option: std::invalid_argument), 3 `cefc wait-ready` timed out,
// 5 `cefc run` / `cefc collect` wrote its results and a process counted safety events of
// an attack kind (io/run_events.hpp; summary.json events.totals.attack > 0), whether the
// run completed or failed because of them (a plant that refused to start beside a second
// plant); 1 also when a run's figures were asked for and not made; 130
// stopped by SIGINT/SIGTERM after writing what had run.
#pragma once

#include <functional>
#include <vector>

#include <CLI/CLI.hpp>

#include "cli/program.hpp"

namespace cefc::tools {

constexpr int kExitOk = 0;
constexpr int kExitRunFailed = 1;
constexpr int kExitBadInput = 2;
constexpr int kExitNotReady = 3;  ///< = runtime::kExitStartTimeout
constexpr int kExitAttack = 5;
constexpr int kExitInterrupted = 130;

/// The codes above with their meaning, as --help lists them.
inline std::vector<cli::ExitCode> exit_codes() {
  return {{kExitOk, "success"},
          {kExitRunFailed, "the run failed (a process crashed, records missing, a write failed)"},
          {kExitBadInput, "bad input (an option, a scenario or study file), before any work"},
          {kExitNotReady, "cefc wait-ready timed out"},
          {kExitAttack, "cefc run finished, results written, but a process counted attack events"},
          {kExitInterrupted, "stopped by SIGINT/SIGTERM; the results of what ran are written"}};
}

/// What a subcommand does once its options are parsed; returns the exit code. May
/// throw: main() turns std::invalid_argument into exit 2, any other std::exception
/// into exit 1, each with `cefc: <message>` on stderr (one line per line of the message:
/// a scenario with several mistakes lists each).
using Runner = std::function<int()>;

struct Command {
  CLI::App* app = nullptr;  ///< the subcommand, owned by the parent CLI::App
  Runner run;
};

/// `cefc sim SCENARIO.yaml --out DIR [--set key=value ...] [--no-figures] [--quiet]`
Command add_sim_command(CLI::App& app);

/// `cefc reproduce [--out DIR] [--no-figures] [--quiet]`
Command add_reproduce_command(CLI::App& app);

/// `cefc run SCENARIO.yaml --out DIR [--mode lockstep|realtime] [--set ...] [--domain D]
/// [--timeout S] [--no-figures]` (cmd_run.cpp)
Command add_run_command(CLI::App& app);

/// `cefc collect DIR [--records PATH ...] [--scenario FILE] [--set ...]` (cmd_collect.cpp)
Command add_collect_command(CLI::App& app);

/// `cefc wait-ready --domain D --robots N [--dds-config F] [--timeout S]` (cmd_wait_ready.cpp)
Command add_wait_ready_command(CLI::App& app);

/// `cefc study STUDY.yaml --out DIR [--jobs N] [--no-figures] [--quiet]` (cmd_study.cpp)
Command add_study_command(CLI::App& app);

/// `cefc keys init|robot|plant|supervisor|all|check ...` (cmd_keys.cpp, docs/security.md)
Command add_keys_command(CLI::App& app);

}  // namespace cefc::tools
