// The one results writer: every run (cefc sim, cefc run, an agent) writes the same
// directory layout through these functions:
//
//   DIR/trajectory.csv   TrajectoryCsvWriter (trajectory_csv.hpp)
//   DIR/summary.json     write_summary_json: metrics, the scenario as parsed, commit, ...
//   DIR/figures/*.png    make_figures: the caller's plot_run.py (routes, errors, d, q, V)
//   DIR/report.md        write_report_md: a short human report linking the figures
//   DIR/run.mcap         write_views: the run for Foxglove (io/run_mcap.hpp)
//   DIR/report.html      write_views: the replay page (io/report_html.hpp)
//
// summary.json keys (arrays over robots 1..n are in robot order, robot i at [i-1]):
//   tool, version, command, git_commit, created_utc, wall_time_s, interrupted,
//   n, dt, steps (control steps completed: law evaluations per robot, on the grid of
//   control_period_s = dt in cefc sim and lockstep, 1/realtime.control_hz in realtime),
//   control_period_s, simulated_time_s (steps * control_period_s),
//   formation_time_s (null if never), converged (formation completed, finite, and no
//   event of an attack kind), finite, why_not_converged (why_not_converged() below:
//   [] when converged, else each criterion that failed and by how much),
//   leader_iae [m s], leader_rms [m], leader_max_error [m], max_error [m] (1..n),
//   final_error [m] (1..n), string_ratio (max|e_{i+1}|/max|e_i|, i = 1..n-1),
//   string_amplification (null for n = 1), V_initial, V_final, V_max_increase [m^2],
//   nonfinite_steps, events (RunInfo::events: io/run_events.hpp, the safety events per
//   process and their totals by class; null when the caller has none), network (RunInfo::network: null without a network section, else
//   the specs and per directed link "from->to" the counters sent, delivered, dropped,
//   duplicated, reordered, delayed; io/network_summary.hpp), scenario
//   (scenario_to_json), extra (the caller's object).
// Metric keys are null when no metrics are given (a run stopped before its end) and
// when the run was not finite (metrics.finite false or nonfinite_steps > 0): a
// non-finite run reports null, never 0 (finite false, converged false).
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/metrics.hpp"
#include "core/scenario.hpp"

