// Safety events of a run, for summary.json's one "events" section (io/results.hpp).
//
// Every process reports counters of what its guards did (plant.json "safety"."events",
// agent_<i>.json's fallback and drop counters and its "events" object; cefc sim: its
// fallback and non-finite counters). Each counter is one event KIND, classified by name:
//
//   attack: something wrote what an honest chain never writes: a sample or command from
//     a writer that is not the expected robot, an implausible sample or command, a tick
//     or stop tick the clock did not issue. Kinds whose name contains "foreign",
//     "implausible" or "rejected" (foreign_commands, foreign_samples,
//     foreign_writer_samples, implausible_commands, implausible_samples, ticks_rejected,
//     rejected_stop_ticks, ...). A run with any attack event is not `converged` and
//     `cefc run` exits kExitAttack (tools/commands.hpp).
//   fault: a failure an honest system has and survives by its fallback: watchdog stops,
//     clamped commands, neighbour fallback (hold_periods, tail_periods), dropped
//     non-finite or out-of-order samples, non-finite law input, a silent plant, a
//     restart. Every other kind. Faults are counted, the metrics say what they cost.
//
// The section: {"attack_kinds": [...], "fault_kinds": [...] (the kinds seen, sorted),
// "processes": {name: {kind: count}}, "totals": {"attack": N, "fault": M,
// "by_kind": {kind: count}}}.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

namespace cefc::io {

enum class EventClass : std::uint8_t { kAttack, kFault };

/// attack for kinds naming "foreign", "implausible" or "rejected"; fault otherwise.
EventClass classify_event(std::string_view kind);

/// kind -> count of one process.
using EventCounts = std::map<std::string, std::int64_t>;

/// Adds every numeric member of `obj` (an object of counters) into `counts`.
void add_numeric_counters(const nlohmann::json& obj, EventCounts& counts);

/// The summary.json "events" section of processes name -> counts (layout above).
nlohmann::json events_json(const std::map<std::string, EventCounts>& processes);

/// totals.attack of an events section; 0 for null or a section without totals.
std::int64_t attack_events(const nlohmann::json& events);

}  // namespace cefc::io
