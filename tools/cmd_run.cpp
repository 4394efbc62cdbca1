// `cefc run SCENARIO.yaml --out DIR [--mode lockstep|realtime]`: the chain distributed,
// one process per robot over Cyclone DDS on loopback, results through the one writer
// (io/) in the same layout as `cefc sim`:
//
//   DIR/scenario.yaml     the scenario after --set, as every child reads it
//   DIR/dds.xml           make_config_xml: 127.0.0.1, no multicast, unicast peer
//   DIR/logs/<name>.log   each child's stdout and stderr; DIR/logs/pids.txt (name pid)
//   DIR/robot_<i>.csv     each process's own rows (plant: robot 0; agent i: robot i)
//   DIR/agent_<i>.json, DIR/plant.json   per-process counters
//   DIR/trajectory.csv, summary.json, figures/, report.md   merged, as `cefc sim`
//
//   DIR/launch.json      the launcher's record (tools/run/launch.hpp)
//
// Stages (tools/run/, plain data between them): plan.hpp (the processes, their configs,
// domain, enclaves, namespaces) -> launch.hpp (starts the plant + n agents and `cefc
// wait-ready`: readiness over DDS, no ready files; runs until the plant ends, progress of
// simulated time on stderr; stops everyone: SIGTERM, SIGKILL after 3 s) -> collect.hpp
// (the records -> one run, exactly what `cefc collect DIR` does) -> report.hpp (the
// results files, the final line, the exit code). Ctrl-C at any stage stops every child
// and still writes what was recorded. --mode is parsed once (runtime::Mode); `reading:
// exact` is rejected before any process starts (the agents run the delayed reading
// only: exit 2). Metrics, `steps`, events: tools/run/collect.hpp; lockstep `cefc run`
// and `cefc sim` give identical trajectories and metrics. The run is written into a temporary
// directory beside DIR and renamed into DIR at the end (io/results_dir.hpp): DIR holds
// the previous run or this one, never a mix; a trajectory estimated above
// io::kMaxTrajectoryBytes is refused before any process starts unless --force.
// summary.json "network" (io/results.hpp): with --net sample, network_summary of the
// scenario and the union of the agents' agent_<i>.json "network" counters (the links
// into each robot), the layout of `cefc sim`'s.
//
// --net packet (realtime, root; tools/run/packet_net.hpp): `cefc-netem up --robots n+1` (netem/README.md, "Packet
// router") gives robot r = 0..n the namespace cefc<RUN>_r<r>, a TUN and 10.213.<b>.<r+1>;
// the router applies the scenario's network section per directed link (--default,
// --link, --seed; windows are rejected: the router has none). The plant serves every
// robot and plays robot 0 (the reference), so it runs in robot 0's namespace; its poses
// and commands cross the router on 0->i / i->0, which are left unimpaired except 0->1,
// which is robot 0's state link and so also carries robot 1's poses (a deviation from
// "each robot its own plant": robot 1's pose loop is impaired like 0->1). Each process
// runs under `ip netns exec NS` with its own Cyclone XML (DIR/dds/r<r>.xml: its address,
// no multicast, peers = every robot's address). The children read the scenario WITHOUT
// its network section (the packets carry the impairment). Teardown in every path:
// children, then the router (SIGTERM: counters to DIR/router.json, namespaces removed),
// then `cefc-netem down --run RUN`.
//
// --supervise restart (realtime; tools/run/launcher.hpp): an agent that dies mid-run is
// started again (at most --max-restarts times, 0.5 s after it died); the dead
// incarnation's robot_<i>.csv / agent_<i>.json become robot_<i>.run<k>.csv /
// agent_<i>.run<k>.json and are merged; summary.json events count agent_restarts (a
// fault) and its process entry lists the earlier incarnations' exits. Default abort.
//
// --secure [KEYSTORE] (tools/secure_run.hpp, docs/security.md): every child gets its own
// config with DDS Security, DIR/dds/<enclave>.xml (plant, robot_<i>; supervisor.xml for
// cefc wait-ready), from KEYSTORE or a fresh temporary keystore; with --net packet the
// same files carry the namespace's address and peers (the router relays the encrypted
// datagrams as any others). Packet mode's summary.json network: the specs, "level":
// "packet", the router's per-link counters (every pair that exchanged packets) and its
// raw file.
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "io/results_dir.hpp"
#include "io/scenario_io.hpp"
#include "runtime/options.hpp"
#include "runtime/stop_signal.hpp"
#include "tools/commands.hpp"
#include "tools/run/collect.hpp"
#include "tools/run/launch.hpp"
#include "tools/run/packet_net.hpp"
#include "tools/run/plan.hpp"
#include "tools/run/report.hpp"
#include "tools/run/run_options.hpp"
#include "tools/scripts.hpp"
#include "tools/secure_run.hpp"

