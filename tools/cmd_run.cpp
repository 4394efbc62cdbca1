// `cefc run SCENARIO.yaml --out DIR [--mode lockstep|realtime]`: the chain distributed,
// one process per robot over Cyclone DDS on loopback, results through the one writer
// (io/) in the same layout as `cefc sim`:
//
//   DIR/scenario.yaml     the scenario after --set, as every child reads it
//   DIR/dds.xml           make_config_xml: 127.0.0.1, no multicast, unicast peer
//   DIR/logs/<name>.log   each child's stdout and stderr; DIR/logs/pids.txt (name pid)
//   DIR/ready/            readiness files the children create (agent_<i>, plant)
//   DIR/robot_<i>.csv     each process's own rows (plant: robot 0; agent i: robot i)
//   DIR/agent_<i>.json, DIR/plant.json   per-process counters
//   DIR/trajectory.csv, summary.json, figures/, report.md   merged, as `cefc sim`
//
// Stages: start (plant + n agents) -> wait until every ready file exists -> run until
// the plant ends (progress of simulated time on stderr) -> stop the agents (SIGTERM,
// SIGKILL after 3 s) -> merge and write. Ctrl-C at any stage stops every child and
// still writes what was recorded.
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "core/metrics.hpp"
#include "idl/config.hpp"
#include "io/results.hpp"
#include "io/scenario_io.hpp"
#include "io/trajectory_csv.hpp"
#include "tools/commands.hpp"
#include "tools/process.hpp"
#include "tools/stop_signal.hpp"

namespace cefc::tools {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

struct RunOptions {
  std::string scenario;
  std::string out;
  std::string mode = "lockstep";
  std::vector<std::string> sets;
  int domain = -1;
  double timeout_s = 0.0;         // whole run, wall clock; 0 = none
  double start_timeout_s = 30.0;  // until every process has matched
  double stop_grace_s = 3.0;
  bool no_figures = false;
  bool quiet = false;
};

// Domains cefc run picks by itself: below the ephemeral port range and away from the
// tests' ids (integration 91-199, idl unit tests 215-229).
constexpr int kAutoDomainFirst = 20;
constexpr int kAutoDomainCount = 70;
// The agents' realtime control rate (cefc-agent's --control-hz default): realtime rows
// are recorded on this grid, not on the scenario's dt.
constexpr double kRealtimeControlHz = 50.0;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

std::string fmt(double v, int precision = 4) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", precision, v);
  return buf;
}

// A domain's first unicast discovery port (participant index 0) is free on 127.0.0.1:
// no other run on this host uses the domain yet.
bool domain_port_free(int domain) {
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  if (fd < 0) return true;
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = htons(static_cast<std::uint16_t>(7400 + 250 * domain + 10));
  const bool ok = ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0;
  ::close(fd);
  return ok;
}

int pick_domain(int requested) {
  if (requested >= 0) {
    if (requested > dds::kMaxDomainId) {
      throw std::invalid_argument("--domain = " + std::to_string(requested) + " (allowed: 0.." +
                                  std::to_string(dds::kMaxDomainId) + ")");
    }
    return requested;
  }
  const int start = static_cast<int>(::getpid() % kAutoDomainCount);
  for (int j = 0; j < kAutoDomainCount; ++j) {
    const int d = kAutoDomainFirst + (start + j) % kAutoDomainCount;
    if (domain_port_free(d)) return d;
  }
  return kAutoDomainFirst + start;
}

// The executables live next to cefc when installed, or in the build tree's agent/ and
// plant/ beside tools/. CEFC_AGENT / CEFC_PLANT override.
fs::path find_executable(const std::string& name, const std::string& subdir, const char* env) {
  std::vector<fs::path> candidates;
  if (const char* e = std::getenv(env); e != nullptr && *e != '\0') candidates.emplace_back(e);
  const fs::path self = self_exe_dir();
  if (!self.empty()) {
    candidates.push_back(self / name);
    candidates.push_back(self / ".." / subdir / name);
    candidates.push_back(self / ".." / "bin" / name);
  }
  std::string tried;
  for (const auto& c : candidates) {
    std::error_code ec;
    if (fs::is_regular_file(c, ec) && ::access(c.c_str(), X_OK) == 0) {
      return fs::weakly_canonical(c, ec);
    }
    tried += (tried.empty() ? "" : ", ") + c.lexically_normal().string();
  }
  throw std::runtime_error(name + " not found (looked in: " + tried + "; set " + env +
                           " or build the target " + name + ")");
}

