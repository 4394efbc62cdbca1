// What every cefc process shares about how it runs: the exit-code contract of
// cefc-agent, cefc-plant and `cefc run`, the time mode, and main()'s exception guard.
// No DDS and no third-party header here (the DDS daemons' options are daemon/options.hpp,
// every program's command line cli/program.hpp).
#pragma once

#include <cstdint>
#include <functional>
#include <string>

namespace cefc::runtime {

/// Process exit codes of cefc-agent and cefc-plant (the `cefc run` contract).
inline constexpr int kExitOk = 0;
inline constexpr int kExitError = 1;
inline constexpr int kExitBadInput = 2;
inline constexpr int kExitStartTimeout = 3;
inline constexpr int kExitCommandTimeout = 4;

enum class Mode : std::uint8_t { kLockstep, kRealtime };
/// "lockstep" | "realtime"; throws std::invalid_argument otherwise.
Mode mode_from_string(const std::string& name);
/// "lockstep" | "realtime".
const char* to_string(Mode mode);

/// "<program>: <prefix><line>" on stderr for every line of `what` (a message listing
/// several mistakes has one per line; blank lines are skipped).
void print_error(const std::string& program, const std::string& what, const std::string& prefix = "");

/// Runs body() and maps its exceptions to the exit-code contract: std::invalid_argument
/// -> "<program>: <what>" on stderr (print_error), kExitBadInput; any other
/// std::exception -> "<program>: error: <what>", kExitError. Otherwise body()'s own return value.
int run_guarded(const char* program, const std::function<int()>& body);

}  // namespace cefc::runtime
