// LoopShell: what robot i's two control loops (LockstepDriver, RealtimeLoop) do alike
// around the one control step (agent::Follower::step), whatever paces them:
//   - the neighbours: a NeighbourTracker (the mode's intake) and the writers pinned at
//     readiness (pin_writers: Transport::neighbour_writers);
//   - the pose filter: a pose of another robot or not from the plant's pose writer
//     (Transport::plant_pose_writer; 0 = any) is dropped and counted (foreign_poses, an
//     attack), so are those the transport dropped itself (on_dropped); a non-finite one
//     (pose_nonfinite, a fault); one whose tick is negative or beyond what the plant's
//     clock can have reached (the loop's max_tick: lockstep the step in progress + 1,
//     realtime the plant's clock extrapolated from its first pose + 1 s; implausible_poses,
//     an attack). A forged pose far ahead is therefore never the "newest pose" that would
//     hide every real one (the loop would call the plant silent and stop its robot);
//   - the admission: what the transport dropped before the history counts as the
//     tracker would have counted it (on_dropped), and the transport's admission follows
//     the tracker's pins (sync_pins: Transport::pin_neighbour);
//   - the stop-writer check: a stop tick counts only from the plant's tick writer
//     (Transport::plant_tick_writer; any writer while none is pinned); any other is
//     ignored and counted (rejected_stop_ticks, kStopRejected);
//   - the step: agent::Follower (the class an embedding links), stepped on the tracker's
//     samples (Follower::step, i.e. ChainFollower::step); applied() keeps its
//     output, which the next state carries (v_i(k-1), the law's diagnostics and relay);
//   - the messages: the state s_i = (pose, v_prev, law of the step before) and the
//     command;
//   - the zero-command stop when the plant is silent or gone (plant_silent, kPlantSilent);
//   - the summary's common part (tracker, follower modes, the counters above).
// The loop owns the pacing (steps or periods), the waiting and its own counters. No DDS,
// no clock: stamps come from the caller. Errors: the constructor throws
// std::invalid_argument (robot, scenario, config); nothing throws afterwards.
#pragma once

#include <cstdint>

#include "agent/chain_follower.hpp"
#include "agent/follower.hpp"
#include "agent/diagnostics.hpp"
#include "agent/neighbour_tracker.hpp"
#include "agent/samples.hpp"
#include "agent/transport.hpp"

namespace cefc::agent {

class LoopShell {
 public:
  /// `transport` and `sink` must outlive the shell.
  LoopShell(const core::Scenario& sc, int robot, TimeMode mode, const FollowerConfig& config,
            Transport& transport, DiagnosticsSink& sink);

  int robot() const { return i_; }
  NeighbourTracker& tracker() { return tracker_; }
  const NeighbourTracker& tracker() const { return tracker_; }
  const Follower& follower() const { return follower_; }

  /// Pins the neighbours' writers the transport matched at readiness.
  void pin_writers();
  /// The pose filter: true for a finite pose of this robot from the plant's pose writer
  /// with a tick in [0, max_tick].
  bool accept_pose(const PoseSample& p, std::int64_t max_tick);
  /// `count` samples the transport dropped itself (Inbox::on_dropped).
  void on_dropped(Dropped kind, int robot_id, std::int64_t count);
  /// The transport's admission follows the tracker's pinned writers (after each poll).
  void sync_pins() {
    tracker_.sync_pins([this](int robot, std::uint64_t writer) { tr_.pin_neighbour(robot, writer); });
  }
  /// The stop-writer check (at step or period `at`, for the event); true once a stop
  /// tick of the plant's writer arrived.
  void on_stop(std::uint64_t writer, std::int64_t at);
  bool stop_signal() const { return stop_signal_; }

  /// The control step on the tracker's samples at step/period `now`.
  const FollowerOutput& step(const core::Vec2& p_self, std::int64_t now) {
    return follower_.step(p_self, tracker_, now);
  }
  /// The step's output was applied (its command sent): the next state carries it.
  void applied(const FollowerOutput& r) {
    v_prev_ = r.v_world;
    out_ = r.law;
  }
  /// s_i(tick) = (pose, v_i of the step before, that step's diagnostics and meet relay).
  StateSample state(std::int64_t tick, std::int64_t stamp_ns, const core::Pose2& pose) const;
  /// Robot i's command of `tick`.
  CommandSample command(std::int64_t tick, std::int64_t stamp_ns, const core::Vec2& v) const;
  /// v_i of the last applied step (zero before the first).
  const core::Vec2& v_prev() const { return v_prev_; }

  /// The zero-command stop: a zero command for `tick` (best effort: the plant may be
  /// gone); records the plant silent for `bound_ms` (0: gone) and reports kPlantSilent.
  void stop_robot(std::int64_t tick, std::int64_t stamp_ns, std::int64_t silent_ms,
                  std::int64_t bound_ms);

  /// Fills the common part of a summary: tracker counters, hold/tail/law_nonfinite,
  /// pose_nonfinite, foreign_poses, implausible_poses, rejected_stop_ticks, plant_silent(_ms).
  void report(Summary& s) const;

 private:
  int i_;
  Transport& tr_;
  DiagnosticsSink& sink_;
  NeighbourTracker tracker_;
  Follower follower_;  // the one robot's controller an embedding links (agent/follower.hpp)
  core::Vec2 v_prev_ = core::Vec2::Zero();  // v_i(k-1)
  core::LawOutput out_;                      // step k-1's law output
  bool stop_signal_ = false;
  std::int64_t pose_nonfinite_ = 0, foreign_poses_ = 0, implausible_poses_ = 0;
  std::int64_t rejected_stops_ = 0;
  bool plant_silent_ = false;
  std::int64_t plant_silent_ms_ = 0;
};

}  // namespace cefc::agent
