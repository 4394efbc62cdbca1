// What every cefc program's command line shares (cefc, cefc-agent, cefc-plant, cefc-netem,
// cefc-dds-config), so that they read alike:
//   - the program's name in usage lines and in every error ("cefc-plant: ..."), never
//     argv[0]'s path;
//   - `--version`: "<name> <version> (<commit>)" (runtime/build_info.hpp);
//   - every option's default in --help (CLI11 captures it; an option whose default is
//     not a plain value says so in its text, e.g. "(default: the scenario's ...)");
//   - the program's exit codes at the foot of --help, of every subcommand's too;
//   - a parse error as one line "<name>: <what> (see <name> <subcommand> --help)", exit 2:
//     an unknown word names itself ("unknown command \"bogus\" (allowed: sim, run, ...)"),
//     and a subcommand given nothing it needs points to its own --help.
// The generated reference docs/reference/cli.md is these programs' --help texts
// (tests/cli/cli_reference.sh; a ctest checks it is current).
#pragma once

#include <CLI/CLI.hpp>

#include <optional>
#include <string>
#include <vector>

namespace cefc::cli {

/// One exit code of a program and what it means, for the foot of --help.
struct ExitCode {
  int code;
  const char* meaning;
};

/// Names app `name`, adds --version, makes every option added after this show its
/// default. Call before adding options and subcommands (they inherit the defaults).
void setup(CLI::App& app, const std::string& name);

/// Call after every option and subcommand is added: puts "Exit codes:" and one line per
/// code at the foot of app's --help and of every subcommand's, recursively, and shows a
/// required option as REQUIRED rather than with its (never used) initial value.
void finish(CLI::App& app, const std::vector<ExitCode>& codes);

/// Parses argv. Returns the exit code when the program should end now: 0 after --help
/// or --version (printed to stdout), 2 after a parse error (one line on stderr, see the
/// file comment); std::nullopt when the program should run.
std::optional<int> parse(CLI::App& app, int argc, const char* const* argv);

}  // namespace cefc::cli
