// The plant's protection of the robots against bad commands (DDS-free, one object for
// all the robots a plant serves). Every command a plant receives passes check(), and in
// realtime every period passes watchdog(); what they decide is what the plant applies.
//
// check(robot, tick, v, expected) for a command of `robot` computed for `tick`:
//   1. non-finite v                                   -> kNonFinite, dropped
//   2. |v| beyond kImplausibleFactor x v_max (per axis, or the norm with norm
//      saturation; v_max infinite: kNoLimitCeiling m/s) -> kImplausible, dropped
//   3. tick outside the window:
//        lockstep: tick must be in [expected, expected + kLockstepAhead] where expected
//        is the step the plant is waiting for (a real agent is never further ahead);
//        realtime: tick = the plant step of the pose the command was computed from,
//        must be <= expected (the plant's current step) and >= the newest accepted one
//        (an agent that saw no new pose re-sends the same tick)
//      else                                            -> kTickRejected, dropped; the
//      rejected tick never becomes the ordering reference, so a forged tick far ahead
//      cannot lock out the real controller
//   4. lockstep: tick <= the newest accepted tick      -> kOutOfOrder, dropped
//   5. v beyond the scenario's limits (core::saturate: per axis or norm v_max; the
//      norm check has a relative tolerance of 1e-12 so an agent's own saturated
//      command is never rescaled)                      -> kClamped, v saturated, applied
//   6. otherwise                                       -> kAccepted, applied as is.
// The swerve plant applies its own wheel-speed and steering limits (core::swerve_step)
// on top; the ideal plant applies v as returned.
//
// Rate: every command check() sees counts towards its robot's rate, per window of 1 s
// (realtime; now_ns) or of kRateWindowSteps steps (lockstep; `expected`). A window with
// more than kRateFactor x the control rate (realtime: control_hz per second; lockstep: one
// command per step) is counted once (rate_windows, plant.json
// "implausible_command_rate"): an honest agent sends one command per control period, so
// a flood from the robot's own writer is suspicious even when each command passes.
//
// watchdog(robot, now_ns) (realtime): true while the robot's newest accepted command is
// older than the bound (default 3 control periods; before the first command the start of
// the loop counts as the last one): the plant commands zero velocity. A stop and its end
// are counted; the stop ends with the next accepted command.
#pragma once

#include <cstdint>
#include <vector>

#include "core/saturation.hpp"
#include "core/types.hpp"

namespace cefc::plant {

enum class CommandVerdict : std::uint8_t {
  kAccepted, kClamped, kNonFinite, kImplausible, kTickRejected, kOutOfOrder
};
const char* to_string(CommandVerdict v);
/// Applied (accepted or clamped) or dropped.
inline bool applied(CommandVerdict v) {
  return v == CommandVerdict::kAccepted || v == CommandVerdict::kClamped;
}

/// Counters of one robot's commands (plant.json "safety").
struct CommandCounters {
  std::int64_t accepted = 0, clamped = 0, nonfinite = 0, implausible = 0, tick_rejected = 0,
               out_of_order = 0;
  std::int64_t watchdog_stops = 0;       ///< times the watchdog stopped the robot
  std::int64_t watchdog_periods = 0;     ///< plant periods spent stopped by it
  double max_command_age_s = 0.0;        ///< oldest command the watchdog saw in force [s]
  double max_applied_speed = 0.0;        ///< largest applied |v| (per axis, or norm) [m/s]
  std::int64_t rate_windows = 0;         ///< windows with more than kRateFactor x the control rate
  // The plant's source checks before the guard (plant/plant.hpp), per claimed robot:
  std::int64_t foreign_partition = 0;    ///< robot_id not its writer's robot/<j> partition's
  std::int64_t foreign_writer = 0;       ///< not the robot's pinned command writer
  std::int64_t writer_restarts = 0;      ///< a new writer pinned after the old one was gone
};

struct CommandGuardConfig {
  core::Limits limits;                ///< the scenario's saturation
  bool realtime = false;
  std::int64_t watchdog_ns = 60000000;  ///< command age that stops a robot (realtime) [ns], > 0
  double control_hz = 50.0;             ///< realtime: the agents' command rate [Hz], > 0
};

class CommandGuard {
 public:
  static constexpr double kImplausibleFactor = 10.0;
  static constexpr double kNoLimitCeiling = 1e3;  ///< [m/s]
  static constexpr std::int64_t kLockstepAhead = 1;
  static constexpr double kRateFactor = 4.0;
  static constexpr std::int64_t kRateWindowSteps = 100;
  static constexpr std::int64_t kRateWindowNs = 1000000000;

  /// robots: the largest robot index served + 1 (indexes 0..robots-1 are valid).
  /// start_ns: the loop's start, the watchdog's reference before the first command.
  /// Throws std::invalid_argument for watchdog_ns <= 0, control_hz <= 0 or v_max <= 0.
  CommandGuard(const CommandGuardConfig& config, int robots, std::int64_t start_ns = 0);

  /// Checks (and clamps) v; see the header for the rules. now_ns: when it arrived.
  CommandVerdict check(int robot, std::int64_t tick, core::Vec2& v, std::int64_t expected,
                       std::int64_t now_ns);
  /// Realtime: true when the robot must be stopped now (its command is too old).
  bool watchdog(int robot, std::int64_t now_ns);
  /// Notes the velocity the plant applied to the robot this period (max_applied_speed).
  void note_applied(int robot, const core::Vec2& v);
  /// Restarts every robot's watchdog reference at now_ns (the loop's start).
  void start(std::int64_t now_ns);

  const CommandCounters& counters(int robot) const { return robot_[static_cast<std::size_t>(robot)].c; }
  /// The plant's source checks count here too (plant/command_intake.cpp).
  CommandCounters& counters(int robot) { return robot_.at(static_cast<std::size_t>(robot)).c; }
  std::int64_t last_tick(int robot) const { return robot_[static_cast<std::size_t>(robot)].last_tick; }
  const CommandGuardConfig& config() const { return cfg_; }

 private:
  struct Robot {
    std::int64_t last_tick = -1;
    std::int64_t last_ns = 0;
    bool stopped = false;
    std::int64_t rate_start = 0;  // the window's first ns (realtime) or step (lockstep)
    std::int64_t rate_count = 0;
    bool rate_counted = false;
    CommandCounters c;
  };
  bool implausible(const core::Vec2& v) const;
  void count_rate(Robot& r, std::int64_t expected, std::int64_t now_ns);
  bool beyond_limits(const core::Vec2& v) const;
  CommandGuardConfig cfg_;
  std::vector<Robot> robot_;
};

}  // namespace cefc::plant