namespace cefc::io {

/// What the caller knows about the run besides the scenario and its metrics.
struct RunInfo {
  std::string command = "sim";        ///< which front end made the run ("sim", "run", ...)
  double wall_time_s = 0.0;           ///< wall-clock time of the run [s]
  bool interrupted = false;           ///< stopped early (SIGINT/SIGTERM)
  std::int64_t steps_completed = -1;  ///< control steps that ran; -1: all of scenario.steps()
  double control_period_s = 0.0;      ///< the steps' period [s]; 0: scenario.dt
  std::int64_t nonfinite_steps = 0;   ///< law calls that rejected their input
  /// summary.json's top-level "network" section (null: no network, perfect delivery).
  nlohmann::json network = nullptr;
  /// summary.json's "events" section (io/run_events.hpp events_json; null: none known).
  nlohmann::json events = nullptr;
  nlohmann::json extra = nlohmann::json::object();  ///< free-form (distributed details, ...)
  /// Where the results are once complete (io::ResultsDir::final_path) when written in a
  /// temporary directory first; the figures' log and the pages name it. Empty: DIR.
  std::filesystem::path final_dir;
};

/// One convergence criterion a run failed. criterion: "metrics" (none: no period with
/// every robot recorded), "finite" (a non-finite value or law input), "formation"
/// (follower `robot` >= 2 not within the threshold at the end: the formation never
/// completed), "leader" (robot 1's final |e_1| not below the threshold), "attack"
/// (events of attack kinds; value = their count). value / threshold: [m] for
/// formation and leader, else counts (threshold 0).
struct ConvergenceFailure {
  std::string criterion;
  int robot = 0;
  double value = 0.0;
  double threshold = 0.0;
  std::string text;  ///< e.g. "leader final |e_1| 0.165 m > threshold 0.05 m"
};

/// Every criterion of summary.json's `converged` that the run failed (empty: converged).
std::vector<ConvergenceFailure> why_not_converged(const core::Scenario& scenario,
                                                  const std::optional<core::Metrics>& metrics, const RunInfo& info);

/// The run's result in one sentence for the final printed line: "Formation completed at
/// t = 14.4 s (every follower within 0.05 m from then on); leader IAE 49.9 m s, leader
/// RMS error 1.56 m; converged: yes." or "...; converged: no (leader final |e_1| ...)."
/// Empty without metrics.
std::string result_sentence(const core::Scenario& scenario, const std::optional<core::Metrics>& metrics,
                            const RunInfo& info);

/// The summary.json document (keys in the order above).
nlohmann::ordered_json summary_json(const core::Scenario& scenario,
                            const std::optional<core::Metrics>& metrics, const RunInfo& info);

/// Writes DIR/summary.json (via a temporary file and a rename, so a reader never sees
/// half a file); creates DIR. Returns the path. Throws std::runtime_error on I/O errors.
std::filesystem::path write_summary_json(const std::filesystem::path& dir,
                                         const core::Scenario& scenario,
                                         const std::optional<core::Metrics>& metrics,
                                         const RunInfo& info);

/// Writes DIR/report.md: the scenario in a few lines, the metric table, and links to
/// the figures present in DIR/figures. Returns the path. Throws std::runtime_error.
std::filesystem::path write_report_md(const std::filesystem::path& dir,
                                      const core::Scenario& scenario,
                                      const std::optional<core::Metrics>& metrics,
                                      const RunInfo& info);

/// Outcome of running a plotting script. Never throws: a run's results stay valid when
/// the plots fail (no matplotlib, no display, ...).
struct FigureResult {
  bool ok = false;
  std::string message;  ///< on failure, one line: what failed and the script's last words
};

/// A plotting script and the Python that runs it. io/ knows no path of its own: the
/// caller (tools/scripts.hpp) finds the scripts.
struct Plotter {
  std::string python;  ///< e.g. /usr/bin/python3
  std::string script;  ///< e.g. .../plot_run.py
};

/// Runs `python script DIR [extra_args...]` (plot_run.py writes
/// DIR/figures/{routes,errors,d,q,V}.png) through runtime::run_child; its output goes to
/// DIR/figures/plot.log.
FigureResult make_figures(const std::filesystem::path& dir, const std::string& python,
                          const std::string& script, const std::vector<std::string>& extra_args = {});

/// What write_results made of the figures.
struct ResultsWritten {
  std::string figures;          ///< "figures/" or a short "no figures..." note
  bool figures_failed = false;  ///< asked for and not made (a warning went to stderr)
};

/// DIR/run.mcap and DIR/report.html from DIR/trajectory.csv and the summary, when the
/// run recorded a trajectory; a failure is a warning on stderr (the run stays valid).
void write_views(const std::filesystem::path& dir, const core::Scenario& scenario,
                 const std::optional<core::Metrics>& metrics, const RunInfo& info);

/// The whole results directory of a run after its trajectory: summary.json, run.mcap and
/// report.html (write_views), then the figures (with `figures`' script, when given, and
/// record.every > 0: without trajectory rows Python is not started; a failure is a
/// warning on stderr "cefc: warning: figures not made: ..." and figures_failed, the files
/// stay valid), then report.md linking what exists. The callers' exit is non-zero when
/// figures_failed (docs/reference/results.md).
ResultsWritten write_results(const std::filesystem::path& dir, const core::Scenario& scenario,
                             const std::optional<core::Metrics>& metrics, const RunInfo& info,
                             const std::optional<Plotter>& figures);

/// Overlays several runs: `python plot_compare.py OUT LABEL=RUN_DIR ...`, the
/// same figure kinds with one line per run (for the paper's Figs. 5-8). `runs` are
/// (label, run directory) pairs; the log goes to OUT/plot.log.
FigureResult make_compare_figures(const std::filesystem::path& out,
                                  const std::vector<std::pair<std::string, std::filesystem::path>>& runs,
                                  const Plotter& plotter);

}  // namespace cefc::io
