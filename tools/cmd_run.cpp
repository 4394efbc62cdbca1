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
// Stages (tools/run/): launcher.hpp starts the plant + n agents and `cefc wait-ready`
// (readiness over DDS, no ready files), runs until the plant ends (progress of simulated
// time on stderr), stops everyone (SIGTERM, SIGKILL after 3 s); merge.hpp merges the
// processes' own rows and writes. Ctrl-C at any stage stops every child and still writes
// what was recorded. --mode is parsed once (runtime::Mode); `reading: exact` is rejected
// before any process starts (the agents run the delayed reading only: exit 2).
//
// Metrics are on TRUE errors whenever a network is configured (a network section, or
// --net packet): e_i recomputed from the merged rows' positions (core::with_true_error), as
// `cefc sim` does, so lockstep `cefc run` and `cefc sim` give identical metrics.
// Safety events (io/run_events.hpp): every process's counters (plant.json "safety"
// "events"; agent_<i>.json hold_periods, tail_periods, law_nonfinite, pose_nonfinite,
// foreign_samples, the neighbours' dropped_* and any "events" object, every numeric key)
// go to summary.json "events" per process and in totals; a run with an event of an
// attack kind is not converged and exits kExitAttack (tools/commands.hpp).
// `steps`: control steps completed (lockstep: the plant's steps of dt; realtime: its
// control ticks, period 1/realtime.control_hz). The run is written into a temporary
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
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "dds/config.hpp"
#include "io/network_summary.hpp"
#include "tools/secure_run.hpp"
#include "io/results.hpp"
#include "io/results_dir.hpp"
#include "io/run_events.hpp"
#include "io/scenario_io.hpp"
#include "runtime/options.hpp"
#include "runtime/stop_signal.hpp"
#include "tools/commands.hpp"
#include "tools/run/launcher.hpp"
#include "tools/run/merge.hpp"
#include "tools/run/process_counters.hpp"
#include "tools/run/run_options.hpp"
#include "tools/run/packet_net.hpp"
#include "tools/scripts.hpp"

namespace cefc::tools {
namespace {

namespace fs = std::filesystem;
using run::fmt;
using run::seconds_since;
using run::RunOptions;
using run::check_options;
using run::process_json;
using run::process_events;

// Counts the rows of a growing CSV incrementally (newlines after the header).
class RowCounter {
 public:
  explicit RowCounter(fs::path file) : file_(std::move(file)) {}
  std::int64_t rows() {
    std::FILE* f = std::fopen(file_.c_str(), "rb");
    if (f == nullptr) return 0;
    if (std::fseek(f, offset_, SEEK_SET) == 0) {
      char buf[65536];
      size_t got = 0;
      while ((got = std::fread(buf, 1, sizeof buf, f)) > 0) {
        lines_ += std::count(buf, buf + got, '\n');
        offset_ += static_cast<long>(got);
      }
    }
    std::fclose(f);
    return lines_ > 0 ? lines_ - 1 : 0;
  }

