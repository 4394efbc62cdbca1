#include "io/results.hpp"

#include <cstdio>


#include <cerrno>
#include <cmath>
#include <cstring>
#include <ctime>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "core/bounds.hpp"
#include "runtime/build_info.hpp"
#include "io/law_text.hpp"
#include "io/report_html.hpp"
#include "io/run_mcap.hpp"
#include "runtime/files.hpp"
#include "runtime/format.hpp"
#include "io/run_events.hpp"
#include "io/scenario_io.hpp"
#include "runtime/supervisor.hpp"

namespace cefc::io {
namespace {

using json = nlohmann::ordered_json;
namespace fs = std::filesystem;

json opt(const std::optional<double>& v) { return v ? json(*v) : json(nullptr); }

// Robots 1..n of a vector indexed by robot (index 0 unused).
json per_robot(const std::vector<double>& v, size_t first, size_t last) {
  json a = json::array();
  for (size_t i = first; i <= last && i < v.size(); ++i) a.push_back(v[i]);
  return a;
}

void make_dir(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw std::runtime_error("cannot create directory " + dir.string() + ": " + ec.message());
}

std::string num(double v, int precision = 4) {
  return std::isnan(v) ? "NaN" : runtime::format_g(v, precision);
}

std::string last_line(const fs::path& file) {
  std::ifstream in(file);
  std::string line, last;
  while (std::getline(in, line)) {
    if (!line.empty()) last = line;
  }
  return last;
}

FigureResult run_python(const std::vector<std::string>& args, const fs::path& log) {
  FigureResult r;
  runtime::ChildExit ex;
  try {
    ex = runtime::run_child("plot", args, log);
  } catch (const std::exception& e) {
    r.message = e.what();
    return r;
  }
  if (ex.ok()) {
    r.ok = true;
    return r;
  }
  r.message = args[1] + " failed (" + ex.describe() + "; log " + log.string() + ")";
  const std::string last = last_line(log);
  if (!last.empty()) r.message += ": " + last;
  return r;
}

std::string gt(double value, double threshold) { return value > threshold ? " > " : " >= "; }

}  // namespace

std::vector<ConvergenceFailure> why_not_converged(const core::Scenario& sc, const std::optional<core::Metrics>& metrics,
                                                  const RunInfo& info) {
  std::vector<ConvergenceFailure> f;
  const double thr = sc.threshold;
  if (!metrics) {
    f.push_back({"metrics", 0, 0.0, 0.0,
                 "no metrics: no step with every robot was recorded (record.every = 0, or the run ended first)"});
  } else if (!metrics->finite || info.nonfinite_steps > 0) {
    f.push_back({"finite", 0, static_cast<double>(info.nonfinite_steps), 0.0,
                 info.nonfinite_steps > 0 ? "not finite: " + std::to_string(info.nonfinite_steps) +
                                                " law call(s) rejected non-finite input"
                                          : std::string("not finite: a non-finite error or V in the rows")});
  } else {
    const core::Metrics& m = *metrics;
    for (size_t i = 2; !m.formation_time_s && i < m.final_error.size(); ++i) {
      const double e = m.final_error[i];
      if (e < thr) continue;
      const std::string r = std::to_string(i);
      f.push_back({"formation", static_cast<int>(i), e, thr,
                   "robot " + r + " final |e_" + r + "| " + num(e, 3) + " m" + gt(e, thr) + "threshold " + num(thr) +
                       " m (the formation never completed)"});
    }
    if (m.final_error.size() > 1 && !(m.final_error[1] < thr)) {
      const double e = m.final_error[1];
      f.push_back({"leader", 1, e, thr, "leader final |e_1| " + num(e, 3) + " m" + gt(e, thr) + "threshold " +
                                            num(thr) + " m"});
    }
  }
  if (const std::int64_t a = attack_events(info.events); a > 0) {
    f.push_back({"attack", 0, static_cast<double>(a), 0.0,
                 std::to_string(a) + " safety event(s) of attack kinds (summary.json events)"});
  }
  return f;
}

std::string result_sentence(const core::Scenario& sc, const std::optional<core::Metrics>& metrics,
                            const RunInfo& info) {
  if (!metrics) return "";
  const core::Metrics& m = *metrics;
  std::string p = m.formation_time_s ? "Formation completed at t = " + num(*m.formation_time_s) +
                                           " s (every follower within " + num(sc.threshold) + " m from then on); "
                                     : "Formation never completed (threshold " + num(sc.threshold) + " m); ";
  p += "leader IAE " + num(m.leader_iae) + " m s, leader RMS error " + num(m.leader_rms) + " m; converged: ";
  const auto why = why_not_converged(sc, metrics, info);
  if (why.empty()) return p + "yes.";
  p += "no (";
  for (size_t i = 0; i < why.size(); ++i) p += (i > 0 ? "; " : "") + why[i].text;
  return p + ").";
}

json summary_json(const core::Scenario& sc, const std::optional<core::Metrics>& metrics,
                  const RunInfo& info) {
  json j;
  j["tool"] = "cefc";
  j["version"] = runtime::tool_version();
  j["command"] = info.command;
  j["git_commit"] = runtime::git_commit();
  j["created_utc"] = runtime::format_utc(std::time(nullptr));
  j["wall_time_s"] = info.wall_time_s;
  j["interrupted"] = info.interrupted;
  j["n"] = sc.n();
  j["dt"] = sc.dt;
  const std::int64_t steps = info.steps_completed >= 0 ? info.steps_completed : sc.steps();
  const double period = info.control_period_s > 0 ? info.control_period_s : sc.dt;
  j["steps"] = steps;
  j["control_period_s"] = period;
  j["simulated_time_s"] = static_cast<double>(steps) * period;
  const size_t n = static_cast<size_t>(sc.n());
  const bool finite = metrics && metrics->finite && info.nonfinite_steps == 0;
  const bool attacked = attack_events(info.events) > 0;
  if (metrics && finite) {
    const core::Metrics& m = *metrics;
    j["formation_time_s"] = opt(m.formation_time_s);
    j["converged"] = m.converged && !attacked;
    j["finite"] = true;
    j["leader_iae"] = m.leader_iae;
    j["leader_rms"] = m.leader_rms;
    j["leader_max_error"] = m.max_error.size() > 1 ? json(m.max_error[1]) : json(nullptr);
    j["max_error"] = per_robot(m.max_error, 1, n);
    j["final_error"] = per_robot(m.final_error, 1, n);
    j["string_ratio"] = n >= 2 ? per_robot(m.string_ratio, 1, n - 1) : json::array();
    j["string_amplification"] = opt(m.string_amplification);
    j["V_initial"] = m.V_initial;
    j["V_final"] = m.V_final;
    j["V_max_increase"] = m.V_max_increase;
  }
  {  // core/bounds.hpp: both lower bounds and the run's formation time over each
    const core::FormationBounds b = core::formation_bounds(sc);
    const bool conv = finite && metrics->converged && !attacked;
    const std::optional<double> ft = metrics ? metrics->formation_time_s : std::nullopt;
    j["bounds"] = {{"leader_on_reference_s", opt(b.leader_on_reference_s)},
                   {"chain_free_s", b.chain_free_s},
                   {"ratio_leader_on_reference", opt(core::bound_ratio(conv, ft, b.leader_on_reference_s))},
                   {"ratio_chain_free", opt(core::bound_ratio(conv, ft, b.chain_free_s))}};
  }
  if (!finite) {
    for (const char* k : {"formation_time_s", "converged", "finite", "leader_iae", "leader_rms",
                          "leader_max_error", "max_error", "final_error", "string_ratio",
                          "string_amplification", "V_initial", "V_final", "V_max_increase"}) {
      j[k] = nullptr;
    }
    if (metrics) {  // not finite: no number is meaningful, and the run did not converge
      j["converged"] = false;
      j["finite"] = false;
    }
  }
  json why = json::array();
  for (const ConvergenceFailure& f : why_not_converged(sc, metrics, info)) {
    why.push_back({{"criterion", f.criterion}, {"robot", f.robot}, {"value", f.value}, {"threshold", f.threshold},
                   {"text", f.text}});
  }
  j["why_not_converged"] = why;
  j["nonfinite_steps"] = info.nonfinite_steps;
  j["events"] = json(info.events);
  j["network"] = json(info.network);
  j["scenario"] = scenario_to_json(sc);
  j["extra"] = info.extra.is_null() ? json::object() : json(info.extra);
  return j;
}

fs::path write_summary_json(const fs::path& dir, const core::Scenario& sc,
                            const std::optional<core::Metrics>& metrics, const RunInfo& info) {
  make_dir(dir);
  const fs::path file = dir / "summary.json";
  runtime::write_file_atomic(file, summary_json(sc, metrics, info).dump(2) + "\n");
  return file;
}

namespace {

// report.md's metric table, converged verdict, both lower bounds and per-robot errors.
// metrics: set (the caller checked).
void report_metrics(std::ostringstream& r, const core::Scenario& sc, const std::optional<core::Metrics>& metrics,
                    const RunInfo& info) {
  const core::Metrics& m = *metrics;
  r << "| metric | value |\n|---|---|\n";
  r << "| formation completion time (all followers within " << num(sc.threshold) << " m) | "
    << (m.formation_time_s ? num(*m.formation_time_s) + " s" : std::string("never")) << " |\n";
  r << "| leader IAE | " << num(m.leader_iae) << " m s |\n";
  r << "| leader RMS error | " << num(m.leader_rms) << " m |\n";
  r << "| max leader error | " << (m.max_error.size() > 1 ? num(m.max_error[1]) : "-") << " m |\n";
  r << "| max follower error (i >= 2) | ";
  double mf = 0.0;
  for (size_t i = 2; i < m.max_error.size(); ++i) mf = std::max(mf, m.max_error[i]);
  r << (m.max_error.size() > 2 ? num(mf) + " m" : std::string("-")) << " |\n";
  r << "| string amplification max\\|e_{i+1}\\| / max\\|e_i\\| | "
    << (m.string_amplification ? num(*m.string_amplification) : std::string("-")) << " |\n";
  r << "| V(0), V(end), max step increase of V | " << num(m.V_initial) << ", " << num(m.V_final)
    << ", " << num(m.V_max_increase) << " m^2 |\n";
  const auto why = why_not_converged(sc, metrics, info);
  r << "| converged | " << (why.empty() ? "yes" : "no");
  for (size_t i = 0; i < why.size(); ++i) {
    r << (i == 0 ? ": " : "; ");
    for (const char ch : why[i].text) {  // a table cell: its |e_i| bars escaped
      if (ch == '|') r << '\\';
      r << ch;
    }
  }
  r << " |\n";
  const core::FormationBounds b = core::formation_bounds(sc);
  const bool conv = m.converged && m.finite;
  const auto ratio = [&](const std::optional<double>& bound) {
    const auto q = core::bound_ratio(conv, m.formation_time_s, bound);
    return q ? num(*q) : std::string("-");
  };
  r << "| lower bound, leader on the reference (core/bounds.hpp) | "
    << (b.leader_on_reference_s ? num(*b.leader_on_reference_s) + " s" : std::string("unreachable"))
    << " (formation time / bound: " << ratio(b.leader_on_reference_s) << ") |\n";
  r << "| lower bound, chain free to meet | " << num(b.chain_free_s) << " s (formation time / bound: "
    << ratio(b.chain_free_s) << ") |\n\n";
  if (sc.n() <= 20) {
    r << "| robot | max \\|e_i\\| [m] | final \\|e_i\\| [m] |\n|---|---|---|\n";
    for (size_t i = 1; i < m.max_error.size(); ++i) {
      r << "| " << i << " | " << num(m.max_error[i]) << " | "
        << (i < m.final_error.size() ? num(m.final_error[i]) : "-") << " |\n";
    }
    r << "\n";
  }
}

// report.md's figures: the five plots present, or why there are none.
void report_figures(std::ostringstream& r, const fs::path& dir, const core::Scenario& sc) {
  r << "## Figures\n\n";
  bool any = false;
  for (const char* f : {"routes", "errors", "d", "q", "V"}) {
    if (fs::exists(dir / "figures" / (std::string(f) + ".png"))) {
      r << "![" << f << "](figures/" << f << ".png)\n\n";
      any = true;
    }
  }
  if (!any && sc.record_every == 0) {
    r << "No figures: `record.every: 0` records no trajectory.\n\n";
  } else if (!any) {
    r << "No figures were made (see figures/plot.log, or the run used --no-figures).\n\n";
  }
}

}  // namespace

fs::path write_report_md(const fs::path& dir, const core::Scenario& sc,
                         const std::optional<core::Metrics>& metrics, const RunInfo& info) {
  make_dir(dir);
  std::ostringstream r;
  const auto& law = sc.law;
  const std::string gains = law_gains(law);
  r << "# cefc " << info.command << ": " << core::to_string(law.kind) << " law, n = " << sc.n()
    << "\n\n";
  r << "## Scenario\n\n";
  r << "- chain: " << sc.n() << " robots after robot 0 (the reference); ";
  r << "leader starts at (" << num(sc.robots[1].x) << ", " << num(sc.robots[1].y) << ") m\n";
  r << "- law: " << core::to_string(law.kind) << " (" << gains << "), reading `"
    << core::to_string(sc.reading) << "`\n";
  r << "- limits: v_max = " << num(sc.limits.v_max) << " m/s ("
    << (sc.limits.saturation == core::SaturationKind::kNorm ? "norm" : "per axis") << ")\n";
  r << "- time: dt = " << num(sc.dt) << " s, duration = " << num(sc.duration) << " s ("
    << sc.steps() << " steps); plant `" << core::to_string(sc.plant) << "`; seed " << sc.seed << "\n";
  r << "- network: "
    << (sc.network.empty() ? std::string("perfect (every sample arrives in its step)")
                           : "default `" + sc.network.default_spec + "`, " +
                                 std::to_string(sc.network.links.size()) + " link override(s), " +
                                 std::to_string(sc.network.windows.size()) + " window(s)")
    << "\n\n";
  r << "## Results\n\n";
  if (info.interrupted) {
    r << "**Interrupted** after " << info.steps_completed << " of " << sc.steps() << " steps.\n\n";
  }
  const bool finite = metrics && metrics->finite && info.nonfinite_steps == 0;
  if (metrics && !finite) {
    r << "**Not finite**: " << info.nonfinite_steps
      << " law call(s) rejected non-finite input; no metric is meaningful (summary.json has null).\n\n";
  } else if (metrics) {
    report_metrics(r, sc, metrics, info);
  } else {
    r << "No metrics (the run did not finish).\n\n";
  }
  if (info.events.is_object() && info.events.contains("totals")) {
    const auto& t = info.events["totals"];
    r << "Safety events: " << t.value("attack", std::int64_t{0}) << " of attack kinds, "
      << t.value("fault", std::int64_t{0}) << " of fault kinds";
    if (attack_events(info.events) > 0) r << " (**attack events: the run does not count as converged**)";
    r << "; per process in summary.json `events`.\n\n";
  }
  report_figures(r, dir, sc);
  r << "---\ncefc " << runtime::tool_version() << ", commit " << runtime::git_commit() << ", wall time "
    << num(info.wall_time_s) << " s; data in `trajectory.csv` and `summary.json`.\n";
  const fs::path file = dir / "report.md";
  runtime::write_file_atomic(file, r.str());
  return file;
}

FigureResult make_figures(const fs::path& dir, const std::string& python, const std::string& script,
                          const std::vector<std::string>& extra_args) {
  std::error_code ec;
  fs::create_directories(dir / "figures", ec);
  if (ec) return {false, "cannot create " + (dir / "figures").string() + ": " + ec.message()};
  std::vector<std::string> args{python, script, dir.string()};
  args.insert(args.end(), extra_args.begin(), extra_args.end());
  return run_python(args, dir / "figures" / "plot.log");
}

void write_views(const fs::path& dir, const core::Scenario& scenario, const std::optional<core::Metrics>& metrics,
                 const RunInfo& info) {
  if (scenario.record_every == 0 || !fs::exists(dir / "trajectory.csv")) return;
  const nlohmann::json summary = nlohmann::json::parse(summary_json(scenario, metrics, info).dump());
  const auto warn = [](const char* what, const std::exception& e) {
    std::fprintf(stderr, "cefc: warning: %s not written: %s\n", what, e.what());
  };
  // One pass over the rows feeds both; a failing run.mcap is removed, the page still made.
  std::optional<RunMcapWriter> mcap;
  try {
    mcap.emplace(dir / "run.mcap", scenario, reference_path(scenario), summary);
  } catch (const std::exception& e) {
    warn("run.mcap", e);
  }
  ReplayFrames frames(scenario.n(), scenario.steps() / scenario.record_every + 1);
  StepRows step(scenario.n());
  bool read = false;
  try {
    for_each_trajectory_row(dir / "trajectory.csv", [&](const TrajectoryRow& r) {
      frames.add(r);
      if (!mcap) return;
      try {
        if (step.add(r), step.complete()) mcap->step(step.rows());
      } catch (const std::exception& e) {
        warn("run.mcap", e);
        mcap.reset();
      }
    });
    read = true;
  } catch (const std::exception& e) {
    warn("run.mcap and report.html", e);
    mcap.reset();
  }
  try {
    if (mcap) mcap->close();
  } catch (const std::exception& e) {
    warn("run.mcap", e);
    mcap.reset();
  }
  try {
    if (read) runtime::write_file_atomic(dir / "report.html", report_html(frames, scenario, summary));
  } catch (const std::exception& e) {
    warn("report.html", e);
  }
  std::error_code ec;
  if (!mcap) fs::remove(dir / "run.mcap", ec);
}

ResultsWritten write_results(const fs::path& dir, const core::Scenario& scenario,
                             const std::optional<core::Metrics>& metrics, const RunInfo& info,
                             const std::optional<Plotter>& figures) {
  write_summary_json(dir, scenario, metrics, info);
  write_views(dir, scenario, metrics, info);
  ResultsWritten w{"no figures", false};
  if (figures && scenario.record_every == 0) {
    // No trajectory rows: nothing to plot, so Python is not started.
    w.figures = "no figures: record.every = 0 writes no trajectory";
  } else if (figures) {
    const std::vector<std::string> as =
        info.final_dir.empty() ? std::vector<std::string>{} : std::vector<std::string>{"--as", info.final_dir.string()};
    const FigureResult fr = make_figures(dir, figures->python, figures->script, as);
    if (fr.ok) {
      w.figures = "figures/";
    } else {
      w.figures = "no figures (they failed: figures/plot.log)";
      w.figures_failed = true;
      std::fprintf(stderr, "cefc: warning: figures not made: %s\n", fr.message.c_str());
    }
  }
  write_report_md(dir, scenario, metrics, info);
  return w;
}

FigureResult make_compare_figures(const fs::path& out,
                                  const std::vector<std::pair<std::string, fs::path>>& runs,
                                  const Plotter& plotter) {
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) return {false, "cannot create " + out.string() + ": " + ec.message()};
  std::vector<std::string> args{plotter.python, plotter.script, out.string()};
  for (const auto& [label, dir] : runs) args.push_back(label + "=" + dir.string());
  return run_python(args, out / "plot.log");
}

}  // namespace cefc::io
