// The report stage (plan -> launch -> collect -> report): one collected run -> the
// results files, through the one writer (io/results.hpp, which `cefc sim` uses too):
//
//   DIR/trajectory.csv   the merged rows (tools/run/merge.hpp order), written beside and
//                        renamed into place (a reader never sees half a file)
//   DIR/summary.json, DIR/run.mcap, DIR/report.html, DIR/figures/, DIR/report.md
//                        io::write_results
//
// and the run's last words: the final printed line (what ran, the control steps, which
// equal summary.json `steps`, the result sentence with why it did not converge) and the
// exit code (tools/commands.hpp): 1 when the launch or the records failed, 130 when
// interrupted, 5 with events of attack kinds, 1 when figures were asked for and not
// made (a warning said why), else 0.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

#include "io/results.hpp"
#include "tools/run/collect.hpp"

namespace cefc::tools::run {

/// Writes the results files of `c` into `out` (see above).
io::ResultsWritten report_run(const std::filesystem::path& out, const CollectedRun& c,
                              const std::optional<io::Plotter>& figures);

/// The exit code of a reported run (see above).
int exit_code_of(const CollectedRun& c, const io::ResultsWritten& w);

/// The final line: "<what ran>: <steps> steps ..., <wall> s wall. <result sentence>\n
/// Results in DIR (trajectory.csv, summary.json, report.md, figures/[, logs/])."
/// `command`: "cefc run" or "cefc collect".
std::string final_lines(const std::string& command, const CollectedRun& c, const std::filesystem::path& final_out,
                        const io::ResultsWritten& w);

/// Prints the failure (`command: error`) and every further problem on stderr, the
/// attack notice, and unless `quiet` the final lines on stdout; returns exit_code_of.
int finish_run(const std::string& command, const CollectedRun& c, const std::filesystem::path& final_out,
               const io::ResultsWritten& w, bool quiet);

}  // namespace cefc::tools::run
