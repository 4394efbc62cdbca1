// cefc-netem: the userspace TUN star router for real DDS traffic (see router.hpp,
// netns.hpp and netem/README.md, section "Packet router").
//   cefc-netem up --robots N [--run RUN] [--mtu M] [--default SPEC] [--link "i->j=SPEC"]...
//              [--seed S] [--counters FILE] [--log-packets FILE]
//   cefc-netem down --run RUN | --all
//   cefc-netem layout --robots N --run RUN     (prints names and addresses)
#include <signal.h>
#include <sys/prctl.h>
#include <sys/signalfd.h>
#include <unistd.h>

#include <cstdio>
#include <iostream>
#include <spdlog/spdlog.h>
#include <spdlog/sinks/stdout_color_sinks.h>

#include "cli/program.hpp"
#include "netem/router/netns.hpp"
#include "netem/router/router.hpp"

using namespace cefc::netem::router;

namespace {

int cmd_up(const Layout& layout, int mtu, const RouterOptions& opt) {
  auto log = spdlog::get("cefc-netem");
  // Block the termination signals first: they arrive through the signalfd, so set-up
  // and teardown are never interrupted half-way.
  sigset_t set;
  sigemptyset(&set);
  for (int s : {SIGTERM, SIGINT, SIGHUP, SIGQUIT}) sigaddset(&set, s);
  sigprocmask(SIG_BLOCK, &set, nullptr);
  const int sfd = signalfd(-1, &set, SFD_CLOEXEC);
  if (sfd < 0) throw std::runtime_error("signalfd failed");
  ::signal(SIGPIPE, SIG_IGN);
  // timerfd wake-ups are otherwise rounded up by the default 50 us timer slack.
  ::prctl(PR_SET_TIMERSLACK, 1UL, 0UL, 0UL, 0UL);

  NetnsSetup setup(layout, mtu);
  int signo = 0;
  {
    Router router(layout, setup.tun_fds(), opt);
    setup.state().status = "routing";
    write_state(setup.state());
    log->info("run {}: {} robots in {} (mtu {}), default spec \"{}\", seed {}", layout.run,
              layout.robots, layout.subnet(), mtu, opt.default_spec, opt.seed);
    for (int i = 0; i < layout.robots; ++i)
      log->info("robot {}: netns {} tun {} address {}", i, layout.netns(i), layout.tun(i),
                layout.address(i));
    signo = router.run(sfd);
    router.dump_counters();
    log->info("signal {}: counters written, tearing down", signo);
  }
  setup.teardown();
  ::close(sfd);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  auto log = spdlog::stderr_color_mt("cefc-netem");
  spdlog::set_pattern("[%H:%M:%S.%e] [%n] [%l] %v");
  CLI::App app{"cefc-netem: userspace TUN star router applying netem impairment per directed link"};
  cefc::cli::setup(app, "cefc-netem");
  app.require_subcommand(1);

  int robots = 0, mtu = kDefaultMtu;
  std::string run;
  RouterOptions opt;
  std::vector<std::string> link_args;
  auto* up = app.add_subcommand("up", "create namespaces and TUNs, then route until SIGTERM/SIGINT");
  up->add_option("--robots", robots, "number of robots (namespaces), 2..253")->required();
  up->add_option("--run", run, "run id, 1-6 chars of [0-9a-z] (default: 6 random hex)");
  up->add_option("--mtu", mtu, "TUN MTU [B] (65000: no fragmentation of Cyclone's 14720 B)");
  up->add_option("--default", opt.default_spec, "tc netem spec for every link (default: none, no impairment)");
  up->add_option("--link", link_args, "\"i->j=SPEC\" override for directed link i->j (repeatable; default: none)");
  up->add_option("--seed", opt.seed, "seed of every link's stream");
  up->add_option("--counters", opt.counters_path, "per-link counters JSON (periodic and at exit) (default: none)");
  up->add_option("--counters-interval", opt.counters_interval_s, "[s] between dumps");
  up->add_option("--log-packets", opt.log_packets_path, "one line per decision (default: none)");
  up->add_option("--max-queued", opt.max_queued, "router heap cap [packets]");

  std::string down_run_id;
  bool all = false;
  auto* down = app.add_subcommand("down", "remove a run's namespaces (idempotent)");
  down->add_option("--run", down_run_id, "run id (default: none; or --all)");
  down->add_flag("--all", all, "every cefc*_r* namespace and state file");

  auto* layout_cmd = app.add_subcommand("layout", "print a run's names and addresses");
  layout_cmd->add_option("--robots", robots, "number of robots (namespaces), 2..253")->required();
  layout_cmd->add_option("--run", run, "run id, 1-6 chars of [0-9a-z]")->required();
  cefc::cli::finish(app, {{0, "done (up: routed until SIGTERM/SIGINT, then tore down)"},
                          {1, "an error (not root, a namespace or TUN could not be made)"},
                          {2, "bad input (an option, a netem spec, a link)"}});
  if (const auto rc = cefc::cli::parse(app, argc, argv)) return *rc;
  try {
    if (*down) {
      if (all == !down_run_id.empty())
        throw std::invalid_argument("down: give exactly one of --run RUN or --all");
      const int n = all ? down_all() : down_run(down_run_id);
      log->info("removed {} namespace(s)", n);
      return 0;
    }
    if (run.empty()) run = random_run_id();
    const Layout layout(run, robots);
    if (*layout_cmd) {
      std::cout << "subnet " << layout.subnet() << "\n";
      for (int i = 0; i < robots; ++i)
        std::cout << i << " " << layout.netns(i) << " " << layout.tun(i) << " "
                  << layout.address(i) << "\n";
      return 0;
    }
    for (const auto& a : link_args) {
      const auto eq = a.find('=');
      if (eq == std::string::npos)
        throw std::invalid_argument("--link \"" + a + "\": expected \"i->j=SPEC\"");
      const std::string key = a.substr(0, eq);
      parse_any_link_key(key, robots);
      opt.links[key] = a.substr(eq + 1);
    }
    if (geteuid() != 0) throw std::runtime_error("up needs root (namespaces and TUN devices)");
    return cmd_up(layout, mtu, opt);
  } catch (const std::invalid_argument& e) {
    log->error("{}", e.what());
    return 2;
  } catch (const std::exception& e) {
    log->error("{}", e.what());
    return 1;
  }
}
