// Safety events of a run, for summary.json's one "events" section (io/results.hpp).
//
// Every process reports counters of what its guards did (plant.json "safety"."events",
// agent_<i>.json's fallback and drop counters and its "events" object; cefc sim: its
// fallback and non-finite counters). Each counter is one event KIND, and kEventKinds
// below is the one table that names every kind and decides its class:
//
//   attack: something wrote what an honest chain never writes: a sample or command from
//     a writer that is not the expected robot, an implausible sample or command, a tick
//     or stop tick the clock did not issue. A run with any attack event is not
//     `converged` and `cefc run` exits kExitAttack (tools/commands.hpp).
//   fault: a failure an honest system has and survives by its fallback: watchdog stops,
//     clamped commands, neighbour fallback (hold_periods, tail_periods), dropped
//     non-finite or out-of-order samples, non-finite law input, a silent plant, a
//     restart. Faults are counted, the metrics say what they cost.
//
// The producers write each counter under event_name(kind), so a kind's name and its
// class change together, in this table only. A counter whose name is not in the table
// (a producer that wrote a name by hand) is counted as an attack (fail closed: an
// unclassified counter never hides one) and listed in "unknown_kinds".
//
// The section: {"attack_kinds": [...], "fault_kinds": [...] (the kinds seen, sorted),
// "unknown_kinds": [...], "processes": {name: {kind: count}}, "totals": {"attack": N,
// "fault": M, "by_kind": {kind: count}}}.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

namespace cefc::io {

enum class EventClass : std::uint8_t { kAttack, kFault };

/// Every counter a process reports as a safety event.
enum class EventKind : std::uint8_t {
  // plant.json safety.events (plant/command_guard.hpp)
  kClampedCommands, kNonfiniteCommands, kImplausibleCommands, kTicksRejected,
  kOutOfOrderCommands, kForeignCommands, kWatchdogStops,
  kForeignPartitionCommands, kImplausibleCommandRate, kCommandWriterRestarts,
  kForeignAgentAnnouncements, kForeignPlantAnnouncements, kScenarioMismatches,
  // agent_<i>.json events (agent/neighbour_tracker.hpp, the loops)
  kForeignWriterSamples, kForeignPartitionSamples, kImplausibleSamples, kNonfiniteSamples,
  kOutOfOrderSamples, kForeignRobotSamples, kWriterRestarts, kWriterLosses,
  kRejectedStopTicks, kNonfinitePoses, kPlantSilent, kPredictionMisses,
  kForeignPoses, kImplausiblePoses,
  // agent_<i>.json top level and cefc sim (the follower's fallback counters)
  kHoldPeriods, kTailPeriods, kLawNonfinite, kPoseNonfinite, kForeignSamples,
  kDroppedNonfiniteSamples, kDroppedOutOfOrderSamples,
  // cefc run's supervisor
  kAgentRestarts,
};

struct EventKindInfo {
  EventKind kind;
  std::string_view name;  ///< the counter's name in the processes' JSON and summary.json
  EventClass cls;
};

/// The table, in EventKind order.
inline constexpr std::array<EventKindInfo, 35> kEventKinds{{
    {EventKind::kClampedCommands, "clamped_commands", EventClass::kFault},
    {EventKind::kNonfiniteCommands, "nonfinite_commands", EventClass::kFault},
    {EventKind::kImplausibleCommands, "implausible_commands", EventClass::kAttack},
    {EventKind::kTicksRejected, "ticks_rejected", EventClass::kAttack},
    {EventKind::kOutOfOrderCommands, "out_of_order_commands", EventClass::kFault},
    {EventKind::kForeignCommands, "foreign_commands", EventClass::kAttack},
    {EventKind::kWatchdogStops, "watchdog_stops", EventClass::kFault},
    {EventKind::kForeignPartitionCommands, "foreign_partition_commands", EventClass::kAttack},
    {EventKind::kImplausibleCommandRate, "implausible_command_rate", EventClass::kAttack},
    {EventKind::kCommandWriterRestarts, "command_writer_restarts", EventClass::kFault},
    {EventKind::kForeignAgentAnnouncements, "foreign_agent_announcements", EventClass::kAttack},
    {EventKind::kForeignPlantAnnouncements, "foreign_plant_announcements", EventClass::kAttack},
    {EventKind::kScenarioMismatches, "scenario_mismatches", EventClass::kFault},
    {EventKind::kForeignWriterSamples, "foreign_writer_samples", EventClass::kAttack},
    {EventKind::kForeignPartitionSamples, "foreign_partition_samples", EventClass::kAttack},
    {EventKind::kImplausibleSamples, "implausible_samples", EventClass::kAttack},
    {EventKind::kNonfiniteSamples, "nonfinite_samples", EventClass::kFault},
    {EventKind::kOutOfOrderSamples, "out_of_order_samples", EventClass::kFault},
    {EventKind::kForeignRobotSamples, "foreign_robot_samples", EventClass::kAttack},
    {EventKind::kWriterRestarts, "writer_restarts", EventClass::kFault},
    {EventKind::kWriterLosses, "writer_losses", EventClass::kFault},
    {EventKind::kRejectedStopTicks, "rejected_stop_ticks", EventClass::kAttack},
    {EventKind::kNonfinitePoses, "nonfinite_poses", EventClass::kFault},
    {EventKind::kPlantSilent, "plant_silent", EventClass::kFault},
    {EventKind::kPredictionMisses, "prediction_misses", EventClass::kFault},
    {EventKind::kForeignPoses, "foreign_poses", EventClass::kAttack},
    {EventKind::kImplausiblePoses, "implausible_poses", EventClass::kAttack},
    {EventKind::kHoldPeriods, "hold_periods", EventClass::kFault},
    {EventKind::kTailPeriods, "tail_periods", EventClass::kFault},
    {EventKind::kLawNonfinite, "law_nonfinite", EventClass::kFault},
    {EventKind::kPoseNonfinite, "pose_nonfinite", EventClass::kFault},
    {EventKind::kForeignSamples, "foreign_samples", EventClass::kAttack},
    {EventKind::kDroppedNonfiniteSamples, "dropped_nonfinite_samples", EventClass::kFault},
    {EventKind::kDroppedOutOfOrderSamples, "dropped_out_of_order_samples", EventClass::kFault},
    {EventKind::kAgentRestarts, "agent_restarts", EventClass::kFault},
}};

/// The counter name of a kind (kEventKinds).
constexpr std::string_view event_name(EventKind k) {
  return kEventKinds[static_cast<std::size_t>(k)].name;
}
/// event_name as a std::string (a JSON key).
inline std::string event_key(EventKind k) { return std::string(event_name(k)); }
/// The class of a kind (kEventKinds).
constexpr EventClass event_class(EventKind k) {
  return kEventKinds[static_cast<std::size_t>(k)].cls;
}

/// The kind a counter name names; nullopt for a name not in kEventKinds.
std::optional<EventKind> find_event(std::string_view name);

/// The class of a counter name by kEventKinds; kAttack for a name not in it (fail closed).
EventClass classify_event(std::string_view name);

/// kind -> count of one process.
using EventCounts = std::map<std::string, std::int64_t>;

/// Adds every numeric member of `obj` (an object of counters) into `counts`.
void add_numeric_counters(const nlohmann::json& obj, EventCounts& counts);

/// The summary.json "events" section of processes name -> counts (layout above).
nlohmann::json events_json(const std::map<std::string, EventCounts>& processes);

/// totals.attack of an events section; 0 for null or a section without totals.
std::int64_t attack_events(const nlohmann::json& events);

}  // namespace cefc::io
