// `cefc study STUDY.yaml --out DIR [--jobs N]`: a grid of scenarios run in this process
// (tools/study.hpp), DIR/runs.csv (resumable), heatmaps and DIR/report.md
// (tools/plot_study.py).
#include <cstdio>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>

#include "io/build_info.hpp"
#include "io/results.hpp"
#include "tools/commands.hpp"
#include "tools/study.hpp"

namespace cefc::tools {
namespace {

namespace fs = std::filesystem;

struct CliOptions {
  StudyOptions study;
  std::string distributed;
  bool no_figures = false;
  bool quiet = false;
};

int run(const CliOptions& o) {
  if (!o.distributed.empty()) {
    throw std::invalid_argument("--distributed " + o.distributed +
                                ": not available yet (studies run in process; use cefc run "
                                "on single scenarios to compare)");
  }
  StudyOptions so = o.study;
  so.progress = !o.quiet;
  const StudySummary s = run_study(so);
  std::string figures = "heatmaps in figures/, report.md";
  if (!o.no_figures && !s.interrupted) {
    const fs::path script = fs::path(io::plot_script()).parent_path() / "plot_study.py";
    const io::FigureResult fr = io::make_figures(so.out, io::python_path(), script.string());
    if (!fr.ok) {
      std::fprintf(stderr, "cefc: warning: heatmaps and report not made: %s\n", fr.message.c_str());
      figures = "no heatmaps";
    }
  } else {
    figures = "no heatmaps";
  }
  if (!o.quiet) {
    std::printf("cefc study: %zu runs (%zu already in runs.csv, %zu ran, %zu failed) in %.1f s wall%s.\n"
                "Results in %s (runs.csv, %s).\n",
                s.total, s.skipped, s.ran, s.failed, s.wall_s, s.interrupted ? ", interrupted" : "",
                so.out.string().c_str(), figures.c_str());
  }
  if (s.interrupted) return kExitInterrupted;
  return s.failed > 0 ? kExitRunFailed : kExitOk;
}

}  // namespace

Command add_study_command(CLI::App& app) {
  auto o = std::make_shared<CliOptions>();
  CLI::App* sub = app.add_subcommand("study", "Run a grid of scenarios in process: runs.csv, heatmaps, report.md");
  sub->add_option("study", o->study.study, "Study YAML file (see studies/assumption1.yaml)")->required();
  sub->add_option("--out,-o", o->study.out, "Results directory; runs already in its runs.csv are skipped")
      ->required();
  sub->add_option("--jobs,-j", o->study.jobs, "Parallel runs (default: the number of cores)")
      ->check(CLI::NonNegativeNumber);
  sub->add_option("--distributed", o->distributed, "lockstep|realtime|packet: real processes (not available yet)")
      ->check(CLI::IsMember({"lockstep", "realtime", "packet"}));
  sub->add_flag("--no-figures", o->no_figures, "Do not run tools/plot_study.py");
  sub->add_flag("--quiet,-q", o->quiet, "No progress bar, no summary line");
  return {sub, [o] { return run(*o); }};
}

}  // namespace cefc::tools
