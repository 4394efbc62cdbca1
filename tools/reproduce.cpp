#include "tools/reproduce.hpp"
#include "tools/scripts.hpp"

#include <chrono>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <limits>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/bounds.hpp"
#include "core/presets.hpp"
#include "io/results.hpp"
#include "runtime/format.hpp"
#include "io/trajectory_csv.hpp"
#include "sim/simulator.hpp"
#include "tools/delay_table.hpp"
#include "tools/loss_table.hpp"

namespace cefc::tools {
namespace {

using core::LawKind;
using nlohmann::json;

/// One of the paper's runs: a law and its coupling (q, or k_d for the adaptive law).
struct Case {
  std::string name;
  LawKind kind;
  double param;
};
const std::vector<Case> kCases = {{"baseline", LawKind::kBaseline, 0.0},
                                  {"coupled_q1", LawKind::kCoupled, 1.0},
                                  {"coupled_q5", LawKind::kCoupled, 5.0},
                                  {"coupled_q10", LawKind::kCoupled, 10.0},
                                  {"coupled_q50", LawKind::kCoupled, 50.0},
                                  {"adaptive_kd50", LawKind::kAdaptive, 50.0}};

core::Scenario paper_case(const Case& c, double k, double dt, core::Reading reading) {
  core::Scenario s;  // the defaults are the paper's scenario
  s.law.kind = c.kind;
  s.law.k = k;
  if (c.kind == LawKind::kCoupled) s.law.q = c.param;
  if (c.kind == LawKind::kAdaptive) s.law.kd = c.param;
  s.dt = dt;
  s.reading = reading;
  s.record_every = 0;
  return s;
}

/// Writes the trajectory rows of a run (robot 0 included) through the one CSV writer.
class CsvSink : public sim::StepSink {
 public:
  explicit CsvSink(const std::filesystem::path& file) : w_(file) {}
  void on_step(const sim::StepView& s) override {
    for (int i = 0; i <= s.n; ++i) w_.write_row(s.t, i, s.poses[i], s.v_applied[i], s.law[i]);
  }
  void flush() { w_.flush(); }

