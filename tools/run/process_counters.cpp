#include "tools/run/process_counters.hpp"

#include <string>

namespace cefc::tools::run {

// One process's safety events from its counters file (io/run_events.hpp).
io::EventCounts process_events(const nlohmann::json& j, bool is_plant) {
  io::EventCounts c;
  if (!j.is_object()) return c;
  if (is_plant) {
    if (j.contains("safety") && j["safety"].is_object()) io::add_numeric_counters(j["safety"].value("events", nlohmann::json::object()), c);
    return c;
  }
  using K = io::EventKind;
  for (const K k : {K::kHoldPeriods, K::kTailPeriods, K::kLawNonfinite, K::kPoseNonfinite, K::kForeignSamples}) {
    const std::string name = io::event_key(k);  // the agent's top-level counter of that name
    if (j.contains(name) && j[name].is_number()) c[name] += j[name].get<std::int64_t>();
  }
  if (j.contains("neighbours") && j["neighbours"].is_array()) {
    for (const auto& nb : j["neighbours"]) {
      const std::pair<const char*, K> per_link[] = {{"dropped_nonfinite", K::kDroppedNonfiniteSamples},
                                                    {"dropped_out_of_order", K::kDroppedOutOfOrderSamples}};
      for (const auto& [field, k] : per_link) {
        if (nb.is_object() && nb.contains(field) && nb[field].is_number()) c[io::event_key(k)] += nb[field].get<std::int64_t>();
      }
    }
  }
  if (j.contains("events")) io::add_numeric_counters(j["events"], c);
  return c;
}

}  // namespace cefc::tools::run
