// A process's safety events from its counters file (process_events: plant.json
// "safety" "events"; agent_<i>.json hold/tail periods, law/pose non-finite, foreign
// samples, the neighbours' dropped_* and "events"), for the collect stage. Never throws
// on a malformed counters file (what is not a number is skipped).
#pragma once

#include <nlohmann/json.hpp>

#include "io/run_events.hpp"

namespace cefc::tools::run {

io::EventCounts process_events(const nlohmann::json& j, bool is_plant);

}  // namespace cefc::tools::run
