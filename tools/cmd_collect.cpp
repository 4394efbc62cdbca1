// `cefc collect DIR [--records PATH ...] [--scenario FILE] [--set k=v ...]`: the collect
// and report stages of `cefc run` as a command (tools/run/collect.hpp, report.hpp). The
// per-process records of a run, however it was started (`cefc run`,
// deploy/hosts/launch.sh, a pod, compose, systemd units: robot_<i>.csv, agent_<i>.json,
// plant.json, logs; found under the --records paths, default DIR, and their
// subfolders), become the standard results directory in DIR, exactly as `cefc run`
// writes it: DIR/trajectory.csv, summary.json, report.md, figures/ (docs/reference/results.md).
//
// The scenario: --scenario FILE; else the run's own from DIR's launch.json (`cefc run`
// wrote it); else DIR/scenario.yaml. --set applies on top, as in `cefc run`. Missing or
// torn records: an error naming each file on stderr, what was complete is still
// written, exit 1 (tools/commands.hpp; also 5 with attack events, 1 when figures were
// asked for and not made). Bad input (no scenario, a record name found twice, DIR not
// a directory): exit 2, nothing written.
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "io/scenario_io.hpp"
#include "tools/commands.hpp"
#include "tools/run/collect.hpp"
#include "tools/run/report.hpp"
#include "tools/scripts.hpp"

namespace cefc::tools {
namespace {

namespace fs = std::filesystem;

struct CollectOptions {
  std::string dir;
  std::vector<std::string> records;
  std::string scenario;
  std::vector<std::string> sets;
  bool no_figures = false;
  bool quiet = false;
};

core::Scenario scenario_of(const CollectOptions& o, const run::Records& records) {
  if (!o.scenario.empty()) return io::load_scenario(o.scenario, o.sets);
  if (const auto launch = run::launch_record_of(records)) {
    return io::load_scenario_string(launch->scenario_yaml, o.sets, "launch.json scenario");
  }
  const fs::path file = fs::path(o.dir) / "scenario.yaml";
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) {
    throw std::invalid_argument("no scenario: " + file.string() +
                                " does not exist and no launch.json was found (give --scenario FILE)");
  }
  return io::load_scenario(file.string(), o.sets);
}

int run_collect(const CollectOptions& o) {
  const fs::path dir = fs::absolute(o.dir);
  std::error_code ec;
  if (!o.records.empty()) fs::create_directories(dir, ec);
  if (!fs::is_directory(dir, ec)) throw std::invalid_argument("collect: " + dir.string() + " is not a directory");
  std::vector<fs::path> roots;
  for (const auto& r : o.records) roots.push_back(fs::absolute(r));
  if (roots.empty()) roots.push_back(dir);
  const run::Records records = run::find_records(roots);
  const core::Scenario sc = scenario_of(o, records);
  sc.validate();
  const run::CollectedRun c = run::collect_run(sc, records);
  const io::ResultsWritten w =
      run::report_run(dir, c, o.no_figures ? std::nullopt : std::optional(plotter("plot_run.py")));
  return run::finish_run("cefc collect", c, dir, w, o.quiet);
}

}  // namespace

Command add_collect_command(CLI::App& app) {
  auto o = std::make_shared<CollectOptions>();
  CLI::App* sub = app.add_subcommand(
      "collect", "Turn a directory of per-process records (robot_<i>.csv, agent_<i>.json, plant.json, logs) "
                 "into the standard results directory, as cefc run writes it");
  sub->add_option("dir", o->dir, "Results directory (written: trajectory.csv, summary.json, report.md, figures/)")
      ->required();
  sub->add_option("--records", o->records,
                  "Where the records are (searched with their subfolders; repeatable; default: DIR)")
      ->allow_extra_args(false);
  sub->add_option("--scenario", o->scenario,
                  "The run's scenario (default: DIR/launch.json's, else DIR/scenario.yaml)");
  sub->add_option("--set", o->sets, "Override one scenario value, key.path=value with a YAML value; repeatable")
      ->allow_extra_args(false)
      ->take_all();
  sub->add_flag("--no-figures", o->no_figures, "Do not run plot_run.py");
  sub->add_flag("--quiet,-q", o->quiet, "Print nothing but errors and warnings");
  return {sub, [o] { return run_collect(*o); }};
}

}  // namespace cefc::tools
