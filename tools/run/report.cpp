#include "tools/run/report.hpp"

#include <cstdio>

#include "runtime/format.hpp"
#include "tools/commands.hpp"

namespace cefc::tools::run {

namespace fs = std::filesystem;

namespace {

std::string fmt(double v, int precision = 4) { return runtime::format_g(v, precision); }

}  // namespace

io::ResultsWritten report_run(const fs::path& out, const CollectedRun& c, const std::optional<io::Plotter>& figures) {
  write_trajectory(out, c.merged);
  // Figures need rows: a run that recorded none gets the note, not a failed plot.
  const bool plot = figures && !c.merged.rows.empty();
  io::ResultsWritten w = io::write_results(out, c.scenario, c.metrics, c.info, plot ? figures : std::nullopt);
  if (figures && !plot) w.figures = "no figures: no rows were recorded";
  return w;
}

int exit_code_of(const CollectedRun& c, const io::ResultsWritten& w) {
  // An attack says so whatever else happened (a plant that refused to start beside a
  // second plant failed the run because of it); a Ctrl-C still reads as one.
  if (c.attacks > 0 && !c.interrupted) return kExitAttack;
  if (c.failed) return kExitRunFailed;
  if (c.interrupted) return kExitInterrupted;
  return w.figures_failed ? kExitRunFailed : kExitOk;
}

std::string final_lines(const std::string& command, const CollectedRun& c, const fs::path& final_out,
                        const io::ResultsWritten& w) {
  const core::Scenario& sc = c.scenario;
  const LaunchRecord* l = c.launch ? &*c.launch : nullptr;
  std::string p = command + ": " + core::to_string(sc.law.kind) + " law, n = " + std::to_string(sc.n()) + ", " +
                  c.mode;
  if (l != nullptr) {
    p += " over DDS (domain " + std::to_string(l->domain) + ", " + std::to_string(sc.n() + 1) + " processes): ";
    p += l->ready_s >= 0 ? "ready in " + fmt(l->ready_s, 3) + " s, " : "";
  } else {
    p += ", from the records of " + std::to_string(sc.n() + 1) + " processes: ";
  }
  const auto steps = static_cast<double>(c.info.steps_completed);
  p += std::to_string(c.info.steps_completed) + " steps";
  if (l != nullptr) {
    p += " in " + fmt(l->run_s, 3) + " s";
    if (l->run_s > 0 && c.mode != "realtime") p += " (" + fmt(steps / l->run_s, 4) + " steps/s)";
    p += ", " + fmt(c.info.wall_time_s, 3) + " s wall";
  }
  p += ". ";
  if (c.interrupted) p += "Interrupted. ";
  p += io::result_sentence(sc, c.metrics, c.info);
  return p + "\nResults in " + final_out.string() + " (trajectory.csv, summary.json, report.md, " + w.figures +
         (l != nullptr ? ", logs/" : "") + ").";
}

int finish_run(const std::string& command, const CollectedRun& c, const fs::path& final_out,
               const io::ResultsWritten& w, bool quiet) {
  if (c.failed) std::fprintf(stderr, "%s: %s\n", command.c_str(), c.error.c_str());
  for (const std::string& problem : c.problems) {
    if (c.error.find(problem) == std::string::npos) std::fprintf(stderr, "%s: also: %s\n", command.c_str(), problem.c_str());
  }
  if (!quiet) std::printf("%s\n", final_lines(command, c, final_out, w).c_str());
  if (c.attacks > 0) {
    std::fprintf(stderr, "%s: %lld safety event(s) of attack kinds (summary.json events): not converged\n",
                 command.c_str(), static_cast<long long>(c.attacks));
  }
  if (w.figures_failed) {
    std::fprintf(stderr, "%s: figures were asked for and not made: exit %d (--no-figures to skip them)\n",
                 command.c_str(), kExitRunFailed);
  }
  return exit_code_of(c, w);
}

}  // namespace cefc::tools::run
