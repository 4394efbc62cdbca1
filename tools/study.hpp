// Parameter studies: a grid over scenario keys, run in process, one CSV row per run.
//
// Study file (YAML):
//   base: scenarios/paper.yaml          scenario file, relative to the study file, else
//                                       to the current directory (the repo root)
//   set: {fallback.silent_after: 100}   overrides applied to every run (optional)
//   grid:                               --set-style key paths -> lists of values; the
//     law.q: [1, 5]                     runs are the cross product, in the order written
//     network.default: ["", "delay 50ms"]
//     netem.delay: ["", "delay 20ms"]   netem.<name>: spec *fragments*: every netem.*
//     netem.loss: ["", "loss 10%"]      value of a run is joined with spaces (in grid
//                                       order) and appended to network.default
//     seed: [1, 2, 3]
//   cases:                              optional named override sets, crossed with the
//     law:                              grid: a map of dimensions (each a list), or one
//       - {name: baseline, set: {law.name: baseline}}     list (dimension "case")
//       - {name: coupled-q5, set: {law.name: coupled, law.q: 5}}
//     scenario:
//       - {name: paper}
//       - {name: chain6, base: scenarios/chain6.yaml}     a case may replace the base
//
// A `chain.*` override makes the base drop its robots/formation (the chain generator
// replaces both). Every run has a key (its case names and swept values); runs.csv keeps
// it in its first column so a second invocation skips the runs already there. A case
// name or grid value given twice in one list is rejected (two runs would share a key);
// a study above kMaxStudyRuns runs is refused; run_study loads and checks every run's
// scenario before the first run starts.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/scenario.hpp"
#include "netem/link_model.hpp"

namespace cefc::tools {


struct StudyAxis {
  std::string key;                  ///< --set path, or netem.<name> for a spec fragment
  std::vector<std::string> values;  ///< YAML text of each value (as --set takes it)
  std::vector<std::string> labels;  ///< the value as written, for the CSV
};

struct StudyCase {
  std::string name;
  std::optional<std::filesystem::path> base;  ///< replaces the study's base
  std::vector<std::pair<std::string, std::string>> sets;  ///< key, YAML text
};

struct StudyDimension {
  std::string name;  ///< CSV column ("case" for a plain list)
  std::vector<StudyCase> cases;
};

struct StudySpec {
  std::filesystem::path base;
  std::vector<std::pair<std::string, std::string>> sets;  ///< every run
  std::vector<StudyAxis> grid;
  std::vector<StudyDimension> dimensions;
};

/// One run of the study: its key and the overrides that make its scenario.
struct StudyRun {
  std::string key;
  std::vector<std::string> columns;  ///< case names per dimension, then grid labels
  std::filesystem::path base;
  std::vector<std::string> sets;     ///< "key=value" overrides, in order
  bool chain = false;                ///< a chain.* override: drop robots/formation
};

/// Parses a study file. Throws std::invalid_argument naming the key.
StudySpec load_study(const std::filesystem::path& file);
StudySpec load_study_string(const std::string& yaml, const std::filesystem::path& dir,
                            const std::string& source = "study");

/// The most runs one study may have (the product of its lists' lengths).
inline constexpr std::size_t kMaxStudyRuns = 100000;

/// Every run, cases outermost (in order), then the grid with its last key fastest.
/// Throws std::invalid_argument above kMaxStudyRuns runs.
std::vector<StudyRun> expand(const StudySpec& spec);

/// The swept columns' names: dimension names, then grid keys.
std::vector<std::string> swept_columns(const StudySpec& spec);

/// The metrics of one finished run, as runs.csv columns.
struct RunOutcome {
  std::string law;  ///< "baseline", "coupled q=5", "adaptive kd=50"
  int n = 0;
  std::string network;  ///< the effective network.default
  std::int64_t silent_after = 0;
  std::optional<double> formation_time_s;
  double leader_iae = 0, leader_rms = 0, leader_max_error = 0, max_follower_error = 0;
  double final_max_error = 0;
  bool converged = false, finite = true;
  std::int64_t steps = 0, hold_steps = 0, tail_steps = 0, nonfinite_steps = 0;
  std::uint64_t sent = 0, delivered = 0;  ///< over every link
  double wall_ms = 0;
  std::optional<double> bound_ref_s;   ///< core/bounds.hpp: leader on the reference
  double bound_free_s = 0;             ///< chain free to meet
};

/// Loads the scenario of a run (base file text cached by the caller through `read`).
core::Scenario run_scenario(const StudyRun& run,
                            const std::function<const std::string&(const std::filesystem::path&)>& read);

/// Simulates one scenario in process (no trajectory) and measures it.
RunOutcome simulate_outcome(const core::Scenario& scenario);

/// runs.csv: header and a row. Fields are quoted as RFC 4180 when needed.
std::vector<std::string> csv_header(const StudySpec& spec);
std::string csv_row(const StudyRun& run, const RunOutcome& outcome);
/// One CSV field, quoted (RFC 4180) when it holds a comma, a quote or a newline.
std::string csv_field(const std::string& s);
/// Splits one CSV line (RFC 4180 quoting, no embedded newlines).
std::vector<std::string> csv_split(const std::string& line);

struct StudyOptions {
  std::filesystem::path study;
  std::filesystem::path out;
  int jobs = 0;              ///< 0: hardware concurrency
  bool progress = true;      ///< progress bar on stderr
  bool plots = true;         ///< tools/plot_study.py
  bool check_only = false;   ///< load and check every run, run none (--check)
};

/// Runs one scenario and measures it (`cefc study --distributed`: a `cefc run` child).
using StudyRunner = std::function<RunOutcome(const core::Scenario&, const StudyRun&)>;

struct StudySummary {
  std::size_t total = 0, skipped = 0, ran = 0, failed = 0;
  bool interrupted = false;
  double wall_s = 0;
};

/// Runs the study: DIR/runs.csv (appended, resumable), then DIR/report.md and the
/// heatmaps. Stops between runs when a stop was requested (runtime/stop_signal.hpp).
StudySummary run_study(const StudyOptions& options);
/// The same with each run measured by `runner` instead of simulate_outcome (in process);
/// law_label, n, network and silent_after are filled in from the scenario.
StudySummary run_study(const StudyOptions& options, const StudyRunner& runner);

}  // namespace cefc::tools
