// summary.json's "network" section (io/results.hpp RunInfo::network) from a scenario and
// per-link counters, the same layout for `cefc sim`, `cefc run` and `cefc study`:
//   {default, links, windows: [{from, to, links ("all" or a list), spec}], seed,
//    fallback_silent_after, counters: {"i->j": {sent, delivered, dropped, duplicated,
//    reordered, delayed}}}
#pragma once

#include <map>
#include <string>

#include <nlohmann/json.hpp>

#include "core/scenario.hpp"
#include "netem/link_model.hpp"

namespace cefc::io {

/// The specs as written and per directed link "from->to" the counters.
nlohmann::json network_summary(const core::Scenario& scenario,
                               const std::map<std::string, netem::LinkCounters>& counters);

}  // namespace cefc::io
