// Follower: one robot's formation controller for a host's own loop, in the ros2_control
// manner. The host owns the clock, the messaging and the drive; the Follower owns the
// control law (agent::ChainFollower, the same step the simulator and the daemons run).
//
// Lifecycle: unconfigured --configure()--> inactive --activate()--> active
//            active --deactivate()--> inactive;  any --reset()--> unconfigured.
// An inactive or unconfigured follower commands zero.
//
// Per control period the host calls, in any order:
//   on_pose(t, p)                  the robot's own position [m, world] at host time t [s];
//   on_predecessor(t, state)       robot i-1's state as its messaging delivered it, t = the
//   on_follower(t, state)          time of its position on the sender's clock (only its
//                                  order matters: an older state never replaces a newer);
//                                  it counts as arrived for the next update (age 0 there);
//   update(t, period) -> command   the world velocity to apply until the next update.
// Time t is seconds on the host's clock (monotonic, not a period index). The follower
// maps it to control periods of `period` seconds counted from activate(); neighbour
// samples older than the scenario's fallback limit make the robot hold (predecessor
// silent: zero command) or act as the tail (follower silent), docs/fallback.md.
//
// Robot 0: a follower whose predecessor is robot 0 may compute robot 0 from the
// configured reference itself (FollowerSetup::robot0_from_reference), so a fleet without a
// plant process can run the chain; on_predecessor is then not needed.
//
// Loops that pace themselves by period index and keep the neighbours' samples in their
// own NeighbourTracker (the daemons' LockstepDriver and RealtimeLoop through LoopShell,
// the simulator's per-robot delayed reading) run the same class through step(): the
// same control step (ChainFollower::step) on the samples they hold. step() is for a
// follower owned by one loop thread: it is not serialised with the host calls above,
// and an inactive follower's step() commands zero (mode kHold).
//
// Contract: configure() copies everything it needs (no reference to the caller's
// scenario is kept). Every method may be called from any thread; calls are serialised
// by an internal mutex (a messaging thread may deliver while the control thread
// updates). configure() throws std::invalid_argument naming the field, the value and what
// is allowed (the scenario loader's words); update() never throws: before activate(),
// with a non-finite or non-increasing time, or before any pose, it returns a zero command
// with `error` saying why.
#pragma once

#include <cstdint>
#include <mutex>
#include <optional>
#include <string>

#include "agent/chain_follower.hpp"
#include "core/neighbours.hpp"
#include "core/reference.hpp"

namespace cefc::agent {

/// What a neighbour publishes: position, the velocity it applied, the meet law's relay.
struct NeighbourState {
  core::Vec2 p = core::Vec2::Zero();
  core::Vec2 v = core::Vec2::Zero();
  core::Relay relay{};
};

/// Everything a Follower is configured from.
struct FollowerSetup {
  FollowerConfig follower;           ///< law, limits, fallback, offsets, robot id
  bool robot0_from_reference = false;  ///< robot 1 only: compute robot 0 from the reference
  core::Vec2 robot0_start = core::Vec2::Zero();  ///< robot 0's position at activate() [m]
  /// Robot i of a scenario: FollowerConfig::from_scenario, robot 0's start from its
  /// robots[0]; robot0_from_reference stays false (the host decides).
  static FollowerSetup from_scenario(const core::Scenario& sc, int i);
};

/// What update() returns.
struct FollowerCommand {
  core::Vec2 v = core::Vec2::Zero();  ///< world velocity to apply [m/s]; zero on error
  core::ViewMode mode = core::ViewMode::kNormal;
  core::LawOutput law;                ///< e, E, q, V of this period
  std::string error;                  ///< empty when the command is the law's
  bool ok() const { return error.empty(); }
};

class Follower {
 public:
  enum class State : std::uint8_t { kUnconfigured, kInactive, kActive };

  /// Validates and copies the setup; unconfigured or inactive -> inactive. Throws
  /// std::invalid_argument (and stays as it was) on a bad setup or when active.
  void configure(const FollowerSetup& setup);
  /// inactive -> active at host time t [s]: period 0 starts at t. Throws
  /// std::logic_error when not inactive.
  void activate(double t);
  /// active -> inactive (commands zero; the samples held are forgotten).
  void deactivate();
  /// any -> unconfigured.
  void reset();
  State state() const;

  void on_pose(double t, const core::Vec2& p);
  void on_predecessor(double t, const NeighbourState& s);
  void on_follower(double t, const NeighbourState& s);
  /// The command for the period that starts at host time t; `period` [s] is the host's
  /// control period (> 0). Never throws.
  FollowerCommand update(double t, double period);
  /// What this robot publishes after update(): its position and applied velocity.
  NeighbourState published() const;

  /// The loops' path (see the header): the control step at period index `period` on
  /// the tracker's held samples (the mode goes to tracker.note_mode), or on the held
  /// samples given (`follower` nullptr for the last robot). Active only; never throws.
  const FollowerOutput& step(const core::Vec2& p_self, NeighbourTracker& tracker, std::int64_t period) noexcept;
  const FollowerOutput& step(const core::Vec2& p_self, const core::HeldSample& pred,
                             const core::HeldSample* follower, std::int64_t period) noexcept;
  /// Steps of each mode since configure() (both paths).
  std::int64_t hold_steps() const;
  std::int64_t tail_steps() const;
  std::int64_t law_nonfinite() const;
  /// The last step's output (either path; a default output before the first).
  const FollowerOutput& last() const;

 private:
  std::int64_t period_index(double t) const;
  static core::HeldSample held(std::int64_t tick, std::int64_t received, const NeighbourState& s);
  std::int64_t arrival_period() const;
  FollowerCommand zero(std::string why);
  const FollowerOutput& inactive_output() noexcept;

  mutable std::mutex m_;
  State state_ = State::kUnconfigured;
  FollowerSetup setup_;
  std::optional<ChainFollower> step_;
  std::optional<core::ReferenceProfile> reference_;
  double t0_ = 0.0, last_t_ = 0.0, period_ = 0.0;
  bool updated_ = false;
  std::optional<core::Vec2> pose_;
  core::HeldSample pred_, follower_;
  core::Vec2 robot0_ = core::Vec2::Zero();
  NeighbourState published_;
  FollowerOutput inactive_;  // step()'s output while not active: zero command, hold
};

}  // namespace cefc::agent
