// Running a study: one scenario per run (run_scenario, simulate_outcome), the worker
// pool, resume from runs.csv, the progress line and summary.json. Contract in
// tools/study.hpp; parsing is tools/study_spec.cpp, the CSV tools/study_csv.cpp.
#include "tools/study.hpp"
#include "tools/study_shard.hpp"

#include "core/bounds.hpp"
#include "io/law_text.hpp"
#include "runtime/files.hpp"
#include "runtime/format.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <mutex>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <unistd.h>

#include <yaml-cpp/yaml.h>

#include "core/formation.hpp"
#include "core/laws.hpp"
#include "io/scenario_io.hpp"
#include "sim/netem_network.hpp"
#include "sim/simulator.hpp"
#include "runtime/progress.hpp"
#include "runtime/stop_signal.hpp"

namespace cefc::tools {

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

// The base text without robots/formation (for runs that use the chain generator).
std::string drop_robots(const std::string& text) {
  YAML::Node root = YAML::Load(text);
  if (root.IsMap()) {
    root.remove("robots");
    root.remove("formation");
  }
  YAML::Emitter e;
  e << root;
  return e.c_str();
}


}  // namespace

core::Scenario run_scenario(const StudySpec& spec, const StudyRun& run) {
  const auto text = spec.texts.find(run.base);
  if (text == spec.texts.end()) throw std::invalid_argument(run.base.string() + ": base file not read");
  std::vector<std::string> sets = run.sets;
  sets.push_back("record.every=0");
  const std::string source = run.base.string() + " [" + run.key + "]";
  return io::load_scenario_string(run.chain ? drop_robots(text->second) : text->second, sets, source);
}

RunOutcome simulate_outcome(const core::Scenario& scenario) {
  const auto t0 = std::chrono::steady_clock::now();
  core::Scenario sc = scenario;
  sc.record_every = 0;  // the simulator's metrics are on the true errors
  auto net = sim::make_sample_network(sc);
  const sim::RunResult r = sim::Simulator(sc).run(nullptr, net.get());
  RunOutcome o;
  o.law = io::law_label(sc.law);
  o.n = sc.n();
  o.network = sc.network.default_spec;
  o.silent_after = sc.fallback.silent_after;
  const core::Metrics& m = r.metrics;
  o.formation_time_s = m.formation_time_s;
  o.leader_iae = m.leader_iae;
  o.leader_rms = m.leader_rms;
  o.leader_max_error = m.max_error.size() > 1 ? m.max_error[1] : 0.0;
  for (size_t i = 2; i < m.max_error.size(); ++i) o.max_follower_error = std::max(o.max_follower_error, m.max_error[i]);
  for (size_t i = 1; i < m.final_error.size(); ++i) o.final_max_error = std::max(o.final_max_error, m.final_error[i]);
  o.converged = m.converged;
  o.finite = m.finite;
  o.steps = r.steps;
  o.hold_steps = r.hold_steps;
  o.tail_steps = r.tail_steps;
  o.nonfinite_steps = r.nonfinite_steps;
  if (net) {
    for (const auto& [k, c] : net->counters()) {
      o.sent += c.sent;
      o.delivered += c.delivered;
    }
  }
  const core::FormationBounds b = core::formation_bounds(sc);
  o.bound_ref_s = b.leader_on_reference_s;
  o.bound_free_s = b.chain_free_s;
  o.wall_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return o;
}


namespace {

// The study's progress: runs done of total, elapsed, ETA (runtime/progress.hpp).
class Progress {
 public:
  Progress(size_t total, bool on) : total_(total), bar_(on) {}
  void update(size_t done, size_t failed, bool force = false) {
    const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
    const double frac = total_ ? static_cast<double>(done) / static_cast<double>(total_) : 1.0;
    const std::string eta =
        done > 0 ? runtime::hms(el / static_cast<double>(done) * static_cast<double>(total_ - done)) : "?";
    std::string text = std::to_string(done) + "/" + std::to_string(total_) + " runs  " + runtime::hms(el) +
                       " elapsed, ETA " + eta;
    if (failed) text += ", " + std::to_string(failed) + " failed";
    bar_.show(frac, text, force);
  }
  void finish(size_t done, size_t failed) {
    update(done, failed, true);
    bar_.done();
  }

