// What `cefc run` reports of each child process: its exit (process_json, for
// summary.json "processes") and its safety events from its counters file
// (process_events: plant.json "safety" "events"; agent_<i>.json hold/tail periods,
// law/pose non-finite, foreign samples, the neighbours' dropped_* and "events").
// Inputs: the supervisor's child record and the parsed counters JSON. Never throws on a
// malformed counters file (what is not a number is skipped).
#pragma once

#include <filesystem>

#include <nlohmann/json.hpp>

#include "io/run_events.hpp"
#include "runtime/supervisor.hpp"

namespace cefc::tools::run {

nlohmann::json process_json(const runtime::Child& ch, const std::filesystem::path& out);
io::EventCounts process_events(const nlohmann::json& j, bool is_plant);

}  // namespace cefc::tools::run
