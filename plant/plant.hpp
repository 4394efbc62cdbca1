// cefc-plant: the robots' stand-in. Integrates the kinematics of the robots it serves
// (ideal, eq. 5, or the swerve plant of core/swerve.hpp) under zero-order hold of the
// last command, publishes each robot's PoseMeasurement (partition robot/<i>), and owns
// the step counter and the stop Tick.
//
// Robot 0, the reference, is a ROLE OF THE PLANT: the plant that serves robot 0 moves it
// with the scenario's reference velocity, publishes its RobotState in partition robot/0
// (s_0(k) = (p_0(k), v_0(k-1)), v_0(-1) = 0, like any agent's state) and records its rows
// in robot_0.csv. No separate process: robot 0 has no law to run.
//
// Lockstep step k (docs/design.md, "One lockstep step k"): publish p_i(k) for every served
// robot (the pose carries k: no per-step Tick) and, when k is a multiple of 6, robot 0's
// states s_0(k+1) .. s_0(k+6) in one datagram (robot 0 is the reference, known in
// advance; s_0(0) at step 0); take VelocityCommand(k) of every
// served robot i >= 1 (timeout: exit 4); integrate with core::integrate_robot
// (core/plant_step.hpp), as sim::Simulator does; k + 1. The steps run on Cyclone's
// receive thread (a listener on the command reader). After the last step: Tick{stop}.
// Same arithmetic => the simulator's bits. plant.json lockstep_profile: where a step's
// time goes (publish, pose -> the last command's stamp, that command -> taken, the step).
//
// Realtime: a loop at plant_hz (dt = its own period) with zero-order hold of the newest
// command; poses every period; robot 0's state at the control rate (no periodic tick:
// the poses carry the plant step); after scenario duration seconds of wall time,
// Tick{stop}.
//
// Safety (plant/command_guard.hpp): every command is checked before it is applied:
// non-finite or implausible (beyond 10 v_max) -> dropped; beyond the scenario's limits
// -> clamped; a tick outside the window of the step in progress -> dropped without
// becoming the ordering reference. Realtime: a robot whose newest command is older than
// --watchdog-periods control periods (default 3) is stopped until a fresh one arrives.
// Every decision is counted in plant.json "safety" (per robot and "events" totals).
//
// Command sources (plant/command_intake.cpp): the command reader admits only the served
// followers' ids (dds/admission.hpp, resource limits: one instance each, the mode's
// depth). At the start the plant pins, per robot i, the one command writer in robot/<i>
// of the participant that announced readiness as agent i; from then on the admission
// drops every other writer's command for robot i before it enters the history (so a
// flood cannot push the real commands out), counted as foreign_commands; a command
// whose robot_id is not its writer's robot/<j> partition's robot is dropped as
// foreign_partition_commands (both attacks). A pinned writer silent for the lease
// (realtime: kStateLeasePeriods control periods; lockstep: the command timeout) is
// replaced by the writer of a participant that announced readiness as that robot with
// the plant's method hash (a restarted agent: command_writer_restarts, a fault); nothing
// else can take a robot over. A command rate above 4 x the control rate counts
// implausible_command_rate (command_guard.hpp).
//
// One scenario per run (idl/ready.hpp): the plant announces its robots at once (not
// started) with io::method_hash of its scenario, and again when it starts. Before the
// start it refuses (exit 1, the reason logged, plant.json written, the stop tick sent,
// no robot moved) when an agent or another plant announced another method hash
// (scenario_mismatches, a fault), when two participants announced one of its agents
// (foreign_agent_announcements) or another plant announced one of its robots
// (foreign_plant_announcements; both attacks). Mid-run the same announcements are
// counted (a second agent beside a live pinned one: its commands are dropped anyway).
//
// Several plants may each serve a subset (--robots); the plant serving robot 0 should
// also serve robot 1 in lockstep (otherwise nothing paces robot 0's states).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "core/scenario.hpp"
#include "daemon/options.hpp"
#include "runtime/options.hpp"

namespace cefc::plant {

/// out_dir: robot_0.csv (if serving 0) and plant.json; ready_dir: also writes the file
/// `plant` there once started ("" = none); control_hz: the rate of robot 0's state.
/// Start: every served agent announced readiness over DDS (idl/ready.hpp) with the
/// plant's method hash, its command writer is pinned and every writer matched; then the
/// plant announces it started (role plant, each served robot's id).
struct PlantOptions : daemon::CommonOptions {
  std::vector<int> robots;               ///< served robots, ascending; may include 0
  std::int64_t command_timeout_ms = 5000;
  std::int64_t start_timeout_ms = 30000;
  /// Realtime command watchdog: a robot whose newest command is older than this many
  /// control periods is stopped (zero velocity) until a fresh one arrives. > 0.
  double watchdog_periods = 3.0;
  void validate(const core::Scenario& sc) const;
};

/// "all" or a comma list "0,1,2"; throws std::invalid_argument naming the bad item.
std::vector<int> parse_robot_list(const std::string& list, int n);

/// Runs the plant; returns the process exit code (0, 3 start timeout, 4 command
/// timeout, 1 error or refused to start). Throws std::invalid_argument on bad options.
int run_plant(const core::Scenario& sc, const PlantOptions& opt);

}  // namespace cefc::plant
