#include "tools/loss_table.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iomanip>
#include <sstream>
#include <string>
#include <vector>

#include "core/presets.hpp"
#include "runtime/format.hpp"
#include "sim/netem_network.hpp"
#include "sim/simulator.hpp"

namespace cefc::tools {
namespace {

using nlohmann::json;

struct LawCase {
  const char* name;
  core::LawKind kind;
  double q;
};

struct Fallback {
  const char* name;
  core::FallbackPolicy policy;
};

struct Span {  // over the seeds
  double lo = 1e300, hi = -1e300;
  int converged = 0, runs = 0;
  bool never = false;
};

std::string fmt(double v) { return runtime::format_fixed(v, 2); }

std::string cell(const Span& s, double nominal) {
  if (s.never || s.runs == 0) return "never (" + std::to_string(s.converged) + "/" + std::to_string(s.runs) + " conv.)";
  std::string t = s.lo == s.hi ? fmt(s.lo) : fmt(s.lo) + "-" + fmt(s.hi);
  if (nominal > 0.0) {
    const double worst = std::max(std::abs(s.lo - nominal), std::abs(s.hi - nominal)) / nominal;
    std::ostringstream p;
    p << std::fixed << std::setprecision(1) << 100.0 * worst;
    t += " (" + p.str() + " %)";
  }
  if (s.converged < s.runs) t += ", " + std::to_string(s.converged) + "/" + std::to_string(s.runs) + " conv.";
  return t;
}

}  // namespace

void write_loss_table(std::ostream& md, json& doc) {
  const LawCase laws[] = {{"baseline", core::LawKind::kBaseline, 0.0},
                          {"coupled q = 1", core::LawKind::kCoupled, 1.0},
                          {"coupled q = 5", core::LawKind::kCoupled, 5.0},
                          {"meet", core::LawKind::kMeet, 0.0}};
  core::FallbackPolicy constant;
  constant.predict = core::PredictModel::kConstant;
  const Fallback fallbacks[] = {{"old default (silent_after 3, no prediction)", {3, 0, 10}},
                                {"constant-velocity prediction while alive", constant},
                                {"default (reference-aware prediction while alive)", core::FallbackPolicy{}}};
  const char* nets[] = {"", "loss 50%", "loss gemodel 5% 20%"};
  const std::uint64_t seeds[] = {1, 2, 3, 4, 5};
  md << "\n## Loss and the neighbour fallback (docs/fallback.md)\n\n"
     << "Formation time [s] (seeds 1-5, min-max; in brackets the largest change against no loss; "
        "\"conv.\": runs that converged), every directed link impaired alike, in process.\n\n"
     << "| scenario | law | fallback | no loss | loss 50% | loss gemodel 5% 20% |\n"
     << "|---|---|---|---|---|---|\n";
  doc["loss"] = json::array();
  for (const bool chain : {false, true}) {
    for (const LawCase& law : laws) {
      for (const Fallback& fb : fallbacks) {
        md << "| " << (chain ? "chain6" : "paper") << " | " << law.name << " | " << fb.name << " |";
        double nominal = 0.0;
        for (const char* net : nets) {
          Span sp;
          for (const std::uint64_t seed : seeds) {
            core::Scenario s = chain ? core::chain6_scenario() : core::Scenario{};
            s.law.kind = law.kind;
            s.law.q = law.q;
            s.record_every = 0;
            s.fallback = fb.policy;
            s.network.default_spec = net;
            s.seed = seed;
            const auto network = sim::make_sample_network(s);
            const sim::RunResult r = sim::Simulator(s).run(nullptr, network.get());
            ++sp.runs;
            if (r.metrics.converged) ++sp.converged;
            if (!r.metrics.formation_time_s) {
              sp.never = true;
            } else {
              sp.lo = std::min(sp.lo, *r.metrics.formation_time_s);
              sp.hi = std::max(sp.hi, *r.metrics.formation_time_s);
            }
            doc["loss"].push_back(
                {{"scenario", chain ? "chain6" : "paper"}, {"law", law.name}, {"fallback", fb.name},
                 {"network", net}, {"seed", seed}, {"converged", r.metrics.converged},
                 {"hold_steps", r.hold_steps}, {"tail_steps", r.tail_steps},
                 {"formation_time_s", r.metrics.formation_time_s ? json(*r.metrics.formation_time_s) : json()}});
            if (std::string(net).empty()) break;  // no loss: no randomness, one seed
          }
          if (std::string(net).empty()) {
            nominal = sp.never ? 0.0 : sp.lo;
            md << " " << cell(sp, 0.0) << (sp.converged == sp.runs ? "" : " (not converged)") << " |";
          } else {
            md << " " << cell(sp, nominal) << " |";
          }
        }
        md << "\n";
      }
    }
  }
}

}  // namespace cefc::tools
