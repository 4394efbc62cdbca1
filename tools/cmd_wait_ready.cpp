// `cefc wait-ready --domain D --robots N [--dds-config FILE] [--timeout S] [--no-plant]`:
// waits until the plant (role plant, id 0) and agents 1..N of a run announced readiness
// over DDS (idl/ready.hpp: topic cefc_Ready, transient-local, so announcements made
// before this process started count). It is one participant of the run's domain (count it
// in the config's participants). Used by `cefc run` (tools/run/launcher.hpp) and by
// deploy/hosts/launch.sh on the plant's host, so several hosts need no readiness relay.
//
// Output: one line "ready: plant and agents 1..N after S s" on stdout. Exit 0 ready;
// 3 not ready within --timeout (stderr names who is missing); 2 bad options (one line);
// 130 interrupted (SIGINT/SIGTERM).
#include <chrono>
#include <cstdio>
#include <memory>
#include <string>
#include <thread>

#include "dds/config.hpp"
#include "dds/config_check.hpp"
#include "daemon/options.hpp"
#include "idl/ready.hpp"
#include "runtime/files.hpp"
#include "runtime/options.hpp"
#include "runtime/stop_signal.hpp"
#include "tools/commands.hpp"

namespace cefc::tools {
namespace {

struct WaitReadyOptions {
  int domain = -1;
  int robots = -1;
  std::string dds_config;
  double timeout_s = 30.0;
  bool no_plant = false;
};

std::string list(const std::vector<int>& ids) {
  std::string s;
  for (int i : ids) s += (s.empty() ? "" : ", ") + std::to_string(i);
  return s;
}

int wait_ready(const WaitReadyOptions& o) {
  if (o.domain < 0 || o.domain > dds::kMaxDomainId) {
    throw std::invalid_argument("--domain = " + std::to_string(o.domain) + " (allowed: 0.." +
                                std::to_string(dds::kMaxDomainId) + ")");
  }
  if (o.robots < 0) throw std::invalid_argument("--robots = " + std::to_string(o.robots) + " (must be >= 0)");
  if (!(o.timeout_s > 0)) throw std::invalid_argument("--timeout = " + std::to_string(o.timeout_s) + " (must be > 0)");
  const std::string xml = o.dds_config.empty() ? daemon::default_config_xml(o.domain, o.robots)
                                               : runtime::read_text_file(o.dds_config, "--dds-config");
  if (!o.dds_config.empty()) dds::check_config_xml(xml, "--dds-config", o.dds_config);
  runtime::install_stop_handlers();
  const auto t0 = std::chrono::steady_clock::now();
  dds::Participant participant(o.domain, xml);
  idl::ReadyWatch watch(participant, o.robots);
  for (;;) {
    watch.poll();
    const std::vector<int> missing = watch.missing_agents(o.robots);
    const bool plant = o.no_plant || watch.plant_ready();
    const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (missing.empty() && plant) {
      std::printf("ready: %sagents 1..%d after %.3f s\n", o.no_plant ? "" : "plant and ", o.robots, el);
      std::fflush(stdout);
      return kExitOk;
    }
    if (runtime::stop_requested()) return kExitInterrupted;
    if (el > o.timeout_s) {
      std::string who = plant ? "" : "plant";
      if (!missing.empty()) who += (who.empty() ? "" : "; ") + std::string("agents ") + list(missing);
      std::fprintf(stderr, "cefc wait-ready: not ready after %.3g s (domain %d): %s\n", o.timeout_s, o.domain,
                   who.c_str());
      return runtime::kExitStartTimeout;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

}  // namespace

Command add_wait_ready_command(CLI::App& app) {
  auto o = std::make_shared<WaitReadyOptions>();
  CLI::App* sub = app.add_subcommand(
      "wait-ready", "Wait until a run's plant and agents 1..N announced readiness over DDS (exit 0; 3 on timeout)");
  sub->add_option("--domain", o->domain, "DDS domain id of the run")->required();
  sub->add_option("--robots", o->robots, "N: agents 1..N must announce")->required();
  sub->add_option("--dds-config", o->dds_config, "Cyclone XML of this host (default: loopback, N + 2 participants)");
  sub->add_option("--timeout", o->timeout_s, "Seconds to wait");
  sub->add_flag("--no-plant", o->no_plant, "Wait for the agents only");
  return {sub, [o] { return wait_ready(*o); }};
}

}  // namespace cefc::tools