 private:
  size_t total_;
  runtime::ProgressBar bar_;
  std::chrono::steady_clock::time_point t0_ = std::chrono::steady_clock::now();
};

// The keys of the runs runs.csv already holds (a torn last line is not a run). Throws
// when the file holds another study's runs.
std::set<std::string> finished_runs(const fs::path& csv, const StudySpec& spec, bool& has_header) {
  const RunsCsv runs = read_runs_csv(csv, csv_header_line(spec),
                                     "holds another study's runs (its header differs); use another --out or remove it");
  has_header = runs.has_header;
  std::set<std::string> done;
  for (const auto& row : runs.rows) done.insert(row.first);
  return done;
}

// The metrics of one run: in process, or through `runner` with the run's identity as
// in process.
RunOutcome measure(const StudySpec& spec, const StudyRun& run, const StudyRunner& runner) {
  const core::Scenario sc = run_scenario(spec, run);
  if (!runner) return simulate_outcome(sc);
  RunOutcome o = runner(sc, run);
  o.law = io::law_label(sc.law);
  o.n = sc.n();
  o.network = sc.network.default_spec;
  o.silent_after = sc.fallback.silent_after;
  const core::FormationBounds b = core::formation_bounds(sc);
  o.bound_ref_s = b.leader_on_reference_s;
  o.bound_free_s = b.chain_free_s;
  return o;
}

// Runs `todo` on `jobs` threads, each finished row appended to `out` and flushed.
struct PoolResult {
  size_t finished = 0, failed = 0;
};
PoolResult run_pool(const StudySpec& spec, const std::vector<const StudyRun*>& todo, const StudyRunner& runner,
                    unsigned jobs, bool progress, std::FILE* out) {
  std::atomic<size_t> next{0};
  std::mutex mu;
  PoolResult res;
  std::vector<std::string> errors;
  Progress bar(todo.size(), progress && !todo.empty());
  auto worker = [&] {
    while (!runtime::stop_requested()) {
      const size_t j = next.fetch_add(1);
      if (j >= todo.size()) return;
      std::string row, err;
      try {
        row = csv_row(*todo[j], measure(spec, *todo[j], runner));
      } catch (const std::exception& e) {
        err = todo[j]->key + ": " + e.what();
      }
      std::lock_guard<std::mutex> lock(mu);
      if (err.empty()) {
        std::fprintf(out, "%s\n", row.c_str());
        std::fflush(out);  // each finished run is on disk before the next is counted
      } else if (++res.failed <= 5) {
        errors.push_back(err);
      }
      bar.update(++res.finished, res.failed);
    }
  };
  std::vector<std::thread> pool;
  for (unsigned t = 0; t < jobs; ++t) pool.emplace_back(worker);
  for (auto& t : pool) t.join();
  bar.finish(res.finished, res.failed);
  for (const auto& e : errors) std::fprintf(stderr, "cefc study: run failed: %s\n", e.c_str());
  return res;
}

}  // namespace

StudySummary run_study(const StudyOptions& opt) { return run_study(opt, StudyRunner{}); }

StudySummary run_study(const StudyOptions& opt, const StudyRunner& runner) {
  const auto t0 = std::chrono::steady_clock::now();
  const StudySpec spec = load_study(opt.study);
  const std::vector<StudyRun> runs = expand(spec);
  check_runs(spec, runs);  // every run's scenario before the first starts
  StudySummary sum;
  for (const StudyRun& r : runs) sum.total += opt.shard.holds(r.index) ? 1 : 0;
  if (opt.check_only) return sum;

  std::error_code ec;
  fs::create_directories(opt.out, ec);
  if (ec) throw std::runtime_error("cannot create " + opt.out.string() + ": " + ec.message());
  const fs::path csv = opt.out / "runs.csv";
  bool has_header = false;
  const std::set<std::string> done = finished_runs(csv, spec, has_header);
  // A shard: its slice of the runs only, in a directory of its own (tools/study_shard.hpp).
  if (opt.shard.whole()) {
    refuse_shard_dir(opt.out);
  } else {
    prepare_shard_dir(opt.out, opt.shard, opt.study, spec, runs);
  }
  std::vector<const StudyRun*> todo;
  for (const auto& r : runs) {
    if (opt.shard.holds(r.index) && !done.count(r.key)) todo.push_back(&r);
  }
  write_study_json(opt.out, spec);
  std::FILE* out = std::fopen(csv.c_str(), "ab");
  if (out == nullptr) throw std::runtime_error("cannot write " + csv.string());
  if (!has_header) {
    std::fprintf(out, "%s\n", csv_header_line(spec).c_str());
    std::fflush(out);
  }
  sum.skipped = sum.total - todo.size();
  runtime::install_stop_handlers();
  unsigned jobs = opt.jobs > 0 ? static_cast<unsigned>(opt.jobs) : std::max(1u, std::thread::hardware_concurrency());
  jobs = std::min<unsigned>(jobs, static_cast<unsigned>(std::max<size_t>(1, todo.size())));
  const PoolResult pr = run_pool(spec, todo, runner, jobs, opt.progress, out);
  std::fclose(out);
  sum.ran = pr.finished - pr.failed;
  sum.failed = pr.failed;
  sum.interrupted = runtime::stop_requested() && pr.finished < todo.size();
  sum.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return sum;
}

}  // namespace cefc::tools
