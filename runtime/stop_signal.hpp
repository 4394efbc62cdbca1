// The process's one stop request. SIGINT and SIGTERM (once install_stop_handlers ran)
// and request_stop() set it; every run loop polls it (cefc sim/run/study stop at their
// next step and still write what they recorded; the daemons leave their loops and flush).
// The flag is a lock-free std::atomic<bool>, so setting it from a signal handler is safe.
#pragma once

#include <atomic>
#include <cstdint>

namespace cefc::runtime {

/// What a second SIGINT/SIGTERM does.
enum class SecondSignal : std::uint8_t {
  kDefaultAction,  ///< the handler resets to the default: a second signal ends the process now
  kStopAgain,      ///< every signal only sets the flag (the daemons: their supervisor escalates)
};

/// Installs the handlers for SIGINT and SIGTERM (sigaction, no SA_RESTART). Idempotent.
void install_stop_handlers(SecondSignal second = SecondSignal::kDefaultAction);

/// True once a stop was requested (a signal or request_stop()).
bool stop_requested() noexcept;

/// Requests a stop, as a signal would.
void request_stop() noexcept;

/// The flag itself, for loops that take a `const std::atomic<bool>&`.
const std::atomic<bool>& stop_flag() noexcept;

}  // namespace cefc::runtime
