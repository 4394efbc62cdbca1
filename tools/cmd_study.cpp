// `cefc study STUDY.yaml --out DIR [--jobs N] [--distributed lockstep|realtime|packet]
// [--figure-format png,svg,pdf] [--no-figures] [--check]`: a grid of scenarios
// (tools/study.hpp, docs/reference/study.md), DIR/runs.csv (resumable), DIR/study.json, the figures
// of tools/plot_study.py and DIR/report.md (written here, after the figures, also with
// --no-figures and after an interruption). In process by default; with --distributed each
// run is a `cefc run` child (DIR/runs/<hash of the run key>/, its full results and
// logs; its scenario and console log beside it, <hash>.yaml and <hash>.log), one at a
// time (DDS domains, namespaces and wall-clock timing are not shared), metrics read from
// the child's summary.json into the same runs.csv columns (hold_steps/tail_steps: the
// agents' hold_periods/tail_periods; samples_sent/delivered: the summary's network
// counters summed over links -- packets for `packet`).
// `--shard K/N` runs one slice of the runs and `cefc study merge --out DIR SHARD_DIR...`
// makes the whole study of the shards (tools/study_shard.hpp; deploy/slurm/ for Slurm).
#include <cstdio>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>

#include <algorithm>
#include <chrono>
#include <limits>
#include <fstream>
#include <sstream>
#include <functional>
#include <vector>

#include <nlohmann/json.hpp>

#include "io/scenario_io.hpp"
#include "runtime/supervisor.hpp"
#include "io/results.hpp"
#include "tools/scripts.hpp"
#include "tools/commands.hpp"
#include "tools/study.hpp"
#include "tools/study_shard.hpp"

