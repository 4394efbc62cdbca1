// Ctrl-C for long runs: the first SIGINT or SIGTERM sets a flag that the run loop polls
// (the run stops at its next recorded step and its results are still written); the
// handler then reverts to the default, so a second signal ends the process at once.
#pragma once

namespace cefc::runtime {

/// Installs the handlers for SIGINT and SIGTERM. Idempotent.
void install_stop_handlers();

/// True once SIGINT or SIGTERM arrived.
bool stop_requested();

/// Installs `handler` for SIGTERM and SIGINT (sigaction, no SA_RESTART): the daemons' own
/// flag setters.
void on_stop_signals(void (*handler)(int));

}  // namespace cefc::runtime
