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

// Exit codes (the `cefc run` contract) and the time mode, shared with cefc-agent.
using runtime::kExitBadInput;
using runtime::kExitCommandTimeout;
using runtime::kExitError;
using runtime::kExitOk;
using runtime::kExitStartTimeout;
using runtime::Mode;
using runtime::mode_from_string;

/// out_dir: robot_0.csv (if serving 0) and plant.json; ready_dir: also writes the file
/// `plant` there once started ("" = none); control_hz: the rate of robot 0's state.
/// Start: every served agent announced readiness over DDS (idl/ready.hpp) and every
/// writer matched; then the plant announces its own (role plant, id 0).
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
/// timeout, 1 error). Throws std::invalid_argument on bad options.
int run_plant(const core::Scenario& sc, const PlantOptions& opt);

}  // namespace cefc::plant