namespace cefc::tools {
namespace {

namespace fs = std::filesystem;

struct CliOptions {
  StudyOptions study;
  std::string distributed;
  std::string shard;
  std::string figure_format = "png";
  bool no_figures = false;
  bool quiet = false;
  // `cefc study merge --out DIR [--study STUDY] SHARD_DIR...`
  CLI::App* merge = nullptr;
  std::string merge_study;
  std::vector<std::string> shard_dirs;
};

// "png,svg" -> "" when every format is known, else the message.
std::string check_formats(const std::string& list) {
  std::string item;
  std::stringstream in(list);
  bool any = false;
  while (std::getline(in, item, ',')) {
    if (item != "png" && item != "svg" && item != "pdf") {
      return "--figure-format " + list + ": \"" + item + "\" (allowed: png, svg, pdf, comma-separated)";
    }
    any = true;
  }
  return any ? "" : "--figure-format: empty (allowed: png, svg, pdf, comma-separated)";
}


// One run as `cefc run` (this executable) in DIR/runs/<hash>/, its scenario in DIR/runs/<hash>.yaml.
RunOutcome distributed_outcome(const fs::path& out, const std::string& mode, const core::Scenario& scenario,
                               const StudyRun& run) {
  const auto t0 = std::chrono::steady_clock::now();
  char h[24];
  std::snprintf(h, sizeof h, "%016zx", std::hash<std::string>{}(run.key));
  const fs::path dir = fs::absolute(out) / "runs" / h;
  std::error_code ec;
  fs::create_directories(dir.parent_path(), ec);
  core::Scenario sc = scenario;
  sc.record_every = 1;  // cefc run computes its metrics from the merged rows
  // Beside the run's directory, not in it: `cefc run` replaces its --out whole (and
  // refuses a directory that holds anything but results).
  const fs::path file = dir.string() + ".yaml", log = dir.string() + ".log";
  {
    std::ofstream f(file);
    f << "# " << run.key << "\n" << io::scenario_to_yaml(sc);
  }
  const fs::path self = runtime::self_exe_dir() / "cefc";
  std::vector<std::string> argv{self.string(), "run", file.string(), "--out", dir.string(), "--no-figures", "--quiet",
                                "--mode", mode == "lockstep" ? "lockstep" : "realtime"};
  if (mode == "packet") argv.insert(argv.end(), {"--net", "packet"});
  // Wall-clock bound: lockstep is fast; realtime takes the scenario's duration.
  argv.insert(argv.end(), {"--timeout", std::to_string(static_cast<long>(60 + 3 * sc.duration))});
  runtime::ProcessSupervisor sup;
  const size_t i = sup.spawn("run", argv, log);
  sup.wait(i, std::chrono::milliseconds(static_cast<long>(1000 * (90 + 3 * sc.duration))));
  if (sup.child(i).running()) sup.stop(i, std::chrono::milliseconds(15000));
  const runtime::ChildExit ex = sup.child(i).exit.value_or(runtime::ChildExit{});
  // Exit 5: the run completed, with attack events (not converged, as its summary says).
  if (!ex.ok() && !(ex.signal == 0 && ex.code == kExitAttack)) {
    throw std::runtime_error("cefc run " + ex.describe() + " (" + log.string() + "):\n" + runtime::log_tail(log, 6));
  }
  std::ifstream in(dir / "summary.json");
  const nlohmann::json s = nlohmann::json::parse(in);
  RunOutcome o;
  if (s["formation_time_s"].is_number()) o.formation_time_s = s["formation_time_s"].get<double>();
  // Null metrics (a non-finite run) read as NaN: never as 0.
  const auto number = [&s](const char* k) {
    return s.contains(k) && s[k].is_number() ? s[k].get<double>() : std::numeric_limits<double>::quiet_NaN();
  };
  o.leader_iae = number("leader_iae");
  o.leader_rms = number("leader_rms");
  o.leader_max_error = number("leader_max_error");
  const auto& mx = s["max_error"];
  for (size_t r = 1; r < mx.size(); ++r) o.max_follower_error = std::max(o.max_follower_error, mx[r].get<double>());
  for (const auto& e : s["final_error"]) o.final_max_error = std::max(o.final_max_error, e.get<double>());
  if (!s["max_error"].is_array()) o.max_follower_error = o.final_max_error = std::numeric_limits<double>::quiet_NaN();
  o.converged = s.value("converged", false);
  o.finite = s.value("finite", false);
  o.steps = s.value("steps", std::int64_t{0});
  o.nonfinite_steps = s.value("nonfinite_steps", std::int64_t{0});
  for (const auto& p : s["extra"]["distributed"]["processes"]) {
    const auto& c = p["counters"];
    if (!c.is_object()) continue;
    o.hold_steps += c.value("hold_periods", std::int64_t{0});
    o.tail_steps += c.value("tail_periods", std::int64_t{0});
  }
  if (s["network"].is_object()) {
    for (const auto& [k, c] : s["network"]["counters"].items()) {
      o.sent += c.value("sent", std::uint64_t{0});
      o.delivered += c.value("delivered", std::uint64_t{0});
    }
  }
  o.wall_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return o;
}

// The figures of a study directory (after a study or a merge), then report.md; the
// text for the summary line.
std::string make_study_figures(const CliOptions& o, const fs::path& out, const StudySpec& spec, bool figures) {
  std::string made = "no figures";
  if (figures && !o.no_figures) {
    const io::Plotter p = plotter("plot_study.py");
    const io::FigureResult fr = io::make_figures(out, p.python, p.script, {"--format", o.figure_format});
    if (fr.ok) {
      made = "figures/";
    } else {
      std::fprintf(stderr, "cefc: warning: figures not made: %s\n", fr.message.c_str());
    }
  }
  write_study_report(out, spec);
  return made;
}

// `cefc study merge`: the whole study from its shards (tools/study_shard.hpp).
int run_merge(const CliOptions& o) {
  const std::vector<fs::path> dirs(o.shard_dirs.begin(), o.shard_dirs.end());
  const MergeSummary m = merge_shards(o.study.out, dirs, o.merge_study);
  const std::string figures = make_study_figures(o, o.study.out, m.spec, true);
  for (std::size_t j = 0; j < m.missing.size() && j < 5; ++j) {
    std::fprintf(stderr, "cefc study merge: run \"%s\" is in no shard's runs.csv (it failed or has not run)\n",
                 m.missing[j].c_str());
  }
  if (!o.quiet) {
    std::printf("cefc study merge: %zu shards, %zu of %zu runs%s.\nResults in %s (runs.csv, report.md, %s).\n",
                m.shards, m.rows, m.total,
                m.missing.empty() ? "" : " (some missing: run their shards again, then merge again)",
                o.study.out.string().c_str(), figures.c_str());
  }
  return m.missing.empty() ? kExitOk : kExitRunFailed;
}

int run(const CliOptions& o) {
  if (o.merge->parsed()) return run_merge(o);
  StudyOptions so = o.study;
  so.progress = !o.quiet;
  if (!o.shard.empty()) so.shard = parse_shard(o.shard);
  StudyRunner runner;
  if (!o.distributed.empty()) {
    so.jobs = 1;  // serial: one process set at a time
    const fs::path out = so.out;
    const std::string mode = o.distributed;
    runner = [out, mode](const core::Scenario& sc, const StudyRun& run) {
      return distributed_outcome(out, mode, sc, run);
    };
  }
  const StudySummary s = run_study(so, runner);
  if (so.check_only) {
    if (!o.quiet) std::printf("cefc study: %zu runs, every scenario valid.\n", s.total);
    return kExitOk;
  }
  const std::string figures = make_study_figures(o, so.out, load_study(so.study), !s.interrupted);
  if (!o.quiet) {
    std::printf("cefc study: %zu runs (%zu already in runs.csv, %zu ran, %zu failed) in %.1f s wall%s.\n"
                "Results in %s (runs.csv, report.md, %s).\n",
                s.total, s.skipped, s.ran, s.failed, s.wall_s, s.interrupted ? ", interrupted" : "",
                so.out.string().c_str(), figures.c_str());
  }
  if (s.interrupted) return kExitInterrupted;
  return s.failed > 0 ? kExitRunFailed : kExitOk;
}

// `cefc study merge --out DIR SHARD_DIR...`, under `cefc study`.
void add_merge_command(CLI::App& study, CliOptions& o) {
  o.merge = study.add_subcommand("merge", "Merge the shard directories of one study (--shard K/N runs) into the "
                                          "whole study: runs.csv, report.md, figures");
  o.merge->add_option("--out,-o", o.study.out, "Results directory of the whole study")->required();
  o.merge->add_option("--study", o.merge_study,
                      "The study file (default: the one the shards' shard.json names; it must be the shards' study)");
  o.merge->add_option("shards", o.shard_dirs, "The N shard directories (each the --out of a --shard K/N run)")
      ->required();
  o.merge->add_option("--figure-format", o.figure_format, "Figure files, comma-separated: png, svg, pdf (default png)")
      ->check(CLI::Validator(check_formats, "png,svg,pdf"));
  o.merge->add_flag("--no-figures", o.no_figures, "Do not run plot_study.py (report.md is still written)");
  o.merge->add_flag("--quiet,-q", o.quiet, "No summary line");
}

}  // namespace

Command add_study_command(CLI::App& app) {
  auto o = std::make_shared<CliOptions>();
  CLI::App* sub = app.add_subcommand("study", "Run a grid of scenarios in process: runs.csv, report.md, figures (docs/reference/study.md)");
  sub->add_option("study", o->study.study, "Study YAML file (see studies/assumption1.yaml); required but for merge");
  sub->add_option("--out,-o", o->study.out,
                  "Results directory (required but with --check); runs already in its runs.csv are skipped");
  sub->add_option("--shard", o->shard,
                  "K/N: run only the K-th of N slices of the runs (1 <= K <= N; every run in exactly one), "
                  "for several machines; then `cefc study merge` (default: every run)");
  sub->add_option("--jobs,-j", o->study.jobs, "Parallel runs (0: the number of cores)")
      ->check(CLI::NonNegativeNumber);
  sub->add_option("--distributed", o->distributed, "lockstep|realtime|packet: each run as a `cefc run` child (serial); packet: realtime "
                  "over the packet router (root) (default: every run in this process)")
      ->check(CLI::IsMember({"lockstep", "realtime", "packet"}));
  sub->add_option("--figure-format", o->figure_format, "Figure files, comma-separated: png, svg, pdf (default png)")
      ->check(CLI::Validator(check_formats, "png,svg,pdf"));
  sub->add_flag("--no-figures", o->no_figures, "Do not run plot_study.py (report.md is still written)");
  sub->add_flag("--quiet,-q", o->quiet, "No progress bar, no summary line");
  sub->add_flag("--check", o->study.check_only, "Load and check every run's scenario, run nothing");
  add_merge_command(*sub, *o);
  // STUDY and --out are required unless the command is `merge` (CLI11 would require
  // them of `cefc study merge` too); --check needs no --out.
  sub->callback([o] {
    if (o->merge->parsed()) return;
    if (o->study.study.empty()) throw CLI::ValidationError("STUDY.yaml is required (or: cefc study merge --out DIR SHARD_DIR...)");
    if (o->study.out.empty() && !o->study.check_only) throw CLI::ValidationError("--out DIR is required");
  });
  return {sub, [o] { return run(*o); }};
}

}  // namespace cefc::tools
