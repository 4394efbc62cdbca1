#include "tools/delay_table.hpp"

#include <optional>
#include <string>

#include "core/presets.hpp"
#include "runtime/format.hpp"
#include "sim/netem_network.hpp"
#include "sim/simulator.hpp"

namespace cefc::tools {
namespace {

using nlohmann::json;

sim::RunResult run_chain(int n, core::LawKind kind, const char* net) {
  return sim::simulate_over_network(core::long_chain_scenario(n, kind, net));
}

std::string fmt(double v, int digits = 2) { return runtime::format_fixed(v, digits); }

}  // namespace

void write_delay_table(std::ostream& md, json& doc) {
  const core::LawKind laws[] = {core::LawKind::kBaseline, core::LawKind::kMeet, core::LawKind::kMeetDelay};
  const char* nets[] = {"", "delay 20ms", "delay 50ms 10ms", "delay 20ms loss 30%"};
  md << "\n### Long chains under delay (docs/stability.md)\n\n"
     << "Paper spacing and reference profile, k = 1, dt = 0.01 s, per-axis saturation 1 m/s,\n"
     << "threshold 0.05 m, 6 n + 150 s, every directed link impaired alike (seed 1), in process.\n"
     << "meet: beta = 1; meet_delay: its schedule beta = 1 / (2 + k (n - 1)(a + 1) dt).\n\n"
     << "| n | network | law | formation time [s] | converged | final abs(e_1) [m] | / baseline |\n"
     << "|---|---|---|---|---|---|---|\n";
  doc["beyond"]["delay"] = json::array();
  for (const int n : {20, 50}) {
    for (const char* net : nets) {
      std::optional<double> base_ft;
      for (const core::LawKind law : laws) {
        const sim::RunResult r = run_chain(n, law, net);
        const auto& ft = r.metrics.formation_time_s;
        const bool conv = r.metrics.converged;
        if (law == core::LawKind::kBaseline && conv) base_ft = ft;
        const std::string ratio = conv && ft && base_ft && law != core::LawKind::kBaseline
                                      ? fmt(*ft / *base_ft) : "-";
        md << "| " << n << " | " << (*net != '\0' ? net : "none") << " | " << core::to_string(law) << " | "
           << (ft ? fmt(*ft) : "never") << " | " << (conv ? "yes" : "no") << " | "
           << runtime::format_fixed(r.metrics.final_error[1], 3) << " | " << ratio << " |\n";
        doc["beyond"]["delay"].push_back({{"n", n}, {"network", net}, {"law", core::to_string(law)}, {"converged", conv},
                                          {"formation_time_s", ft ? json(*ft) : json()},
                                          {"final_leader_error", r.metrics.final_error[1]}});
      }
    }
  }
}

}  // namespace cefc::tools