std::string tail(const fs::path& file, size_t max_lines) {
  std::ifstream in(file);
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) {
    lines.push_back(l);
    if (lines.size() > max_lines) lines.erase(lines.begin());
  }
  std::string s;
  for (const auto& l : lines) s += "    " + l + "\n";
  return s;
}

std::optional<nlohmann::json> read_json(const fs::path& file) {
  std::ifstream in(file);
  if (!in) return std::nullopt;
  try {
    return nlohmann::json::parse(in);
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

// Counts the rows of a growing CSV incrementally (newlines after the header).
class RowCounter {
 public:
  explicit RowCounter(fs::path file) : file_(std::move(file)) {}
  std::int64_t rows() {
    std::FILE* f = std::fopen(file_.c_str(), "rb");
    if (f == nullptr) return 0;
    if (std::fseek(f, offset_, SEEK_SET) == 0) {
      char buf[65536];
      size_t got = 0;
      while ((got = std::fread(buf, 1, sizeof buf, f)) > 0) {
        lines_ += std::count(buf, buf + got, '\n');
        offset_ += static_cast<long>(got);
      }
    }
    std::fclose(f);
    return lines_ > 0 ? lines_ - 1 : 0;
  }

 private:
  fs::path file_;
  long offset_ = 0;
  std::int64_t lines_ = 0;
};

class ProgressBar {
 public:
  ProgressBar(bool enabled, double total_s) : enabled_(enabled), total_(total_s) {}
  void show(double t_s) {
    if (!enabled_) return;
    const double f = total_ > 0 ? std::clamp(t_s / total_, 0.0, 1.0) : 0.0;
    const int width = 40;
    const int filled = static_cast<int>(f * width);
    std::fprintf(stderr, "\r[%s%s] %5.1f%%  t = %.2f / %.2f s", std::string(static_cast<size_t>(filled), '#').c_str(),
                 std::string(static_cast<size_t>(width - filled), ' ').c_str(), 100.0 * f, t_s, total_);
    std::fflush(stderr);
    shown_ = true;
  }
  void done() {
    if (shown_) std::fprintf(stderr, "\n");
    shown_ = false;
  }

 private:
  bool enabled_;
  double total_;
  bool shown_ = false;
};

struct Merged {
  std::vector<io::TrajectoryRow> rows;
  std::vector<std::string> problems;  // robot files missing or unreadable
  std::int64_t recorded_steps = 0;
};

// Every robot_<i>.csv, rows ordered by step then robot (the `cefc sim` order).
Merged merge_rows(const fs::path& out, int n) {
  Merged m;
  for (int i = 0; i <= n; ++i) {
    const fs::path f = out / ("robot_" + std::to_string(i) + ".csv");
    std::error_code ec;
    if (!fs::exists(f, ec)) {
      m.problems.push_back(f.filename().string() + " missing");
      continue;
    }
    try {
      auto rows = io::read_trajectory_csv(f);
      m.rows.insert(m.rows.end(), rows.begin(), rows.end());
    } catch (const std::exception& e) {
      m.problems.push_back(e.what());
    }
  }
  std::stable_sort(m.rows.begin(), m.rows.end(), [](const auto& a, const auto& b) {
    return a.t < b.t || (a.t == b.t && a.robot < b.robot);
  });
  return m;
}

core::LawOutput law_of(const io::TrajectoryRow& r) {
  core::LawOutput o;
  o.e = r.e;
  o.E = r.E;
  o.q = r.q;
  // eq. (14), in the law's own order of operations (core/laws.hpp) for the same bits.
  o.V = r.q == 0.0 ? 0.5 * r.E.squaredNorm() : 0.5 * (1.0 / (1.0 + r.q)) * r.E.squaredNorm();
  return o;
}

// Metrics over the recorded steps: rows grouped by step (t / (dt * every)), a robot
// missing from a step keeps its last row (realtime rows are not aligned in time).
std::optional<core::Metrics> metrics_of(const core::Scenario& sc, double dt_rec, Merged& m) {
  const int n = sc.n();
  if (sc.record_every <= 0 || m.rows.empty()) return std::nullopt;
  core::MetricsAccumulator acc(n, dt_rec, sc.threshold);
  std::vector<core::LawOutput> held(static_cast<size_t>(n) + 1);
  std::vector<bool> seen(static_cast<size_t>(n) + 1, false);
  int seen_count = 0;  // robots with a row so far
  std::int64_t k = 0;
  size_t j = 0;
  while (j < m.rows.size()) {
    const auto bucket = std::llround(m.rows[j].t / dt_rec);
    for (; j < m.rows.size() && std::llround(m.rows[j].t / dt_rec) == bucket; ++j) {
      const auto& r = m.rows[j];
      if (r.robot < 1 || r.robot > n) continue;
      const auto i = static_cast<size_t>(r.robot);
      held[i] = law_of(r);
      if (!seen[i]) {
        seen[i] = true;
        ++seen_count;
      }
    }
    if (seen_count == n) acc.add(k++, held.data());
  }
  m.recorded_steps = k;
  if (k == 0) return std::nullopt;
  return acc.finish();
}

struct Stage {
  bool interrupted = false;
  bool failed = false;
  std::string error;  // the first failure, one line
};

int run_distributed(const RunOptions& o) {
  const auto t0 = Clock::now();
  if (o.mode != "lockstep" && o.mode != "realtime") {
    throw std::invalid_argument("--mode = \"" + o.mode + "\" (allowed: lockstep, realtime)");
  }
  if (!(o.start_timeout_s > 0)) {
    throw std::invalid_argument("--start-timeout = " + fmt(o.start_timeout_s) + " (must be > 0)");
  }
  const core::Scenario sc = io::load_scenario(o.scenario, o.sets);
  sc.validate();
  const int n = sc.n();
  const fs::path out = fs::absolute(o.out);
  const fs::path logs = out / "logs", ready = out / "ready";
  std::error_code ec;
  fs::create_directories(logs, ec);
  if (ec) throw std::runtime_error("cannot create " + logs.string() + ": " + ec.message());
  fs::remove_all(ready, ec);
  fs::create_directories(ready, ec);
  for (int i = 0; i <= n; ++i) fs::remove(out / ("robot_" + std::to_string(i) + ".csv"), ec);
  fs::remove(out / "trajectory.csv", ec);

  const fs::path agent_exe = find_executable("cefc-agent", "agent", "CEFC_AGENT");
  const fs::path plant_exe = find_executable("cefc-plant", "plant", "CEFC_PLANT");

  // One scenario file for every child: the loaded one, overrides applied (exact
  // round trip, io/scenario_io.hpp).
  const fs::path scenario_file = out / "scenario.yaml";
  {
    std::ofstream f(scenario_file);
    f << io::scenario_to_yaml(sc);
    if (!f) throw std::runtime_error("cannot write " + scenario_file.string());
  }
  const int domain = pick_domain(o.domain);
  dds::ConfigOptions cfg;
  cfg.domain_id = domain;
  cfg.participants = std::min(n + 2, dds::kMaxParticipantIndex);  // plant + n agents + a probe
  const fs::path dds_xml = out / "dds.xml";
  dds::write_config_file(dds_xml.string(), cfg);

  install_stop_handlers();
  ProcessSupervisor sup;
  std::vector<std::string> common{"--scenario", scenario_file.string(), "--out", out.string(),
                                  "--mode", o.mode, "--domain", std::to_string(domain),
                                  "--dds-config", dds_xml.string(), "--ready-dir", ready.string()};
  {
    std::vector<std::string> argv{plant_exe.string()};
    argv.insert(argv.end(), common.begin(), common.end());
    argv.insert(argv.end(), {"--robots", "all", "--start-timeout-ms",
                             std::to_string(static_cast<long>(o.start_timeout_s * 1000.0) + 5000)});
    sup.spawn("plant", argv, logs / "plant.log");
  }
  for (int i = 1; i <= n; ++i) {
    std::vector<std::string> argv{agent_exe.string()};
    argv.insert(argv.end(), common.begin(), common.end());
    argv.insert(argv.end(), {"--id", std::to_string(i)});
    sup.spawn("agent_" + std::to_string(i), argv, logs / ("agent_" + std::to_string(i) + ".log"));
  }
  {
    std::ofstream pids(logs / "pids.txt");
    for (const auto& c : sup.children()) pids << c.name << ' ' << c.pid << '\n';
  }
  const size_t plant = 0;

  Stage st;
  auto check_children = [&](bool plant_may_end) {
    sup.poll();
    for (size_t c = 0; c < sup.children().size(); ++c) {
      const Child& ch = sup.child(c);
      if (ch.running() || ch.signalled_by_us) continue;
      // Once the plant may end, a clean exit is a normal end (the run is over).
      if (plant_may_end && ch.exit->ok()) continue;
      if (!st.failed) {
        st.failed = true;
        st.error = ch.name + " ended early (" + ch.exit->describe() + "); its log " +
                   ch.log.string() + " ends with:\n" + tail(ch.log, 8);
      }
    }
  };

  // Stage 1: every agent matched its neighbours and the plant, and the plant started.
  const auto t_start = Clock::now();
  double ready_s = -1.0;
  for (;;) {
    if (stop_requested()) {
      st.interrupted = true;
      break;
    }
    check_children(false);
    if (st.failed) break;
    std::vector<int> missing;
    for (int i = 1; i <= n; ++i) {
      if (!fs::exists(ready / ("agent_" + std::to_string(i)), ec)) missing.push_back(i);
    }
    const bool plant_ready = fs::exists(ready / "plant", ec);
    if (missing.empty() && plant_ready) {
      ready_s = seconds_since(t_start);
      break;
    }
    if (seconds_since(t_start) > o.start_timeout_s) {
      std::string who;
      for (int i : missing) who += (who.empty() ? "" : ", ") + std::to_string(i);
      st.failed = true;
      st.error = missing.empty()
                     ? "the plant did not start step 0 within " + fmt(o.start_timeout_s) +
                           " s (see " + (logs / "plant.log").string() + ")"
                     : "robot" + std::string(missing.size() > 1 ? "s " : " ") + who +
                           " did not match their neighbours and the plant within " +
                           fmt(o.start_timeout_s) + " s (domain " + std::to_string(domain) +
                           "; see " + logs.string() + "/agent_<i>.log)";
      break;
    }
    std::this_thread::sleep_for(milliseconds(10));
  }

  // Stage 2: run until the plant ends.
  const auto t_run = Clock::now();
  const double t_total = static_cast<double>(sc.steps()) * sc.dt;
  ProgressBar bar(!o.quiet && ::isatty(2) != 0, t_total);
  RowCounter plant_rows(out / "robot_0.csv");
  const bool realtime = o.mode == "realtime";
  const double dt_rec = (realtime ? 1.0 / kRealtimeControlHz : sc.dt) * std::max(sc.record_every, 1);
  // Simulated time: the plant's recorded rows in lockstep; the wall clock in realtime.
  auto sim_time = [&] {
    return realtime ? seconds_since(t_run) : static_cast<double>(plant_rows.rows()) * dt_rec;
  };
  if (!st.failed && !st.interrupted) {
    auto last_bar = Clock::now() - milliseconds(1000);
    for (;;) {
      if (stop_requested()) {
        st.interrupted = true;
        break;
      }
      check_children(true);
      if (st.failed) break;
      if (!sup.child(plant).running()) {
        if (!sup.child(plant).exit->ok()) {
          st.failed = true;
          st.error = "plant failed (" + sup.child(plant).exit->describe() + "); its log ends with:\n" +
                     tail(sup.child(plant).log, 8);
        }
        break;
      }
      if (o.timeout_s > 0 && seconds_since(t0) > o.timeout_s) {
        st.failed = true;
        st.error = "run timed out after " + fmt(o.timeout_s) + " s (--timeout)";
        break;
      }
      if (Clock::now() - last_bar >= milliseconds(200)) {
        if (sc.record_every > 0 || realtime) bar.show(sim_time());
        last_bar = Clock::now();
      }
      std::this_thread::sleep_for(milliseconds(10));
    }
    if (!st.failed && !st.interrupted && (sc.record_every > 0 || realtime)) bar.show(sim_time());
  }
  bar.done();
  const double run_s = seconds_since(t_run);

  // Stage 3: stop everyone (the plant first, so no agent waits on a step that will not
  // come while we are stopping it).
  const auto grace = milliseconds(static_cast<long>(o.stop_grace_s * 1000.0));
  if (sup.child(plant).running()) sup.stop(plant, grace);
  sup.stop_all(grace);
  if (stop_requested()) st.interrupted = true;

  // Stage 4: merge and write, whatever happened.
  Merged merged = merge_rows(out, n);
  {
    io::TrajectoryCsvWriter csv(out / "trajectory.csv");
    for (const auto& r : merged.rows) {
      core::LawOutput law;
      law.e = r.e;
      law.E = r.E;
      law.q = r.q;
      csv.write_row(r.t, r.robot, r.pose, r.v, law);
    }
    csv.flush();
  }
  std::optional<core::Metrics> metrics = metrics_of(sc, dt_rec, merged);

  nlohmann::json procs = nlohmann::json::array();
  bool child_failed = false;
  std::int64_t plant_steps = -1;
  for (size_t c = 0; c < sup.children().size(); ++c) {
    const Child& ch = sup.child(c);
    const ChildExit ex = ch.exit.value_or(ChildExit{});
    // Stopped at our request: a clean exit (0) is expected; a SIGKILL after the grace
    // period means it did not stop by itself.
    if (!ex.ok()) child_failed = true;
    nlohmann::json p{{"name", ch.name}, {"pid", ch.pid}, {"exit", ex.describe()},
                     {"exit_code", ex.code}, {"signal", ex.signal},
                     {"stopped_by_run", ch.signalled_by_us}, {"log", ch.log.string()}};
    const fs::path counters = out / (c == plant ? "plant.json" : ch.name + ".json");
    if (auto j = read_json(counters)) {
      p["counters"] = *j;
      if (c == plant && j->is_object()) {
        for (const char* key : {"steps", "steps_completed", "ticks"}) {
          if (j->contains(key) && (*j)[key].is_number_integer()) {
            plant_steps = (*j)[key].get<std::int64_t>();
            break;
          }
        }
      }
    } else {
      p["counters"] = nullptr;
    }
    procs.push_back(std::move(p));
  }
  if (child_failed && !st.failed && !st.interrupted) {
    st.failed = true;
    for (const auto& c : sup.children()) {
      if (c.exit && !c.exit->ok()) {
        st.error = c.name + " did not exit cleanly (" + c.exit->describe() + "; see " + c.log.string() + ")";
        break;
      }
    }
  }
  if (!merged.problems.empty() && !st.failed && !st.interrupted) {
    st.failed = true;
    st.error = "records incomplete: " + merged.problems.front();
  }

  io::RunInfo info;
  info.command = "run";
  info.wall_time_s = seconds_since(t0);
  info.interrupted = st.interrupted;
  const std::int64_t steps_recorded = merged.recorded_steps * std::max(sc.record_every, 1);
  if (st.interrupted || st.failed) {
    info.steps_completed = plant_steps >= 0 ? plant_steps : steps_recorded;
  }
  if (metrics && !metrics->finite) info.nonfinite_steps = 1;
  const double steps_run = static_cast<double>(plant_steps >= 0 ? plant_steps : steps_recorded);
  info.extra["distributed"] = {
      {"mode", o.mode},
      {"domain", domain},
      {"dds_config", dds_xml.string()},
      {"processes", procs},
      {"start_to_ready_s", ready_s >= 0 ? nlohmann::json(ready_s) : nlohmann::json(nullptr)},
      {"run_s", run_s},
      {"steps_per_s", run_s > 0 ? steps_run / run_s : 0.0},
      {"rows", merged.rows.size()},
      // The metrics are computed from the merged rows, on this grid (the recorded steps).
      {"metrics_dt_s", dt_rec},
      {"problems", merged.problems},
      {"error", st.error.empty() ? nlohmann::json(nullptr) : nlohmann::json(st.error)}};
  io::write_summary_json(out, sc, metrics, info);

  std::string figures = "figures/";
  if (o.no_figures || merged.rows.empty()) {
    figures = "no figures";
  } else {
    const io::FigureResult fr = io::make_figures(out);
    if (!fr.ok) {
      std::fprintf(stderr, "cefc: warning: figures not made: %s\n", fr.message.c_str());
      figures = "no figures";
    }
  }
  io::write_report_md(out, sc, metrics, info);

  if (st.failed) std::fprintf(stderr, "cefc run: %s\n", st.error.c_str());
  if (!o.quiet) {
    std::string p = "cefc run: " + std::string(core::to_string(sc.law.kind)) + " law, n = " +
                    std::to_string(n) + ", " + o.mode + " over DDS (domain " + std::to_string(domain) +
                    ", " + std::to_string(n + 1) + " processes): ";
    p += ready_s >= 0 ? "matched in " + fmt(ready_s, 3) + " s, " : "";
    p += fmt(steps_run, 6) + " steps in " + fmt(run_s, 3) + " s";
    if (run_s > 0 && o.mode == "lockstep") p += " (" + fmt(steps_run / run_s, 4) + " steps/s)";
    p += ", " + fmt(info.wall_time_s, 3) + " s wall. ";
    if (st.interrupted) p += "Interrupted. ";
    if (metrics) {
      const core::Metrics& m = *metrics;
      p += m.formation_time_s ? "Formation completed at t = " + fmt(*m.formation_time_s) + " s; "
                              : "Formation never completed (threshold " + fmt(sc.threshold) + " m); ";
      p += "leader IAE " + fmt(m.leader_iae) + " m s; converged: " + (m.converged ? "yes" : "no") + ".";
    }
    std::printf("%s\nResults in %s (trajectory.csv, summary.json, report.md, %s, logs/).\n",
                p.c_str(), out.string().c_str(), figures.c_str());
  }
  if (st.failed) return kExitRunFailed;
  return st.interrupted ? kExitInterrupted : kExitOk;
}

}  // namespace

Command add_run_command(CLI::App& app) {
  auto o = std::make_shared<RunOptions>();
  CLI::App* sub = app.add_subcommand(
      "run", "Run a chain distributed: a plant process and one agent process per robot over Cyclone DDS "
             "on loopback; writes the same results directory as sim");
  sub->add_option("scenario", o->scenario, "Scenario YAML file (see scenarios/paper.yaml)")->required();
  sub->add_option("--out,-o", o->out, "Results directory (created; files in it are replaced)")->required();
  sub->add_option("--mode", o->mode, "lockstep (deterministic, equals cefc sim) or realtime")
      ->check(CLI::IsMember({"lockstep", "realtime"}));
  sub->add_option("--set", o->sets,
                  "Override one scenario value, key.path=value with a YAML value; repeatable")
      ->allow_extra_args(false)
      ->take_all();
  sub->add_option("--domain", o->domain,
                  "DDS domain id (default: a free one in 20..89 derived from the pid)");
  sub->add_option("--timeout", o->timeout_s, "Stop everything after S seconds of wall time (0: no limit)");
  sub->add_option("--start-timeout", o->start_timeout_s,
                  "Seconds to wait until every agent has matched its neighbours (default 30)");
  sub->add_flag("--no-figures", o->no_figures, "Do not run tools/plot_run.py");
  sub->add_flag("--quiet,-q", o->quiet, "Print nothing but errors and warnings");
  return {sub, [o] { return run_distributed(*o); }};
}

}  // namespace cefc::tools
