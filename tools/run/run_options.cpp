#include "tools/run/run_options.hpp"

#include <unistd.h>

#include <cmath>
#include <stdexcept>

#include <CLI/CLI.hpp>

#include "dds/config.hpp"
#include "io/results_dir.hpp"
#include "tools/run/launcher.hpp"

namespace cefc::tools::run {

void check_options(const RunOptions& o, const core::Scenario& sc, runtime::Mode mode, bool packet) {
  if (!(o.start_timeout_s > 0) || !std::isfinite(o.start_timeout_s)) {
    throw std::invalid_argument("--start-timeout = " + fmt(o.start_timeout_s) + " (must be finite and > 0)");
  }
  if (!(o.timeout_s >= 0) || !std::isfinite(o.timeout_s)) {
    throw std::invalid_argument("--timeout = " + fmt(o.timeout_s) + " (must be finite and >= 0; 0: no limit)");
  }
  if (o.domain_opt != nullptr && o.domain_opt->count() > 0 && (o.domain < 0 || o.domain > dds::kMaxDomainId)) {
    throw std::invalid_argument("--domain = " + std::to_string(o.domain) + " (allowed: 0.." +
                                std::to_string(dds::kMaxDomainId) + ")");
  }
  if (sc.record_every > 0) {
    // Rows on the control grid; each row is written twice (robot_<i>.csv, trajectory.csv).
    const double period = mode == runtime::Mode::kRealtime ? 1.0 / sc.realtime.control_hz : sc.dt;
    io::check_output_size(2.0 * std::ceil(sc.duration / period) / sc.record_every, sc.n(), o.force);
  }
  if (sc.reading == core::Reading::kExact) {
    throw std::invalid_argument("reading = \"exact\" is not supported by cefc run (allowed: delayed; the "
                                "exact reading solves the whole chain at one instant, which no set of "
                                "separate processes can; use cefc sim)");
  }
  if (supervision_from_string(o.supervise) == Supervision::kRestart && mode != runtime::Mode::kRealtime) {
    throw std::invalid_argument("--supervise restart needs --mode realtime (in lockstep the plant waits for "
                                "every robot's command each step, so a dead agent ends the run: a "
                                "deterministic experiment is not ridden out)");
  }
  if (o.max_restarts < 0 || o.max_restarts > 100) {
    throw std::invalid_argument("--max-restarts = " + std::to_string(o.max_restarts) + " (allowed: 0..100)");
  }
  if (o.net != "sample" && !packet) {
    throw std::invalid_argument("--net = \"" + o.net + "\" (allowed: sample, packet)");
  }
  if (!packet) return;
  if (mode != runtime::Mode::kRealtime) {
    throw std::invalid_argument("--net packet needs --mode realtime (the router delays and drops real "
                                "packets in wall time; lockstep has the sample-level model)");
  }
  if (!sc.network.windows.empty()) {
    throw std::invalid_argument("--net packet: network.windows are not supported by the packet router "
                                "(cefc-netem up has no window option); remove them or use --net sample");
  }
  if (::geteuid() != 0) {
    throw std::runtime_error("--net packet needs root: cefc-netem creates network namespaces and TUN "
                             "devices (run it with sudo)");
  }
  if (::access("/dev/net/tun", R_OK | W_OK) != 0) {
    throw std::runtime_error("--net packet needs /dev/net/tun (load the tun module; in a container, "
                             "pass the device through)");
  }
}

}  // namespace cefc::tools::run
