#include "tools/study.hpp"

#include "core/bounds.hpp"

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
#include "io/build_info.hpp"
#include "io/scenario_io.hpp"
#include "sim/netem_network.hpp"
#include "sim/simulator.hpp"
#include "runtime/progress.hpp"
#include "runtime/stop_signal.hpp"

namespace cefc::tools {

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

[[noreturn]] void fail(const std::string& source, const std::string& msg) {
  throw std::invalid_argument(source + ": " + msg);
}

// A value as --set takes it (YAML text): quoted strings stay quoted, so "" and "1" keep
// their type; sequences and maps in flow style.
std::string yaml_text(const YAML::Node& n) {
  if (n.IsScalar() && (n.Tag() == "!" || n.Scalar().empty())) {
    YAML::Emitter e;
    e << YAML::DoubleQuoted << n.Scalar();
    return e.c_str();
  }
  if (n.IsNull()) return "null";
  YAML::Emitter e;
  e << YAML::Flow << n;
  return e.c_str();
}
std::string label_text(const YAML::Node& n) {
  if (n.IsScalar()) return n.Scalar();
  YAML::Emitter e;
  e << YAML::Flow << n;
  return e.c_str();
}

fs::path resolve(const std::string& p, const fs::path& dir) {
  const fs::path path(p);
  if (path.is_absolute()) return path;
  if (fs::exists(dir / path)) return dir / path;
  return path;  // relative to the current directory (the repository root)
}

std::vector<std::pair<std::string, std::string>> read_sets(const YAML::Node& m, const std::string& key,
                                                           const std::string& source) {
  std::vector<std::pair<std::string, std::string>> out;
  if (!m) return out;
  if (!m.IsMap()) fail(source, key + ": expected a map {key.path: value, ...}");
  for (const auto& kv : m) out.emplace_back(kv.first.Scalar(), yaml_text(kv.second));
  return out;
}

StudyCase read_case(const YAML::Node& c, const std::string& key, const fs::path& dir,
                    const std::string& source) {
  if (!c.IsMap() || !c["name"]) fail(source, key + ": expected {name, set: {...}, base: FILE}");
  StudyCase sc;
  for (const auto& kv : c) {
    const std::string k = kv.first.Scalar();
    if (k != "name" && k != "set" && k != "base") {
      fail(source, "unknown key \"" + key + "." + k + "\" (allowed: name, set, base)");
    }
  }
  sc.name = c["name"].Scalar();
  if (c["base"]) sc.base = resolve(c["base"].Scalar(), dir);
  sc.sets = read_sets(c["set"], key + ".set", source);
  return sc;
}

bool is_chain_key(const std::string& k) { return k == "chain" || k.rfind("chain.", 0) == 0; }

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

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) {
    if (c == '"') q += '"';
    q += c == '\n' ? ' ' : c;
  }
  return q + "\"";
}

std::string num(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

std::string law_label(const core::LawParams& law) {
  switch (law.kind) {
    case core::LawKind::kCoupled: return "coupled q=" + num(law.q);
    case core::LawKind::kAdaptive: return "adaptive kd=" + num(law.kd);
    case core::LawKind::kMeet: return "meet beta=" + num(law.beta) + " vtrack=" + num(law.vtrack);
    case core::LawKind::kBaseline: break;
  }
  return "baseline";
}

}  // namespace