namespace cefc::tools {
namespace {

namespace fs = std::filesystem;
using run::RunOptions;

// The plan's inputs from the machine: the executables, a free domain, the router's
// layout (--net packet: `cefc-netem layout`, logs in DIR/logs).
run::PlanInputs plan_inputs(const RunOptions& o, const core::Scenario& sc, const fs::path& out, run::PacketNet& pnet) {
  run::PlanInputs in;
  in.out = out;
  std::error_code ec;
  fs::create_directories(out / "logs", ec);
  if (ec) throw std::runtime_error("cannot create " + (out / "logs").string() + ": " + ec.message());
  in.agent_exe = run::find_executable("cefc-agent", "agent_dds", "CEFC_AGENT");
  in.plant_exe = run::find_executable("cefc-plant", "plant", "CEFC_PLANT");
  in.self_exe = fs::read_symlink("/proc/self/exe", ec);
  in.domain = run::pick_domain(o.domain_opt != nullptr && o.domain_opt->count() > 0 ? o.domain : -1);
  if (o.net == "packet") {
    in.ip_exe = run::find_ip();
    in.layout = pnet.prepare(sc.n() + 1, out);
  }
  return in;
}

run::LaunchSettings launch_settings(const RunOptions& o, const core::Scenario& sc, const run::RunPlan& plan,
                                    const std::optional<SecureRun>& secure, run::Clock::time_point t0) {
  run::LaunchSettings s;
  s.start_timeout_s = o.start_timeout_s;
  s.timeout_s = o.timeout_s;
  s.stop_grace_s = o.stop_grace_s;
  s.progress = !o.quiet && (sc.record_every > 0 || plan.mode == runtime::Mode::kRealtime);
  s.supervision = run::supervision_from_string(o.supervise);
  s.max_restarts = o.max_restarts;
  if (secure) s.secure_text = secure->temporary() ? "temporary keystore" : secure->keystore().string();
  s.t0 = t0;
  return s;
}

int run_distributed(const RunOptions& o) {
  const auto t0 = run::Clock::now();
  const runtime::Mode mode = runtime::mode_from_string(o.mode_name);
  const core::Scenario sc = io::load_scenario(o.scenario, o.sets);
  sc.validate();
  run::check_options(o, sc, mode, o.net == "packet");

  io::ResultsDir results(o.out);  // an empty directory; a previous run is kept aside
  const fs::path out = results.path();
  runtime::install_stop_handlers();
  // Destroyed last: `cefc-netem down` after the launch stopped children and router.
  run::PacketNet pnet;
  std::optional<SecureRun> secure;
  if (o.secure) secure.emplace(o.keystore, sc.n());
  const run::RunPlan plan = run::plan_run(o, sc, plan_inputs(o, sc, out, pnet));
  run::write_plan_files(plan, secure ? &*secure : nullptr);
  run::launch_run(plan, sc, launch_settings(o, sc, plan, secure, t0), pnet, results.final_path());

  // Collect and report, whatever happened: the same code as `cefc collect DIR`.
  run::CollectedRun c = run::collect_run(sc, run::find_records({out}));
  c.info.wall_time_s = run::seconds_since(t0);
  c.info.final_dir = results.final_path();  // the figures' log and the pages name it
  const io::ResultsWritten w =
      run::report_run(out, c, o.no_figures ? std::nullopt : std::optional(plotter("plot_run.py")));
  results.commit();
  return run::finish_run("cefc run", c, results.final_path(), w, o.quiet);
}

}  // namespace

Command add_run_command(CLI::App& app) {
  auto o = std::make_shared<RunOptions>();
  CLI::App* sub = app.add_subcommand(
      "run", "Run a chain distributed: a plant process and one agent process per robot over Cyclone DDS "
             "on loopback; writes the same results directory as sim");
  sub->add_option("scenario", o->scenario, "Scenario YAML file (see scenarios/paper.yaml)")->required();
  sub->add_option("--out,-o", o->out, "Results directory (created; files in it are replaced)")->required();
  sub->add_option("--mode", o->mode_name, "lockstep (deterministic, equals cefc sim) or realtime")
      ->check(CLI::IsMember({"lockstep", "realtime"}));
  sub->add_option("--net", o->net,
                  "sample: the scenario's network section in each agent's receive path; packet "
                  "(realtime, root): every robot in its own network namespace behind cefc-netem, which "
                  "applies the network section to the real DDS packets")
      ->check(CLI::IsMember({"sample", "packet"}));
  sub->add_option("--set", o->sets,
                  "Override one scenario value, key.path=value with a YAML value; repeatable (default: none)")
      ->allow_extra_args(false)
      ->take_all();
  o->domain_opt = sub->add_option("--domain", o->domain,
                                  "DDS domain id (default: a free one in 20..89 derived from the pid)")
                      ->default_str("");
  sub->add_option("--timeout", o->timeout_s, "Stop everything after S seconds of wall time (0: no limit)");
  sub->add_option("--start-timeout", o->start_timeout_s,
                  "Seconds to wait until every agent has matched its neighbours");
  sub->add_flag("--no-figures", o->no_figures, "Do not run plot_run.py");
  sub->add_flag("--quiet,-q", o->quiet, "Print nothing but errors and warnings");
  sub->add_flag("--force", o->force, "Write a trajectory larger than 4 GB (refused otherwise)");
  sub->add_option("--supervise", o->supervise,
                  "abort: a failed process ends the run; restart (realtime): an agent that "
                  "dies mid-run is started again, its neighbours fall back meanwhile")
      ->check(CLI::IsMember({"abort", "restart"}));
  sub->add_option("--max-restarts", o->max_restarts, "With --supervise restart: restarts per agent");
  CLI::Option* secure = sub->add_option("--secure", o->keystore,
                                        "DDS Security: each process its own identity and permissions from "
                                        "KEYSTORE (cefc keys), or a fresh temporary keystore without a value "
                                        "(docs/security.md; default: a plain run)")
                            ->expected(0, 1);
  return {sub, [o, secure] {
            o->secure = secure->count() > 0;
            return run_distributed(*o);
          }};
}

}  // namespace cefc::tools
