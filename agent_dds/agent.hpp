// cefc-agent's daemon entry: robot i's control loop as its own process on Cyclone DDS,
// a thin layer over the DDS-free agent library (agent/neighbour_tracker.hpp,
// chain_follower.hpp, lockstep_driver.hpp, realtime_loop.hpp: the control logic and its
// contract) with agent_dds/dds_transport.hpp (which topics and partitions, QoS) and
// agent_dds/file_sink.hpp (the files).
//
// run_agent: creates the DDS entities (SCHED_FIFO first when realtime.priority > 0, so
// Cyclone's threads inherit it), waits until DDS matched exactly the neighbours' state
// writers, the neighbours' readers and the plant (then writes <ready_dir>/agent_<i>),
// runs the LockstepDriver or the RealtimeLoop until the plant's stop tick, a signal
// (runtime::request_stop) or an error, and writes <out>/robot_<i>.csv (rows) and
// <out>/agent_<i>.json (the loop's summary plus ready, wall_time_s, time_to_match_ms,
// scheduling, deadline_misses, matched_neighbour_writers[_at_exit],
// expected_neighbour_writers), which `cefc run` merges.
// Inputs: the validated scenario (law, limits, formation, fallback, network, seed, dt,
// record_every, realtime) and AgentOptions. Units: Hz, ms as named.
// agent_<i>.json "events" (file_sink.cpp; every count 0 in a clean run), the keys:
//   foreign_writer_samples  neighbour states from a second live writer (not the pinned
//                           one, neighbour_tracker.hpp), dropped
//   implausible_samples     neighbour states outside the scenario's StateBounds, dropped
//   nonfinite_samples       neighbour states with a NaN/inf pose or velocity, dropped
//   out_of_order_samples    neighbour states whose tick did not increase, dropped
//   foreign_robot_samples   states of a robot that is not a neighbour, ignored
//   writer_restarts         new neighbour writers pinned after the old one was lost
//   writer_losses           neighbour writers lost (liveliness, disposed)
//   rejected_stop_ticks     stop ticks not from the plant's tick writer, ignored
//   nonfinite_poses         own pose measurements with a NaN/inf, dropped
//   foreign_poses           own poses not from the plant's pose writer (pinned with its
//                           tick writer at readiness) or of another robot, dropped
//   implausible_poses       own poses whose tick is beyond the plant's clock, dropped
//   foreign_plant_announcements  more than one plant announced this robot: refused to
//                           start (exit 1, the loop never ran)
//   scenario_mismatches     the plant announced another method hash: refused likewise
//   plant_silent            1 when the agent stopped its robot (zero command) because
//                           the plant was silent past plant_silence_ms or gone; then
//                           the top-level plant_silent_bound_ms (0: gone) and exit code 1.
// Returns the exit code: 0 done, 4 lockstep timeout (no pose or neighbour state within
// step_timeout_ms) or no first pose in realtime, 1 plant silent or gone (robot stopped)
// or a DDS write failed.
// Throws std::invalid_argument on bad options (exit 2 via runtime::run_guarded) and
// std::runtime_error when DDS entities cannot be created.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>

#include "core/scenario.hpp"
#include "daemon/options.hpp"
#include "runtime/options.hpp"

namespace cefc::agent_dds {

/// out_dir: robot_<i>.csv and agent_<i>.json; ready_dir: the readiness file agent_<i>;
/// plant_hz bounds the pose-triggered wait (2 plant periods).
struct AgentOptions : daemon::CommonOptions {
  int id = 1;                          ///< robot index, [1, n]
  /// Lockstep: how long to wait for the plant's pose or a neighbour's state before
  /// giving up (the plant's command timeout normally fires first) [ms].
  std::int64_t step_timeout_ms = 60000;
  /// No pose for this long once the run started: the plant is silent, the robot is
  /// stopped (zero command), exit 1 [ms]. 0 = the mode's default (lockstep 8000, above
  /// the plant's 5 s command timeout; realtime 1000 = 200 plant periods at 200 Hz).
  std::int64_t plant_silence_ms = 0;
  /// Throws std::invalid_argument naming the field when a value is out of range.
  void validate(const core::Scenario& sc) const;
};

/// Runs the agent until the plant's stop tick, a stop request (runtime/stop_signal.hpp:
/// a signal or runtime::request_stop()) or an error.
/// Returns the process exit code. Throws std::invalid_argument on bad options and
/// std::runtime_error when DDS entities cannot be created.
int run_agent(const core::Scenario& sc, const AgentOptions& opt);

}  // namespace cefc::agent_dds