 private:
  fs::path file_;
  long offset_ = 0;
  std::int64_t lines_ = 0;
};

// Per robot 0..n (robot 0: the plant): how its process is started. The one place a
// launcher option adds per-process configuration (--net packet: a namespace prefix and
// an own Cyclone XML; a security option would add its own XML here the same way).
struct ChildLayout {
  std::vector<fs::path> dds_config;
  std::vector<std::vector<std::string>> prefix;
};


// Checks everything that needs no process, so bad input exits 2 before anything starts.


int run_distributed(const RunOptions& o) {
  const auto t0 = run::Clock::now();
  const runtime::Mode mode = runtime::mode_from_string(o.mode_name);
  const bool realtime = mode == runtime::Mode::kRealtime;
  const bool packet = o.net == "packet";
  const core::Scenario sc = io::load_scenario(o.scenario, o.sets);
  sc.validate();
  check_options(o, sc, mode, packet);
  const int n = sc.n();

  io::ResultsDir results(o.out);  // an empty directory; a previous run is kept aside
  const fs::path out = results.path();
  const fs::path logs = out / "logs";
  std::error_code ec;
  fs::create_directories(logs, ec);
  if (ec) throw std::runtime_error("cannot create " + logs.string() + ": " + ec.message());

  const fs::path agent_exe = run::find_executable("cefc-agent", "agent", "CEFC_AGENT");
  const fs::path plant_exe = run::find_executable("cefc-plant", "plant", "CEFC_PLANT");
  const fs::path self_exe = fs::read_symlink("/proc/self/exe", ec);

  // One scenario file for every child: the loaded one, overrides applied (exact round
  // trip, io/scenario_io.hpp). In packet mode without its network section: the packets
  // carry the impairment, so the agents' sample-level model is off.
  core::Scenario child_sc = sc;
  if (packet) child_sc.network = core::NetworkSection{};
  const fs::path scenario_file = out / "scenario.yaml";
  {
    std::ofstream f(scenario_file);
    f << io::scenario_to_yaml(child_sc);
    if (!f) throw std::runtime_error("cannot write " + scenario_file.string());
  }
  const int domain = run::pick_domain(o.domain_opt != nullptr && o.domain_opt->count() > 0 ? o.domain : -1);
  dds::ConfigOptions cfg;
  cfg.domain_id = domain;
  cfg.participants = std::min(n + 2, dds::kMaxParticipantIndex);  // plant + n agents + cefc wait-ready
  const fs::path dds_xml = out / "dds.xml";
  dds::write_config_file(dds_xml.string(), cfg);

  runtime::install_stop_handlers();
  // Destroyed in reverse order: the children first (launcher), then the router
  // (net_sup), then `cefc-netem down` (pnet), whatever way this function is left.
  run::PacketNet pnet;
  runtime::ProcessSupervisor net_sup;
  ChildLayout layout{std::vector<fs::path>(static_cast<size_t>(n) + 1, dds_xml),
                     std::vector<std::vector<std::string>>(static_cast<size_t>(n) + 1)};
  // --secure: every process its own identity and permissions (tools/secure_run.hpp);
  // `cefc wait-ready` reads as the supervisor. --net packet: each process its
  // namespace's address and peers (plain DIR/dds/r<r>.xml, or secure, same options).
  std::optional<SecureRun> secure;
  if (o.secure) secure.emplace(o.keystore, n);
  if (packet) {
    pnet.start(sc, out, net_sup);
    const fs::path ip = run::find_ip();
    for (int r = 0; r <= n; ++r) {
      layout.prefix[static_cast<size_t>(r)] = {ip.string(), "netns", "exec", pnet.netns[static_cast<size_t>(r)]};
    }
  }
  auto config_of = [&](int r) { return packet ? pnet.child_config(cfg, r) : cfg; };
  for (int r = 0; r <= n; ++r) {
    fs::path& xml = layout.dds_config[static_cast<size_t>(r)];
    if (secure) {
      xml = secure->write_config(config_of(r), SecureRun::enclave_of_robot(r), out / "dds");
    } else if (packet) {
      fs::create_directories(out / "dds", ec);
      std::string file = "r";  // (not "r" + to_string: GCC 12 -Wrestrict false positive)
      file += std::to_string(r);
      xml = out / "dds" / (file + ".xml");
      dds::write_config_file(xml.string(), config_of(r));
    }
  }
  const fs::path waiter_xml = secure ? secure->write_config(config_of(0), "supervisor", out / "dds")
                                     : layout.dds_config[0];
  auto child_argv = [&](int robot, const fs::path& exe) {
    std::vector<std::string> argv = layout.prefix[static_cast<size_t>(robot)];
    argv.insert(argv.end(), {exe.string(), "--scenario", scenario_file.string(), "--out", out.string(), "--mode",
                             runtime::to_string(mode), "--domain", std::to_string(domain), "--dds-config",
                             layout.dds_config[static_cast<size_t>(robot)].string()});
    return argv;
  };

  run::LaunchOptions lo;
  lo.start_timeout_s = o.start_timeout_s;
  lo.timeout_s = o.timeout_s;
  lo.stop_grace_s = o.stop_grace_s;
  lo.progress = !o.quiet && (sc.record_every > 0 || realtime);
  lo.total_s = static_cast<double>(sc.steps()) * sc.dt;
  lo.t0 = t0;
  lo.supervision = run::supervision_from_string(o.supervise);
  lo.max_restarts = o.max_restarts;
  // A restarted agent starts its files afresh: the dead incarnation's rows and counters
  // move to robot_<i>.run<k>.csv / agent_<i>.run<k>.json (merged with the rest).
  lo.before_restart = [&out](const runtime::Child& ch, int k) {
    const std::string robot = ch.name.substr(ch.name.find('_') + 1);
    for (const std::string& from : {"robot_" + robot + ".csv", ch.name + ".json"}) {
      const std::string to = run::incarnation_file(from, k);
      std::error_code e;
      if (fs::exists(out / from, e)) fs::rename(out / from, out / to, e);
    }
  };
  run::Launcher launcher(lo);
  {
    std::vector<std::string> argv = child_argv(0, plant_exe);
    argv.insert(argv.end(), {"--robots", "all", "--start-timeout-ms",
                             std::to_string(static_cast<long>(o.start_timeout_s * 1000.0) + 5000)});
    launcher.spawn("plant", argv, logs / "plant.log");
  }
  for (int i = 1; i <= n; ++i) {
    std::vector<std::string> argv = child_argv(i, agent_exe);
    argv.insert(argv.end(), {"--id", std::to_string(i)});
    launcher.spawn("agent_" + std::to_string(i), argv, logs / ("agent_" + std::to_string(i) + ".log"),
                   /*restartable=*/true);
  }
  {  // readiness over DDS: `cefc wait-ready` where the plant is (robot 0's namespace)
    std::vector<std::string> argv = layout.prefix[0];
    argv.insert(argv.end(), {self_exe.string(), "wait-ready", "--domain", std::to_string(domain), "--robots",
                             std::to_string(n), "--dds-config", waiter_xml.string(), "--timeout",
                             fmt(o.start_timeout_s, 6)});
    launcher.spawn_ready_waiter(argv, logs / "wait_ready.log");
  }
  if (packet) launcher.watch(net_sup, "cefc-netem (the packet router)", logs / "router.log");
  launcher.write_pids(logs / "pids.txt");

  // Realtime rows are recorded on the agents' control grid, lockstep rows on dt.
  const double dt_rec = (realtime ? 1.0 / sc.realtime.control_hz : sc.dt) * std::max(sc.record_every, 1);
  // Simulated time: the plant's recorded rows in lockstep; the wall clock in realtime.
  RowCounter plant_rows(out / "robot_0.csv");
  run::LaunchOutcome st = launcher.run([&](double wall_s) {
    return realtime ? wall_s : static_cast<double>(plant_rows.rows()) * dt_rec;
  });
  launcher.stop();
  // Then the router (SIGTERM: it writes its counters and removes the namespaces), then
  // `cefc-netem down` for whatever a crashed router left.
  std::optional<nlohmann::json> router_counters;
  if (packet) {
    if (net_sup.child(0).running()) net_sup.stop(0, std::chrono::milliseconds(10000));
    pnet.down();
    router_counters = run::read_json(out / "router.json");
    const runtime::ChildExit rx = net_sup.child(0).exit.value_or(runtime::ChildExit{});
    if (!rx.ok() && !st.failed && !st.interrupted) {
      st.failed = true;
      st.error = "cefc-netem did not exit cleanly (" + rx.describe() + "; see " + (logs / "router.log").string() + ")";
    }
  }
  if (runtime::stop_requested()) st.interrupted = true;

  // Merge and write, whatever happened.
  run::Merged merged = run::merge_rows(out, n);
  run::write_trajectory(out, merged);
  // Realtime without a network keeps the robots' own e: rows of neighbours are up to one
  // control period apart in time there, and that skew (v * 20 ms) would count as error.
  const bool true_errors = !sc.network.empty() || packet;
  const std::optional<core::Metrics> metrics = run::metrics_of(sc, dt_rec, true_errors, merged);

  nlohmann::json procs = nlohmann::json::array();
  std::int64_t plant_steps = -1;
  std::map<std::string, io::EventCounts> events;
  std::int64_t law_nonfinite = 0;
  const runtime::ProcessSupervisor& sup = launcher.children();
  for (size_t c = 0; c < sup.children().size(); ++c) {
    const runtime::Child& ch = sup.child(c);
    nlohmann::json p = process_json(ch, out);
    const bool is_plant = c == run::Launcher::kPlant;
    const auto j = run::read_json(out / (is_plant ? std::string("plant.json") : ch.name + ".json"));
    p["counters"] = j ? *j : nlohmann::json(nullptr);
    if (j && (is_plant || ch.name.rfind("agent_", 0) == 0)) {
      events[ch.name] = process_events(*j, is_plant);
    }
    // A restarted agent: its earlier incarnations' counters (when they lived to write
    // them) and the restarts themselves (a fault).
    for (size_t k = 1; k <= ch.earlier.size(); ++k) {
      if (const auto e = run::read_json(out / run::incarnation_file(ch.name + ".json", static_cast<int>(k)))) {
        for (const auto& [kind, count] : process_events(*e, false)) events[ch.name][kind] += count;
      }
    }
    if (!ch.earlier.empty()) {
      events[ch.name][io::event_key(io::EventKind::kAgentRestarts)] = static_cast<std::int64_t>(ch.earlier.size());
      nlohmann::json earlier = nlohmann::json::array();
      for (const auto& x : ch.earlier) earlier.push_back(x.describe());
      p["earlier_incarnations"] = earlier;
    }
    if (!is_plant && events.count(ch.name) > 0) law_nonfinite += events[ch.name]["law_nonfinite"];
    if (is_plant && j && j->is_object()) {
      for (const char* key : {"steps", "steps_completed", "ticks"}) {
        if (j->contains(key) && (*j)[key].is_number_integer()) {
          plant_steps = (*j)[key].get<std::int64_t>();
          break;
        }
      }
    }
    // Stopped at our request: a clean exit (0) is expected; a SIGKILL after the grace
    // period means it did not stop by itself.
    if (ch.exit && !ch.exit->ok() && !st.failed && !st.interrupted) {
      st.failed = true;
      st.error = ch.name + " did not exit cleanly (" + ch.exit->describe() + "; see " + ch.log.string() + ")";
    }
    procs.push_back(std::move(p));
  }
  for (const auto& ch : net_sup.children()) procs.push_back(process_json(ch, out));
  if (!merged.problems.empty() && !st.failed && !st.interrupted) {
    st.failed = true;
    st.error = "records incomplete: " + merged.problems.front();
  }

  // Paths in the error name where the files will be once committed.
  for (size_t at = 0; (at = st.error.find(out.string(), at)) != std::string::npos;) {
    st.error.replace(at, out.string().size(), results.final_path().string());
    at += results.final_path().string().size();
  }

  io::RunInfo info;
  info.command = "run";
  info.wall_time_s = seconds_since(t0);
  info.interrupted = st.interrupted;
  const std::int64_t steps_recorded = merged.recorded_steps * std::max(sc.record_every, 1);
  // The plant counts its own periods; in realtime they are 1/plant_hz, the control
  // steps every plant_hz / control_hz of them.
  const std::int64_t ratio =
      realtime ? std::max<std::int64_t>(1, std::llround(sc.realtime.plant_hz / sc.realtime.control_hz)) : 1;
  const std::int64_t control_steps = plant_steps >= 0 ? plant_steps / ratio : steps_recorded;
  info.steps_completed = control_steps;
  info.control_period_s = realtime ? 1.0 / sc.realtime.control_hz : sc.dt;
  info.nonfinite_steps = law_nonfinite;
  info.events = io::events_json(events);
  const std::int64_t attacks = io::attack_events(info.events);
  const double steps_run = static_cast<double>(plant_steps >= 0 ? plant_steps : steps_recorded);
  if (packet) {
    // Packet level: the router's counters per directed link (packets in = sent; every
    // pair that exchanged packets, DDS discovery between non-neighbours included), the
    // scenario's specs as given to the router, and the router's whole counters file.
    nlohmann::json net = io::network_summary(sc, router_counters ? run::router_link_counters(*router_counters)
                                                                 : std::map<std::string, netem::LinkCounters>{});
    net["level"] = "packet";
    net["run"] = pnet.run;
    net["netns"] = pnet.netns;
    net["addresses"] = pnet.address;
    net["plant_links_unimpaired"] = "0->i (i >= 2) and i->0: the plant's poses and commands";
    net["router"] = router_counters ? *router_counters : nlohmann::json(nullptr);
    info.network = std::move(net);
  } else if (!sc.network.empty()) {
    // The sample-level model ran in the agents' receive paths: the union of their links
    // (i-1 -> i, i+1 -> i) is exactly the simulator's set, same layout as `cefc sim`'s.
    info.network = io::network_summary(sc, run::agent_link_counters(out, n));
  }
  info.extra["distributed"] = {
      {"mode", runtime::to_string(mode)},
      {"net", o.net},
      {"domain", domain},
      {"dds_config", secure ? std::string("dds") : dds_xml.lexically_relative(out).string()},
      {"secure", secure ? nlohmann::json(secure->temporary() ? "temporary keystore"
                                                             : secure->keystore().string())
                        : nlohmann::json(false)},
      {"processes", procs},
      {"readiness", "dds"},
      {"supervise", run::to_string(lo.supervision)},
      {"start_to_ready_s", st.ready_s >= 0 ? nlohmann::json(st.ready_s) : nlohmann::json(nullptr)},
      {"run_s", st.run_s},
      {"steps_per_s", st.run_s > 0 ? steps_run / st.run_s : 0.0},
      {"rows", merged.rows.size()},
      // The metrics are computed from the merged rows, on this grid (the recorded steps).
      {"metrics_dt_s", dt_rec},
      // e recomputed from the rows' positions (true errors); V, q, E are the robots' own.
      {"metrics_true_errors", true_errors},
      {"problems", merged.problems},
      {"error", st.error.empty() ? nlohmann::json(nullptr) : nlohmann::json(st.error)}};
  const bool figures = !o.no_figures && !merged.rows.empty();
  const std::string figs =
      io::write_results(out, sc, metrics, info, figures ? std::optional(plotter("plot_run.py")) : std::nullopt);

  if (st.failed) std::fprintf(stderr, "cefc run: %s\n", st.error.c_str());
  if (!o.quiet) {
    std::string p = "cefc run: " + std::string(core::to_string(sc.law.kind)) + " law, n = " + std::to_string(n) +
                    ", " + runtime::to_string(mode) + " over DDS (domain " + std::to_string(domain) + ", " +
                    std::to_string(n + 1) + " processes): ";
    p += st.ready_s >= 0 ? "ready in " + fmt(st.ready_s, 3) + " s, " : "";
    p += fmt(steps_run, 6) + " steps in " + fmt(st.run_s, 3) + " s";
    if (st.run_s > 0 && !realtime) p += " (" + fmt(steps_run / st.run_s, 4) + " steps/s)";
    p += ", " + fmt(info.wall_time_s, 3) + " s wall. ";
    if (st.interrupted) p += "Interrupted. ";
    if (metrics) {
      const core::Metrics& m = *metrics;
      p += m.formation_time_s ? "Formation completed at t = " + fmt(*m.formation_time_s) + " s; "
                              : "Formation never completed (threshold " + fmt(sc.threshold) + " m); ";
      p += "leader IAE " + fmt(m.leader_iae) + " m s; converged: " + (m.converged ? "yes" : "no") + ".";
    }
    std::printf("%s\nResults in %s (trajectory.csv, summary.json, report.md, %s, logs/).\n", p.c_str(),
                results.final_path().string().c_str(), figs.c_str());
  }
  results.commit();
  if (attacks > 0) {
    std::fprintf(stderr, "cefc run: %lld safety event(s) of attack kinds (summary.json events): not converged\n",
                 static_cast<long long>(attacks));
  }
  if (st.failed) return kExitRunFailed;
  if (st.interrupted) return kExitInterrupted;
  return attacks > 0 ? kExitAttack : kExitOk;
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
                  "sample: the scenario's network section in each agent's receive path (default); packet "
                  "(realtime, root): every robot in its own network namespace behind cefc-netem, which "
                  "applies the network section to the real DDS packets")
      ->check(CLI::IsMember({"sample", "packet"}));
  sub->add_option("--set", o->sets,
                  "Override one scenario value, key.path=value with a YAML value; repeatable")
      ->allow_extra_args(false)
      ->take_all();
  o->domain_opt = sub->add_option("--domain", o->domain,
                  "DDS domain id (default: a free one in 20..89 derived from the pid)");
  sub->add_option("--timeout", o->timeout_s, "Stop everything after S seconds of wall time (0: no limit)");
  sub->add_option("--start-timeout", o->start_timeout_s,
                  "Seconds to wait until every agent has matched its neighbours (default 30)");
  sub->add_flag("--no-figures", o->no_figures, "Do not run plot_run.py");
  sub->add_flag("--quiet,-q", o->quiet, "Print nothing but errors and warnings");
  sub->add_flag("--force", o->force, "Write a trajectory larger than 4 GB (refused otherwise)");
  sub->add_option("--supervise", o->supervise,
                  "abort (default): a failed process ends the run; restart (realtime): an agent that "
                  "dies mid-run is started again, its neighbours fall back meanwhile")
      ->check(CLI::IsMember({"abort", "restart"}));
  sub->add_option("--max-restarts", o->max_restarts, "With --supervise restart: restarts per agent (default 3)");
  CLI::Option* secure = sub->add_option("--secure", o->keystore,
                                        "DDS Security: each process its own identity and permissions from "
                                        "KEYSTORE (cefc keys), or a fresh temporary keystore without a value "
                                        "(docs/security.md)")
                            ->expected(0, 1);
  return {sub, [o, secure] {
            o->secure = secure->count() > 0;
            return run_distributed(*o);
          }};
}

}  // namespace cefc::tools