StudySpec load_study_string(const std::string& text, const fs::path& dir, const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    fail(source, std::string("YAML: ") + e.what());
  }
  if (!root.IsMap()) fail(source, "expected a map with base, grid, cases");
  for (const auto& kv : root) {
    const std::string k = kv.first.Scalar();
    if (k != "base" && k != "grid" && k != "cases" && k != "set") {
      fail(source, "unknown key \"" + k + "\" (allowed: base, set, grid, cases)");
    }
  }
  StudySpec s;
  if (!root["base"]) fail(source, "base: required (a scenario file such as scenarios/paper.yaml)");
  s.base = resolve(root["base"].Scalar(), dir);
  s.sets = read_sets(root["set"], "set", source);
  if (const auto g = root["grid"]) {
    if (!g.IsMap()) fail(source, "grid: expected a map {key.path: [values], ...}");
    for (const auto& kv : g) {
      StudyAxis a;
      a.key = kv.first.Scalar();
      const std::string key = "grid." + a.key;
      if (!kv.second.IsSequence() || kv.second.size() == 0) fail(source, key + ": expected a non-empty list");
      for (const auto& v : kv.second) {
        a.values.push_back(yaml_text(v));
        a.labels.push_back(label_text(v));
        if (a.key.rfind("netem.", 0) == 0 && !v.IsScalar()) fail(source, key + ": netem fragments are strings");
      }
      s.grid.push_back(std::move(a));
    }
  }
  if (const auto c = root["cases"]) {
    if (c.IsSequence()) {
      StudyDimension d{"case", {}};
      for (size_t j = 0; j < c.size(); ++j) {
        d.cases.push_back(read_case(c[j], "cases[" + std::to_string(j) + "]", dir, source));
      }
      s.dimensions.push_back(std::move(d));
    } else if (c.IsMap()) {
      for (const auto& kv : c) {
        StudyDimension d{kv.first.Scalar(), {}};
        const std::string key = "cases." + d.name;
        if (!kv.second.IsSequence() || kv.second.size() == 0) fail(source, key + ": expected a non-empty list");
        for (size_t j = 0; j < kv.second.size(); ++j) {
          d.cases.push_back(read_case(kv.second[j], key + "[" + std::to_string(j) + "]", dir, source));
        }
        s.dimensions.push_back(std::move(d));
      }
    } else {
      fail(source, "cases: expected a list of {name, set} or a map of such lists");
    }
  }
  for (const auto& d : s.dimensions) {
    std::set<std::string> case_names;
    for (const auto& c : d.cases) {
      if (!case_names.insert(c.name).second) {
        fail(source, "cases." + d.name + ": the name \"" + c.name + "\" is given twice (names make the run keys)");
      }
    }
  }
  for (const auto& a : s.grid) {
    std::set<std::string> labels;
    for (const auto& l : a.labels) {
      if (!labels.insert(l).second) fail(source, "grid." + a.key + ": the value \"" + l + "\" is given twice");
    }
  }
  std::set<std::string> names;
  for (const auto& c : swept_columns(s)) {
    if (!names.insert(c).second) fail(source, "\"" + c + "\" is swept twice");
  }
  const auto header = csv_header(StudySpec{});
  for (const auto& c : names) {
    if (c == "run_key" || std::find(header.begin(), header.end(), c) != header.end()) {
      fail(source, "\"" + c + "\" names a runs.csv metric column; give the case dimension another name");
    }
  }
  return s;
}

StudySpec load_study(const fs::path& file) {
  std::ifstream in(file);
  if (!in) throw std::invalid_argument(file.string() + ": cannot read the study file");
  std::stringstream ss;
  ss << in.rdbuf();
  return load_study_string(ss.str(), file.parent_path(), file.string());
}

std::vector<std::string> swept_columns(const StudySpec& spec) {
  std::vector<std::string> c;
  for (const auto& d : spec.dimensions) c.push_back(d.name);
  for (const auto& a : spec.grid) c.push_back(a.key);
  return c;
}

std::vector<StudyRun> expand(const StudySpec& spec) {
  // Mixed-radix counter over the dimensions, then the grid (last fastest).
  std::vector<size_t> radix;
  for (const auto& d : spec.dimensions) radix.push_back(d.cases.size());
  for (const auto& a : spec.grid) radix.push_back(a.values.size());
  const auto cols = swept_columns(spec);
  size_t total = 1;
  for (size_t r : radix) {
    if (r > 0 && total > kMaxStudyRuns / r) total = kMaxStudyRuns + 1;  // no overflow
    else total *= r;
  }
  if (total > kMaxStudyRuns) {
    throw std::invalid_argument("study: the grid and cases make more than " + std::to_string(kMaxStudyRuns) +
                                " runs (the product of the list lengths; allowed up to " +
                                std::to_string(kMaxStudyRuns) + "): split the study");
  }
  std::vector<StudyRun> runs;
  runs.reserve(total);
  std::vector<size_t> idx(radix.size(), 0);
  for (size_t run = 0; run < total; ++run) {
    StudyRun r;
    r.base = spec.base;
    std::vector<std::pair<std::string, std::string>> sets = spec.sets;
    for (size_t d = 0; d < spec.dimensions.size(); ++d) {
      const StudyCase& c = spec.dimensions[d].cases[idx[d]];
      if (c.base) r.base = *c.base;
      sets.insert(sets.end(), c.sets.begin(), c.sets.end());
      r.columns.push_back(c.name);
    }
    std::string fragments;
    for (size_t g = 0; g < spec.grid.size(); ++g) {
      const StudyAxis& a = spec.grid[g];
      const size_t v = idx[spec.dimensions.size() + g];
      r.columns.push_back(a.labels[v]);
      if (a.key.rfind("netem.", 0) == 0) {
        if (!a.labels[v].empty()) {
          if (!fragments.empty()) fragments += ' ';
          fragments += a.labels[v];
        }
      } else {
        sets.emplace_back(a.key, a.values[v]);
      }
    }
    if (!fragments.empty()) {
      // appended to the network.default in force (the last one set, if any)
      std::string def;
      for (const auto& [k, v] : sets) {
        if (k == "network.default") def = YAML::Load(v).as<std::string>("");
      }
      YAML::Emitter e;
      e << YAML::DoubleQuoted << (def.empty() ? fragments : def + " " + fragments);
      sets.emplace_back("network.default", e.c_str());
    }
    for (const auto& [k, v] : sets) {
      r.sets.push_back(k + "=" + v);
      r.chain = r.chain || is_chain_key(k);
    }
    for (size_t j = 0; j < cols.size(); ++j) {
      if (j) r.key += ';';
      r.key += cols[j];
      r.key += '=';
      r.key += r.columns[j];
    }
    runs.push_back(std::move(r));
    for (size_t d = radix.size(); d-- > 0;) {
      if (++idx[d] < radix[d]) break;
      idx[d] = 0;
    }
  }
  return runs;
}

