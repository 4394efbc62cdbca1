// `cefc sim SCENARIO.yaml --out DIR`: the whole chain in this process (sim/), results
// through the one writer (io/): DIR/trajectory.csv, summary.json, figures/, report.md.
// Results are written to a temporary directory and renamed into DIR at the end (io/results_dir.hpp:
// DIR holds the previous run or this one, never a mix); a trajectory
// above io::kMaxTrajectoryBytes is refused before any work unless --force.
// summary.json "events": process "sim" with hold_periods, tail_periods (neighbour
// fallback, robot-steps) and law_nonfinite (io/run_events.hpp: all of fault kinds).
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/metrics.hpp"
#include "io/network_summary.hpp"
#include "io/law_text.hpp"
#include "io/results.hpp"
#include "runtime/format.hpp"
#include "io/results_dir.hpp"
#include "io/run_events.hpp"
#include "io/scenario_io.hpp"
#include "io/trajectory_csv.hpp"
#include "sim/netem_network.hpp"
#include "sim/simulator.hpp"
#include "tools/scripts.hpp"
#include "tools/commands.hpp"
#include "tools/study.hpp"
#include "runtime/stop_signal.hpp"

namespace cefc::tools {
namespace {

namespace fs = std::filesystem;

struct SimOptions {
  std::string scenario;
  std::string out;
  std::vector<std::string> sets;
  bool no_figures = false;
  bool quiet = false;
  bool force = false;
  bool check = false;
};

/// Thrown out of the simulator's loop by the sink when a stop was requested.
struct Interrupted {
  std::int64_t k = 0;  // the step that did not run; steps 0..k-1 did
};

// Writes every recorded step's rows (robot 0 first) and, when every step is recorded,
// accumulates the metrics too, so an interrupted run still reports what it did.
class CsvSink final : public sim::StepSink {
 public:
  CsvSink(const fs::path& file, const core::Scenario& sc)
      : csv_(file), partial_(sc.n(), sc.dt, sc.threshold), every_step_(sc.record_every == 1) {}

  void on_step(const sim::StepView& s) override {
    if (runtime::stop_requested()) throw Interrupted{s.k};
    for (int i = 0; i <= s.n; ++i) csv_.write_row(s.t, i, s.poses[i], s.v_applied[i], s.law[i]);
    if (every_step_) partial_.add(s.k, s.law);
  }
  void flush() { csv_.flush(); }
  std::optional<core::Metrics> partial_metrics(std::int64_t steps) const {
    if (!every_step_ || steps <= 0) return std::nullopt;
    return partial_.finish();
  }

 private:
  io::TrajectoryCsvWriter csv_;
  core::MetricsAccumulator partial_;
  bool every_step_;
};

std::string fmt(double v, int precision = 4) { return runtime::format_g(v, precision); }

std::string law_text(const core::LawParams& law) {
  return std::string(core::to_string(law.kind)) + " law (" + io::law_gains(law) + ")";
}

int run_sim(const SimOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  const core::Scenario sc = io::load_scenario(o.scenario, o.sets);
  if (o.check) {  // the launchers' pre-check: the same errors, and n for the inventory
    std::printf("%s: valid: n = %d robots, %lld steps of dt = %s s\n", o.scenario.c_str(), sc.n(),
                static_cast<long long>(sc.steps()), fmt(sc.dt).c_str());
    return kExitOk;
  }
  if (o.out.empty()) throw std::invalid_argument("sim: --out DIR is required (except with --check)");
  sim::Simulator simulator(sc);
  const auto network = sim::make_sample_network(sc);  // nullptr: no network section
  if (sc.record_every > 0) {
    io::check_output_size(static_cast<double>(sc.steps()) / sc.record_every, sc.n(), o.force);
  }
  io::ResultsDir results(o.out);
  const fs::path out = results.path();

  runtime::install_stop_handlers();
  io::RunInfo info;
  info.command = "sim";
  info.final_dir = results.final_path();
  std::optional<core::Metrics> metrics;
  {
    CsvSink sink(out / "trajectory.csv", sc);
    try {
      const sim::RunResult r = simulator.run(sc.record_every > 0 ? &sink : nullptr, network.get());
      metrics = r.metrics;
      info.nonfinite_steps = r.nonfinite_steps;
      info.events = io::events_json(
          {{"sim", {{io::event_key(io::EventKind::kHoldPeriods), r.hold_steps},
                    {io::event_key(io::EventKind::kTailPeriods), r.tail_steps},
                    {io::event_key(io::EventKind::kLawNonfinite), r.nonfinite_steps}}}});
    } catch (const Interrupted& stop) {
      info.interrupted = true;
      info.steps_completed = stop.k;
      metrics = sink.partial_metrics(stop.k);
    }
    sink.flush();
  }
  info.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (network) info.network = io::network_summary(sc, network->counters());
  const io::ResultsWritten written = io::write_results(
      out, sc, metrics, info, o.no_figures ? std::nullopt : std::optional(plotter("plot_run.py")));
  results.commit();

  if (!o.quiet) {
    std::string p = "cefc sim: " + law_text(sc.law) + ", n = " + std::to_string(sc.n()) + ", " +
                    core::to_string(sc.reading) + " reading, " + std::to_string(sc.steps()) +
                    " steps of dt = " + fmt(sc.dt) + " s in " + fmt(info.wall_time_s, 3) + " s wall. ";
    if (info.interrupted) {
      p += "Interrupted after " + std::to_string(info.steps_completed) + " steps. ";
    }
    p += io::result_sentence(sc, metrics, info);
    std::printf("%s\nResults in %s (trajectory.csv, summary.json, report.md, %s).\n", p.c_str(),
                results.final_path().string().c_str(), written.figures.c_str());
  }
  if (info.interrupted) return kExitInterrupted;
  if (written.figures_failed) {
    std::fprintf(stderr, "cefc sim: figures were asked for and not made: exit %d (--no-figures to skip them)\n",
                 kExitRunFailed);
    return kExitRunFailed;
  }
  return kExitOk;
}

}  // namespace

Command add_sim_command(CLI::App& app) {
  auto o = std::make_shared<SimOptions>();
  CLI::App* sub = app.add_subcommand("sim", "Simulate a whole chain in this process and write a results directory");
  sub->add_option("scenario", o->scenario, "Scenario YAML file (see scenarios/paper.yaml)")->required();
  sub->add_option("--out,-o", o->out, "Results directory (created; files in it are replaced); required but with --check");
  sub->add_option("--set", o->sets,
                  "Override one scenario value, key.path=value with a YAML value "
                  "(law.q=10, reading=exact, formation[0].psi=0); repeatable (default: none)")
      ->allow_extra_args(false)
      ->take_all();
  sub->add_flag("--check", o->check, "Load and check the scenario, print its n and steps, run nothing");
  sub->add_flag("--no-figures", o->no_figures, "Do not run plot_run.py");
  sub->add_flag("--quiet,-q", o->quiet, "Print nothing but errors and warnings");
  sub->add_flag("--force", o->force, "Write a trajectory larger than 4 GB (refused otherwise)");
  return {sub, [o] { return run_sim(*o); }};
}

}  // namespace cefc::tools
