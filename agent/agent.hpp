// cefc-agent: robot i's control loop as its own process on Cyclone DDS.
//
// Messages (idl/adapter.hpp): the agent reads its own PoseMeasurement from the plant
// (partition robot/<i>), publishes its RobotState in partition robot/<i>, reads state
// only in partitions robot/<i-1> and robot/<i+1> (so DDS matches its neighbours and
// nobody else), and sends its VelocityCommand to the plant (partition robot/<i>).
//
// Lockstep (DESIGN.md "Time"; reliable, keep-last 16): on its pose of tick k the agent
// publishes s_i(k) = (p_i(k), v_i(k-1)) with v_i(-1) = 0, waits for s_{i-1}(k) and
// s_{i+1}(k) (samples of later ticks are buffered: a neighbour may be one step ahead),
// builds its view with core::build_view (tick = received = k), runs core::control_step
// and core::saturate, sends VelocityCommand(k, v_i(k)) and records the row of step k.
// The arithmetic is the simulator's, so the rows equal `cefc sim`'s bit for bit.
//
// Realtime: a loop at control_hz on CLOCK_MONOTONIC (clock_nanosleep, absolute),
// started by the plant's first pose (the plant starts when every agent is ready); the
// period grid, and the missed-period accounting (a late wake-up skips whole periods and
// counts them, agent_<i>.json "missed_periods" and "late_events" [{t_s, late_us,
// skipped}]), do not depend on the poses. The command is sent before the agent's own
// state (the state's datagrams are not on the pose -> command path). With
// realtime.priority > 0 the process (and Cyclone's threads) run SCHED_FIFO at that
// priority (agent_<i>.json "scheduling"). Each period p is POSE-TRIGGERED: at the
// period tick the agent takes the poses and neighbour samples waiting in its readers,
// then waits (a WaitSet on the pose reader's read condition and the tick reader's,
// which carries the plant's stop tick) for the first pose whose tick is newer than the
// newest one held at the tick, bounded by 2 plant periods (plant_hz) and by the
// middle of the period (at plant_hz = control_hz a wait to the period's end made a
// saturated host miss periods); it then takes the neighbour samples again
// and at once computes and sends the command, so a pose waits only for its transport
// and the step, not for the next period (plant at 200 Hz: <= 5 ms after the tick). No
// fresh pose in time: the newest pose held is used, as before, and the period is
// counted (agent_<i>.json "pose_wait_timeouts"; "pose_triggered_periods" counts the
// others). A signal sets a flag only (async-signal-safe): it is seen when the bounded
// wait returns (<= 2 plant periods) or the period sleep is interrupted. The
// neighbour samples of period p are received = p whether taken before or after the
// wait, and the step applies the shared fallback of core/neighbours.hpp: a neighbour
// without a new sample for fallback.silent_after periods, or whose writer lost its DDS
// liveliness, is silent (lost follower -> tail, eq. 13; lost predecessor -> hold +
// zero). Non-finite and out-of-order (tick not increasing, per writer) samples are
// dropped and counted.
//
// Sample-level network (scenario keys `network` and `seed`; netem/README.md): the same
// model as `cefc sim`, applied to the links into robot i (i-1 -> i, i+1 -> i; 0 -> 1
// included), each an independent netem stream seeded by (seed, from, to).
//   - Lockstep: the agent still waits for s_j(k) over reliable DDS (DDS loses nothing);
//     then sim::LinkReceiver::on_step(k, s_j(k)) -- the simulator's own receive path,
//     delays in steps by netem::delay_steps, windows compared with t_k = k dt -- returns
//     the HeldSample robot i may use at k (freshest copy released by k; its tick and the
//     step it arrived), which goes to core::build_view. Each link is called once per
//     step, k = 0, 1, ..., as Simulator::step_networked calls it, so the decisions, the
//     trajectory and the counters equal `cefc sim`'s bit for bit.
//   - Realtime: each accepted sample goes through netem::Network::decide at t = seconds
//     since the agent's control loop started and waits in a netem::DeliveryQueue until
//     its release time; released copies are fed in at the next period start as received
//     (freshest tick wins; copies of a lost or replaced writer are stale). The effective
//     delay is the model's, plus DDS's own, rounded up to the next control period.
// agent_<i>.json "network": {"<from>-><i>": {sent, delivered, dropped, duplicated,
// reordered, delayed[, queued_at_exit (realtime)]}, ...}; {} without a network section.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>

#include "core/scenario.hpp"
#include "dds/daemon_options.hpp"
#include "runtime/options.hpp"

namespace cefc::agent {

// Exit codes (the `cefc run` contract) and the time mode, shared with cefc-plant.
using runtime::kExitBadInput;
using runtime::kExitCommandTimeout;
using runtime::kExitError;
using runtime::kExitOk;
using runtime::kExitStartTimeout;
using runtime::Mode;
using runtime::mode_from_string;

/// out_dir: robot_<i>.csv and agent_<i>.json; ready_dir: the readiness file agent_<i>;
/// plant_hz bounds the pose-triggered wait (2 plant periods).
struct AgentOptions : dds::CommonOptions {
  int id = 1;                          ///< robot index, [1, n]
  /// Lockstep: how long to wait for the plant's pose or a neighbour's state before
  /// giving up (the plant's command timeout normally fires first) [ms].
  std::int64_t step_timeout_ms = 60000;
  /// Throws std::invalid_argument naming the field when a value is out of range.
  void validate(const core::Scenario& sc) const;
};

/// Runs the agent until the plant's stop tick, a signal (request_stop) or an error.
/// Returns the process exit code. Throws std::invalid_argument on bad options and
/// std::runtime_error when DDS entities cannot be created.
int run_agent(const core::Scenario& sc, const AgentOptions& opt);

/// Asks run_agent to stop (async-signal-safe).
void request_stop() noexcept;

}  // namespace cefc::agent