core::Scenario run_scenario(const StudyRun& run,
                            const std::function<const std::string&(const fs::path&)>& read) {
  const std::string& text = read(run.base);
  std::vector<std::string> sets = run.sets;
  sets.push_back("record.every=0");
  const std::string source = run.base.string() + " [" + run.key + "]";
  return io::load_scenario_string(run.chain ? drop_robots(text) : text, sets, source);
}

RunOutcome simulate_outcome(const core::Scenario& scenario) {
  const auto t0 = std::chrono::steady_clock::now();
  core::Scenario sc = scenario;
  sc.record_every = 0;  // the simulator's metrics are on the true errors
  auto net = sim::make_sample_network(sc);
  const sim::RunResult r = sim::Simulator(sc).run(nullptr, net.get());
  RunOutcome o;
  o.law = law_label(sc.law);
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

std::vector<std::string> csv_header(const StudySpec& spec) {
  std::vector<std::string> h{"run_key"};
  for (const auto& c : swept_columns(spec)) h.push_back(c);
  for (const char* c : {"law_label", "n", "network", "silent_after", "formation_time_s", "leader_iae",
                        "leader_rms", "leader_max_error", "max_follower_error", "final_max_error",
                        "converged", "finite", "steps", "hold_steps", "tail_steps", "nonfinite_steps",
                        "samples_sent", "samples_delivered", "wall_ms", "bound_leader_on_reference_s",
                        "bound_chain_free_s", "ratio_leader_on_reference", "ratio_chain_free"}) {
    h.emplace_back(c);
  }
  return h;
}

std::string csv_row(const StudyRun& run, const RunOutcome& o) {
  std::vector<std::string> f{run.key};
  f.insert(f.end(), run.columns.begin(), run.columns.end());
  f.push_back(o.law);
  f.push_back(std::to_string(o.n));
  f.push_back(o.network);
  f.push_back(std::to_string(o.silent_after));
  f.push_back(o.formation_time_s ? num(*o.formation_time_s) : "");
  for (double v : {o.leader_iae, o.leader_rms, o.leader_max_error, o.max_follower_error, o.final_max_error}) {
    f.push_back(num(v));
  }
  f.push_back(o.converged ? "1" : "0");
  f.push_back(o.finite ? "1" : "0");
  for (std::int64_t v : {o.steps, o.hold_steps, o.tail_steps, o.nonfinite_steps}) f.push_back(std::to_string(v));
  f.push_back(std::to_string(o.sent));
  f.push_back(std::to_string(o.delivered));
  f.push_back(num(o.wall_ms));
  f.push_back(o.bound_ref_s ? num(*o.bound_ref_s) : "");
  f.push_back(num(o.bound_free_s));
  const auto ra = core::bound_ratio(o.converged, o.formation_time_s, o.bound_ref_s);
  const auto rf = core::bound_ratio(o.converged, o.formation_time_s, o.bound_free_s);
  f.push_back(ra ? num(*ra) : "");
  f.push_back(rf ? num(*rf) : "");
  std::string line;
  for (size_t j = 0; j < f.size(); ++j) {
    if (j) line += ',';
    line += csv_field(f[j]);
  }
  return line;
}

std::vector<std::string> csv_split(const std::string& line) {
  std::vector<std::string> out(1);
  bool quoted = false;
  for (size_t j = 0; j < line.size(); ++j) {
    const char c = line[j];
    if (quoted) {
      if (c == '"' && j + 1 < line.size() && line[j + 1] == '"') {
        out.back() += '"';
        ++j;
      } else if (c == '"') {
        quoted = false;
      } else {
        out.back() += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      out.emplace_back();
    } else if (c != '\r') {
      out.back() += c;
    }
  }
  return out;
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

}  // namespace

StudySummary run_study(const StudyOptions& opt) { return run_study(opt, StudyRunner{}); }

StudySummary run_study(const StudyOptions& opt, const StudyRunner& runner) {
  const auto t0 = std::chrono::steady_clock::now();
  const StudySpec spec = load_study(opt.study);
  const std::vector<StudyRun> runs = expand(spec);
  // Base files are read once, before the threads start.
  std::map<fs::path, std::string> texts;
  for (const auto& r : runs) {
    if (texts.count(r.base)) continue;
    std::ifstream in(r.base);
    if (!in) throw std::invalid_argument(opt.study.string() + ": base " + r.base.string() + ": cannot read");
    std::stringstream ss;
    ss << in.rdbuf();
    texts[r.base] = ss.str();
  }
  const auto read = [&texts](const fs::path& p) -> const std::string& { return texts.at(p); };
  // Every run's scenario (and its network specs) is checked before the first starts.
  for (const StudyRun& r : runs) (void)sim::make_sample_network(run_scenario(r, read));
  if (opt.check_only) {
    StudySummary sum;
    sum.total = runs.size();
    return sum;
  }

  std::error_code ec;
  fs::create_directories(opt.out, ec);
  if (ec) throw std::runtime_error("cannot create " + opt.out.string() + ": " + ec.message());

  // Resume: the keys already in runs.csv (with the same header) are done.
  const fs::path csv = opt.out / "runs.csv";
  const auto header = csv_header(spec);
  std::string header_line;
  for (size_t j = 0; j < header.size(); ++j) {
    if (j) header_line += ',';
    header_line += csv_field(header[j]);
  }
  std::set<std::string> done;
  bool has_header = false;
  if (std::ifstream in(csv); in) {
    std::string line;
    while (std::getline(in, line)) {
      if (line.empty()) continue;
      if (!has_header) {
        if (line != header_line) {
          throw std::invalid_argument(csv.string() + " holds another study's runs (its header differs); "
                                      "use another --out or remove it");
        }
        has_header = true;
        continue;
      }
      const auto f = csv_split(line);
      if (f.size() == header.size()) done.insert(f[0]);  // a torn last line is run again
    }
  }
  std::vector<const StudyRun*> todo;
  for (const auto& r : runs) {
    if (!done.count(r.key)) todo.push_back(&r);
  }

  std::FILE* out = std::fopen(csv.c_str(), "ab");
  if (out == nullptr) throw std::runtime_error("cannot write " + csv.string());
  if (!has_header) {
    std::fprintf(out, "%s\n", header_line.c_str());
    std::fflush(out);
  }

  StudySummary sum;
  sum.total = runs.size();
  sum.skipped = runs.size() - todo.size();
  runtime::install_stop_handlers();
  unsigned jobs = opt.jobs > 0 ? static_cast<unsigned>(opt.jobs) : std::max(1u, std::thread::hardware_concurrency());
  jobs = std::min<unsigned>(jobs, static_cast<unsigned>(std::max<size_t>(1, todo.size())));
  std::atomic<size_t> next{0};
  std::mutex mu;
  size_t finished = 0, failed = 0;
  std::vector<std::string> errors;
  Progress bar(todo.size(), opt.progress && !todo.empty());
  auto worker = [&] {
    for (;;) {
      if (runtime::stop_requested()) return;
      const size_t j = next.fetch_add(1);
      if (j >= todo.size()) return;
      const StudyRun& run = *todo[j];
      std::string row, err;
      try {
        const core::Scenario sc = run_scenario(run, read);
        RunOutcome o;
        if (runner) {
          o = runner(sc, run);  // the metrics; the run's identity as in process
          o.law = law_label(sc.law);
          o.n = sc.n();
          o.network = sc.network.default_spec;
          o.silent_after = sc.fallback.silent_after;
          const core::FormationBounds b = core::formation_bounds(sc);
          o.bound_ref_s = b.leader_on_reference_s;
          o.bound_free_s = b.chain_free_s;
        } else {
          o = simulate_outcome(sc);
        }
        row = csv_row(run, o);
      } catch (const std::exception& e) {
        err = run.key + ": " + e.what();
      }
      std::lock_guard<std::mutex> lock(mu);
      if (err.empty()) {
        std::fprintf(out, "%s\n", row.c_str());
        std::fflush(out);  // each finished run is on disk before the next is counted
      } else {
        ++failed;
        if (errors.size() < 5) errors.push_back(err);
      }
      ++finished;
      bar.update(finished, failed);
    }
  };
  std::vector<std::thread> pool;
  for (unsigned t = 0; t < jobs; ++t) pool.emplace_back(worker);
  for (auto& t : pool) t.join();
  bar.finish(finished, failed);
  std::fclose(out);
  for (const auto& e : errors) std::fprintf(stderr, "cefc study: run failed: %s\n", e.c_str());
  sum.ran = finished - failed;
  sum.failed = failed;
  sum.interrupted = runtime::stop_requested() && finished < todo.size();
  sum.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return sum;
}

}  // namespace cefc::tools
