// Parameter studies: a grid over scenario keys, run in process, one CSV row per run.
//
// The study file's keys are in one table (tools/study_schema.hpp; docs/reference/study.md is
// generated from it). load_study reports every mistake of a file at once
// (runtime::InputErrors, one line each: file, line, case, key, value, what is allowed),
// the values of `set`, of each case and of each grid value tried on the base scenario.
//
// A `chain.*` override makes the base drop its robots/formation (the chain generator
// replaces both). Every run has a key (its case names and swept values) and an index
// (its place in expand()'s order, which depends on the study file only, so a shard of
// the runs can be named by index). runs.csv keeps the key in its first column so a
// second invocation skips the runs already there. A study above kMaxStudyRuns runs is
// refused; run_study loads and checks every run's scenario before the first run starts.
//
// Results: DIR/runs.csv, DIR/study.json (the shape: series, groups, axes), DIR/report.md
// (always, tools/study_report.cpp) and the figures of tools/plot_study.py.
// A study across machines: StudyOptions::shard and `cefc study merge` (tools/study_shard.hpp).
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


/// One override: a scenario key and its value as YAML text (as --set takes it).
struct StudySet {
  std::string key;
  std::string value;
  int line = 0;  ///< in the study file (1-based; 0: unknown)
};

struct StudyAxis {
  std::string key;                  ///< --set path, or netem.<name> for a spec fragment
  std::vector<std::string> values;  ///< YAML text of each value (as --set takes it)
  std::vector<std::string> labels;  ///< the value as written, for the CSV
  std::vector<int> lines;           ///< each value's line in the study file
  int line = 0;
};

struct StudyCase {
  std::string name;
  std::optional<std::filesystem::path> base;  ///< replaces the study's base
  std::vector<StudySet> sets;
  int line = 0;
};

struct StudyDimension {
  std::string name;  ///< CSV column ("case" for a plain list)
  std::vector<StudyCase> cases;
};

struct StudySpec {
  std::string source;  ///< the study file's name, for messages
  std::string title;   ///< `title`, else the file's stem
  std::filesystem::path base;
  std::vector<StudySet> sets;  ///< every run
  std::vector<StudyAxis> grid;
  std::vector<StudyDimension> dimensions;
  /// The text of every base file (the study's and the cases'), read once by load_study.
  std::map<std::filesystem::path, std::string> texts;
};

/// One run of the study: its key and the overrides that make its scenario.
struct StudyRun {
  std::size_t index = 0;             ///< place in expand()'s order
  std::string key;
  std::vector<std::string> columns;  ///< case names per dimension, then grid labels
  std::filesystem::path base;
  std::vector<std::string> sets;     ///< "key=value" overrides, in order
  bool chain = false;                ///< a chain.* override: drop robots/formation
};

/// Parses and checks a study file, reading its base files. Throws runtime::InputErrors
/// (an std::invalid_argument) listing every mistake.
StudySpec load_study(const std::filesystem::path& file);
StudySpec load_study_string(const std::string& yaml, const std::filesystem::path& dir,
                            const std::string& source = "study");
/// Loads and checks every run's scenario (and its network specs). Throws
/// runtime::InputErrors naming up to 10 failing runs and how many failed.
void check_runs(const StudySpec& spec, const std::vector<StudyRun>& runs);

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

/// Loads the scenario of a run (its base's text from spec.texts).
core::Scenario run_scenario(const StudySpec& spec, const StudyRun& run);

/// Simulates one scenario in process (no trajectory) and measures it.
RunOutcome simulate_outcome(const core::Scenario& scenario);

/// runs.csv: header and a row. Fields are quoted as RFC 4180 when needed.
std::vector<std::string> csv_header(const StudySpec& spec);
/// The header as runs.csv's first line (its fields joined with commas, quoted).
std::string csv_header_line(const StudySpec& spec);
std::string csv_row(const StudyRun& run, const RunOutcome& outcome);
/// One CSV field, quoted (RFC 4180) when it holds a comma, a quote or a newline.
std::string csv_field(const std::string& s);
/// Splits one CSV line (RFC 4180 quoting, no embedded newlines).
std::vector<std::string> csv_split(const std::string& line);

/// The finished rows of a runs.csv, run key (first field) -> the whole line. Empty lines
/// and a row of another width than `header` (a torn last line) are not runs. No file, or
/// none but empty lines: no rows, has_header false. Throws std::invalid_argument
/// "<csv>: <header_mismatch>" when the first line is not `header`.
struct RunsCsv {
  bool has_header = false;
  std::map<std::string, std::string> rows;
};
RunsCsv read_runs_csv(const std::filesystem::path& csv, const std::string& header,
                      const std::string& header_mismatch);

/// The K-th of N slices of a study's runs (1-based): the run of index i (its place in
/// expand()'s order) is in slice i mod N + 1 (tools/study_shard.hpp).
struct StudyShard {
  std::size_t k = 1, n = 1;
  bool given = false;  ///< --shard given (1/1 too: the directory is then a shard's)
  bool whole() const { return !given; }
  bool holds(std::size_t index) const { return index % n == k - 1; }
};

struct StudyOptions {
  std::filesystem::path study;
  std::filesystem::path out;
  int jobs = 0;              ///< 0: hardware concurrency
  bool progress = true;      ///< progress bar on stderr
  bool check_only = false;   ///< load and check every run, run none (--check)
  StudyShard shard;          ///< the slice of the runs to run (--shard K/N); default: all
};

/// Runs one scenario and measures it (`cefc study --distributed`: a `cefc run` child).
using StudyRunner = std::function<RunOutcome(const core::Scenario&, const StudyRun&)>;

struct StudySummary {
  std::size_t total = 0, skipped = 0, ran = 0, failed = 0;
  bool interrupted = false;
  double wall_s = 0;
};

/// Runs the study: DIR/runs.csv (appended, resumable) and DIR/study.json; the caller
/// makes the figures and then report.md (write_study_report). Stops between runs when
/// a stop was requested (runtime/stop_signal.hpp).
StudySummary run_study(const StudyOptions& options);
/// The same with each run measured by `runner` instead of simulate_outcome (in process);
/// law_label, n, network and silent_after are filled in from the scenario.
StudySummary run_study(const StudyOptions& options, const StudyRunner& runner);

/// The study's shape for the plots and the report: the series column (the last case
/// dimension, else law_label), the group columns (the other dimensions), the axes (grid
/// keys with more than one value but `seed`, values in the file's order, with numbers
/// when every value has one) and the repeats.
struct StudyAxisShape {
  std::string key;
  std::vector<std::string> labels;
  std::vector<double> numbers;  ///< empty: the values are categories
  std::string unit;             ///< "ms", "%", "" (of the numbers)
};
struct StudyShape {
  std::string series;
  std::vector<std::string> groups;
  std::vector<StudyAxisShape> axes;
  std::vector<std::string> repeats;    ///< "seed" when swept
  std::vector<std::string> constants;  ///< grid keys with one value
};
StudyShape study_shape(const StudySpec& spec);
/// DIR/study.json: the shape, the title and the study file.
void write_study_json(const std::filesystem::path& dir, const StudySpec& spec);
/// DIR/report.md from DIR/runs.csv and the shape; links the figures in DIR/figures.
/// Returns its path. Throws std::runtime_error on I/O errors.
std::filesystem::path write_study_report(const std::filesystem::path& dir, const StudySpec& spec);

}  // namespace cefc::tools