 private:
  io::TrajectoryCsvWriter w_;
};

/// What the claims need from one run.
struct Outcome {
  std::optional<double> ft;
  double iae = 0, max_e1 = 0, e1_initial = 0, t_peak = 0;
  bool converged = false;
};

struct PeakSink : sim::StepSink {
  double e0 = -1, peak = 0, t_peak = 0;
  void on_step(const sim::StepView& s) override {
    const double e = s.law[1].e.norm();
    if (e0 < 0) e0 = e;
    if (e > peak) peak = e, t_peak = s.t;
  }
};

Outcome run_case(core::Scenario s) {
  s.record_every = 1;
  PeakSink peak;
  const auto r = sim::Simulator(s).run(&peak);
  return {r.metrics.formation_time_s, r.metrics.leader_iae, r.metrics.max_error[1], peak.e0,
          peak.t_peak, r.metrics.converged};
}

std::string fmt(const std::optional<double>& v, int prec = 2) {
  return v ? runtime::format_fixed(*v, prec) : "never";
}
std::string fmt(double v, int prec = 2) { return fmt(std::optional<double>(v), prec); }
// Formation completion concerns the followers only (README): a run whose leader never
// settles can still complete the formation, so speed compares formation times as such.
double ft_or_inf(const Outcome& o) { return o.ft ? *o.ft : 1e300; }

/// The four claims of docs/paper.md, decided from the six runs of one setting.
struct Verdicts {
  bool c1 = false, c2_speed = false, c2_tracking = false, c3_speed = false, c3_tracking = false,
       c4 = false;
  std::string why1, why2, why3, why4;
};

Verdicts judge(const std::map<std::string, Outcome>& o) {
  Verdicts v;
  const auto& b = o.at("baseline");
  const auto& q1 = o.at("coupled_q1");
  const auto& q5 = o.at("coupled_q5");
  const auto& q10 = o.at("coupled_q10");
  const auto& q50 = o.at("coupled_q50");
  const auto& ad = o.at("adaptive_kd50");
  // Claim 1: q = 5 completes faster than the baseline; the leader first moves toward
  // the follower (its error peaks above its initial value within the first 10 s).
  v.c1 = ft_or_inf(q5) < ft_or_inf(b) && q5.max_e1 > q5.e1_initial + 0.1 && q5.t_peak < 10.0;
  v.why1 = "ft " + fmt(q5.ft) + " s vs baseline " + fmt(b.ft) + " s; leader error peaks at " +
           fmt(q5.max_e1) + " m (from " + fmt(q5.e1_initial) + " m) at t = " + fmt(q5.t_peak, 1) + " s";
  // Claim 2: formation time decreasing and leader IAE increasing along q = 1, 5, 10, 50.
  v.c2_speed = ft_or_inf(q1) > ft_or_inf(q5) && ft_or_inf(q5) > ft_or_inf(q10) && ft_or_inf(q10) > ft_or_inf(q50);
  v.c2_tracking = q1.iae < q5.iae && q5.iae < q10.iae && q10.iae < q50.iae;
  v.why2 = "ft q=1/5/10/50: " + fmt(q1.ft) + "/" + fmt(q5.ft) + "/" + fmt(q10.ft) + "/" + fmt(q50.ft) +
           " s (converged " + std::to_string(q1.converged) + std::to_string(q5.converged) +
           std::to_string(q10.converged) + std::to_string(q50.converged) + "); IAE " + fmt(q1.iae, 1) +
           "/" + fmt(q5.iae, 1) + "/" + fmt(q10.iae, 1) + "/" + fmt(q50.iae, 1);
  // Claim 3: adaptive "nearly as fast as a large q" (within 10 % of the fastest of q = 10,
  // 50 that converged) and "tracking close to a small q" (IAE within 1.5x of q = 1's).
  const double fast = std::min(ft_or_inf(q10), ft_or_inf(q50));
  v.c3_speed = ad.converged && ft_or_inf(ad) <= 1.1 * fast;
  v.c3_tracking = ad.iae <= 1.5 * q1.iae;
  v.why3 = "adaptive ft " + fmt(ad.ft) + " s vs fastest large q " + (fast < 1e300 ? fmt(fast) : "never") +
           " s; IAE " + fmt(ad.iae, 1) + " vs q=1 " + fmt(q1.iae, 1);
  // Claim 4: every run converged with bounded error.
  v.c4 = true;
  std::string failed;
  for (const auto& [name, r] : o) {
    if (!r.converged) v.c4 = false, failed += (failed.empty() ? "" : ", ") + name;
  }
  v.why4 = v.c4 ? "all six converged" : "not converged: " + failed;
  return v;
}

const char* yn(bool b) { return b ? "holds" : "FAILS"; }

namespace fs = std::filesystem;
using Runs = std::vector<std::pair<std::string, fs::path>>;

// 1. The paper's six runs at the documented gains, with every output of `cefc sim`.
Runs paper_cases(const ReproduceOptions& opt, std::ostringstream& md, json& doc) {
  md << "## The paper's cases\n\n| case | formation time [s] | leader IAE [m s] | max leader error [m] | converged |\n|---|---|---|---|---|\n";
  Runs dirs;
  for (const auto& c : kCases) {
    core::Scenario s = paper_case(c, 1.0, 0.01, core::Reading::kDelayed);
    s.record_every = 1;
    const fs::path dir = opt.out / "cases" / c.name;
    fs::create_directories(dir);
    const auto w0 = std::chrono::steady_clock::now();
    sim::RunResult r;
    {
      CsvSink sink(dir / "trajectory.csv");
      r = sim::Simulator(s).run(&sink);
      sink.flush();
    }
    io::RunInfo info;
    info.command = "reproduce";
    info.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
    info.nonfinite_steps = r.nonfinite_steps;
    io::write_results(dir, s, r.metrics, info, std::nullopt);  // overlays below
    dirs.emplace_back(c.name, dir);
    const auto& m = r.metrics;
    md << "| " << c.name << " | " << fmt(m.formation_time_s) << " | " << fmt(m.leader_iae, 1) << " | "
       << fmt(m.max_error[1]) << " | " << (m.converged ? "yes" : "no") << " |\n";
    doc["cases"][c.name] = {{"formation_time_s", m.formation_time_s ? json(*m.formation_time_s) : json()},
                            {"leader_iae", m.leader_iae},
                            {"leader_max_error", m.max_error[1]},
                            {"converged", m.converged}};
    if (!opt.quiet) std::fprintf(stderr, "reproduce: case %-14s done\n", c.name.c_str());
  }
  return dirs;
}

// 2. The claims at the documented gains and over a sweep of k, dt and the reading;
// returns the settings swept.
int claims_sweep(const ReproduceOptions& opt, std::ostringstream& md, json& doc) {
  md << "\n## The claims, setting by setting\n\n"
     << "Claim 1: q = 5 faster than the baseline and the leader first moves toward the follower. "
     << "Claim 2: formation time falls and leader IAE rises along q = 1, 5, 10, 50. "
     << "Claim 3: adaptive within 10 % of the fastest large q's formation time, and IAE within 1.5x of q = 1's. "
     << "Claim 4: all six runs converge.\n\n"
     << "| reading | k | dt [s] | claim 1 | claim 2 speed | claim 2 tracking | claim 3 speed | claim 3 tracking | claim 4 |\n"
     << "|---|---|---|---|---|---|---|---|---|\n";
  std::ostringstream details;
  int settings = 0;
  struct Variant {
    const char* name;
    core::Reading reading;
    bool saturated;
    double threshold;
  };
  // The 0.2 m row asks whether the verdicts depend on the completion threshold the
  // paper does not give (large q gets within 0.2 m in seconds, then creeps).
  const Variant variants[] = {{"delayed", core::Reading::kDelayed, true, 0.05},
                              {"delayed, threshold 0.2 m", core::Reading::kDelayed, true, 0.2},
                              {"exact", core::Reading::kExact, true, 0.05},
                              {"exact, no saturation", core::Reading::kExact, false, 0.05}};
  for (const auto& var : variants) {
    const auto reading = var.reading;
    for (double k : {0.5, 1.0, 2.0}) {
      for (double dt : {0.01, 0.005, 0.001}) {
        std::map<std::string, Outcome> o;
        for (const auto& c : kCases) {
          core::Scenario s = paper_case(c, k, dt, reading);
          if (!var.saturated) s.limits.v_max = std::numeric_limits<double>::infinity();
          s.threshold = var.threshold;
          o[c.name] = run_case(s);
        }
        const Verdicts v = judge(o);
        md << "| " << var.name << " | " << k << " | " << dt << " | " << yn(v.c1) << " | "
           << yn(v.c2_speed) << " | " << yn(v.c2_tracking) << " | " << yn(v.c3_speed) << " | "
           << yn(v.c3_tracking) << " | " << yn(v.c4) << " |\n";
        details << "- " << var.name << ", k = " << k << ", dt = " << dt << ": (1) " << v.why1
                << "; (2) " << v.why2 << "; (3) " << v.why3 << "; (4) " << v.why4 << "\n";
        json js = {{"reading", var.name}, {"k", k}, {"dt", dt},
                   {"claim1", v.c1}, {"claim2_speed", v.c2_speed}, {"claim2_tracking", v.c2_tracking},
                   {"claim3_speed", v.c3_speed}, {"claim3_tracking", v.c3_tracking}, {"claim4", v.c4}};
        doc["sweep"].push_back(js);
        ++settings;
      }
    }
    if (!opt.quiet) std::fprintf(stderr, "reproduce: sweep (%s) done\n", var.name);
  }
  md << "\nThe numbers behind each verdict:\n\n" << details.str();

  return settings;
}

// 3. Longer chains at the paper's spacing and saturation.
void longer_chains(std::ostringstream& md, json& doc) {
  md << "\n## Longer chains (delayed reading, k = 1, 200 s; robot i starts 4 m behind i-1)\n\n"
     << "| law | n = 2 | n = 5 | n = 10 | n = 20 |\n|---|---|---|---|---|\n";
  for (double dt : {0.01, 0.001}) {
    for (const auto& c : {kCases[0], kCases[1], kCases[2], kCases[5]}) {
      md << "| " << c.name << " (dt " << dt << ") |";
      for (int n : {2, 5, 10, 20}) {
        core::Scenario s = paper_case(c, 1.0, dt, core::Reading::kDelayed);
        core::paper_chain(s, n);
        s.duration = 200.0;
        const auto r = sim::simulate(s);
        md << " " << (r.metrics.converged ? fmt(r.metrics.formation_time_s) + " s" : "diverges / no") << " |";
        doc["chains"].push_back({{"case", c.name}, {"dt", dt}, {"n", n}, {"converged", r.metrics.converged},
                                 {"formation_time_s", r.metrics.formation_time_s ? json(*r.metrics.formation_time_s) : json()}});
      }
      md << "\n";
    }
  }

}

// 4. Beyond the paper: the long-chain table with both lower bounds (core/bounds.hpp).
void long_chain_bounds(std::ostringstream& md, json& doc) {
  md << "\n## Beyond the paper\n\n### Long chains (docs/long_chains.md)\n\n"
     << "Paper spacing (robot i starts at (-4 i, 2), L = 1, psi = pi/2), per-axis saturation 1 m/s,\n"
     << "k = 1, dt = 0.01 s, delayed reading, 400 s, threshold 0.05 m. meet: beta = 1, v_track = 0.8 m/s.\n"
     << "T_ref: lower bound with the leader on the reference; T_free: chain free to meet.\n"
     << "Ratios are formation time / bound (- when the run did not converge).\n\n"
     << "| n | T_ref [s] | T_free [s] | law | formation time [s] | / T_ref | / T_free | vs baseline | converged |\n"
     << "|---|---|---|---|---|---|---|---|---|\n";
  for (int n : {2, 5, 10, 20, 50}) {
    std::optional<double> base_ft;
    for (const auto& c : {kCases[0], kCases[1], Case{"meet", LawKind::kMeet, 0.0}}) {
      core::Scenario s = paper_case(c, 1.0, 0.01, core::Reading::kDelayed);
      core::paper_chain(s, n);
      s.duration = 400.0;
      const auto r = sim::simulate(s);
      const auto b = core::formation_bounds(s);
      const bool conv = r.metrics.converged;
      const auto ft = r.metrics.formation_time_s;
      if (c.kind == LawKind::kBaseline && conv) base_ft = ft;
      const auto ra = core::bound_ratio(conv, ft, b.leader_on_reference_s);
      const auto rf = core::bound_ratio(conv, ft, b.chain_free_s);
      const std::string gain = conv && ft && base_ft && c.kind != LawKind::kBaseline
                                   ? (*ft <= *base_ft ? fmt(100.0 * (1.0 - *ft / *base_ft), 1) + " % faster"
                                                      : fmt(100.0 * (*ft / *base_ft - 1.0), 1) + " % slower")
                                   : "-";
      md << "| " << n << " | " << fmt(b.leader_on_reference_s) << " | " << fmt(b.chain_free_s) << " | "
         << c.name << " | " << (conv ? fmt(ft) : "never") << " | " << (ra ? fmt(*ra) : "-") << " | "
         << (rf ? fmt(*rf) : "-") << " | " << gain << " | " << (conv ? "yes" : "no") << " |\n";
      const auto jo = [](const std::optional<double>& v) { return v ? json(*v) : json(); };
      doc["beyond"]["long_chains"].push_back(
          {{"case", c.name}, {"n", n}, {"converged", conv}, {"formation_time_s", conv ? jo(ft) : json()},
           {"bound_leader_on_reference_s", jo(b.leader_on_reference_s)}, {"bound_chain_free_s", b.chain_free_s},
           {"ratio_leader_on_reference", jo(ra)}, {"ratio_chain_free", jo(rf)},
           {"final_leader_error", r.metrics.final_error[1]}});
    }
  }
}

// 5. Figures equivalent to the paper's Figs. 5-8.
void compare_figures(const ReproduceOptions& opt, const Runs& dirs, std::ostringstream& md) {
  if (opt.figures) {
    auto pick = [&](std::initializer_list<const char*> names) {
      Runs sel;
      for (const auto* nm : names) {
        for (const auto& d : dirs) {
          if (d.first == nm) sel.push_back(d);
        }
      }
      return sel;
    };
    struct Fig {
      const char* dir;
      Runs runs;
    };
    const std::vector<Fig> figs = {{"fig5_6", pick({"baseline", "coupled_q5"})},
                                   {"fig7", pick({"coupled_q1", "coupled_q5", "coupled_q10", "coupled_q50"})},
                                   {"fig8", pick({"coupled_q1", "coupled_q50", "adaptive_kd50"})}};
    md << "\n## Figures\n\n";
    for (const auto& f : figs) {
      const auto res = io::make_compare_figures(opt.out / f.dir, f.runs, plotter("plot_compare.py"));
      if (!res.ok) std::fprintf(stderr, "reproduce: figures %s: %s\n", f.dir, res.message.c_str());
      md << "- `" << f.dir << "/`: " << (res.ok ? "routes, errors, d, q, V" : "FAILED: " + res.message) << "\n";
    }
    if (!opt.quiet) std::fprintf(stderr, "reproduce: figures done\n");
  }
}

}  // namespace

int run_reproduce(const ReproduceOptions& opt) {
  const auto t0 = std::chrono::steady_clock::now();
  fs::create_directories(opt.out / "cases");
  json doc;
  std::ostringstream md;
  md << "# The paper reproduced (`cefc reproduce`)\n\n"
     << "Paper scenario (docs/paper.md): n = 2, L = 1, psi = pi/2, |v| < 1 m/s per axis. Gains the\n"
     << "paper does not give, chosen here: k = 1 1/s, dt = 0.01 s, 80 s, completion threshold\n"
     << "0.05 m, delayed reading (neighbour velocities one step old, as a network delivers).\n\n";
  const Runs dirs = paper_cases(opt, md, doc);
  const int settings = claims_sweep(opt, md, doc);
  longer_chains(md, doc);
  long_chain_bounds(md, doc);
  // Beyond the paper: long chains under delay (the meet laws against the baseline).
  write_delay_table(md, doc);
  if (!opt.quiet) std::fprintf(stderr, "reproduce: delay table done\n");
  // Beyond the paper: loss with the old and the new default neighbour fallback.
  write_loss_table(md, doc);
  if (!opt.quiet) std::fprintf(stderr, "reproduce: loss table done\n");
  doc["beyond"]["loss"] = nullptr;  // placeholder, see above
  if (!opt.quiet) std::fprintf(stderr, "reproduce: beyond the paper done\n");
  compare_figures(opt, dirs, md);
  doc["settings"] = settings;
  doc["wall_time_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::ofstream(opt.out / "reproduce.md") << md.str();
  std::ofstream(opt.out / "reproduce.json") << doc.dump(2) << "\n";
  if (!opt.quiet) {
    std::printf("%s\nwritten: %s\n", md.str().substr(0, md.str().find("## The claims")).c_str(),
                (opt.out / "reproduce.md").c_str());
  }
  return 0;
}

}  // namespace cefc::tools
