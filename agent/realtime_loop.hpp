// RealtimeLoop: robot i's realtime control loop over a Transport and a Clock.
//
// run(): a loop at control_hz on the clock's absolute grid, started by the plant's
// first pose (periods before it are not control periods). Per period p:
//   1. take everything waiting (neighbour states are received = p);
//   2. POSE TRIGGER: wait (Transport::wait on poses and the stop signal) for the first
//      pose newer than the newest one held at the period tick, at most 2 plant periods
//      (plant_hz) and never past the middle of the period; no fresh pose in time: the
//      newest held pose is used and the period counted (pose_wait_timeouts; else
//      pose_triggered);
//   3. take the states again, release the sample-level network's copies, and update(p):
//      the ChainFollower step on the newest pose and the tracker's samples, the command
//      (tick = the pose's tick, a latency probe) BEFORE the state (the state is not on the
//      pose -> command path), the row (t = pose tick / plant_hz + the pose's age);
//   4. the next period on the grid; a late wake-up skips whole periods and counts them
//      (missed_periods, late_events).
// The stop flag or the stop signal ends it (seen at the latest after the bounded wait);
// a stop tick not from the plant's tick writer (Transport::plant_tick_writer) is
// ignored and counted (rejected_stop_ticks, kStopRejected).
// Poses: only the plant's pose writer's (pinned at readiness), ticks within the plant's
// clock as its first pose showed it (max_pose_tick, LoopShell::accept_pose): a pose far
// ahead is counted as an attack and never hides the real ones.
// Plant silence (run() only): no new pose for plant_silence after the first one: the
// robot is stopped (a zero command, tick = the newest pose's) and run() ends with
// RunEnd::kPlantSilent (Summary::plant_silent, kPlantSilent). The silence is counted in
// the loop's own running time: of a gap between two checks longer than kStallPeriods
// control periods (a stall of this process: SIGSTOP, a frozen VM) only that much counts,
// so after a stall of its own the loop drains what arrived, goes on on the grid (the
// skipped periods counted as late) and gives the plant the whole bound again.
// Clocks: every decision here is on this loop's own clock: the row's t is the pose's
// plant step time plus the time since the pose ARRIVED, plant silence and the stall rule
// use the loop's clock only, and the fallback counts periods of this loop. Senders'
// stamps (another process's CLOCK_MONOTONIC; another host's when the run spans machines)
// are read only as far as they are this clock: a neighbour's link whose fastest trip
// (arrival - stamp) is in [0, kSameClockMaxNs] keeps its stamps (their ages are what
// meet_delay compensates, max_age); another link's stamps are moved onto this clock by
// that fastest trip (Summary::state_clock_mismatch: a clock offset cancels, the link's
// least latency is not seen). A pose's age enters pose_age_at_use, a one-way latency,
// when one_way_plausible (in [0, kOneWayMaxNs]), else Summary::pose_age_clock_mismatch.
// update(p) alone is the embedding API: one period at the caller's time, no waiting
// (examples/embed/embed_follower.cpp); call start() once before the first update.
// Errors: the constructor throws std::invalid_argument (robot, rates, scenario);
// nothing throws afterwards.
#pragma once

#include <atomic>
#include <chrono>
#include <map>
#include <cstdint>
#include <optional>
#include <vector>

#include "agent/chain_follower.hpp"
#include "agent/diagnostics.hpp"
#include "agent/lockstep_driver.hpp"
#include "agent/loop_shell.hpp"
#include "agent/neighbour_tracker.hpp"
#include "agent/transport.hpp"

namespace cefc::agent {

struct RealtimeOptions {
  double control_hz = 50.0;  ///< (0, plant_hz]
  double plant_hz = 200.0;   ///< the pose rate; bounds the pose-trigger wait
  /// Longest wait for the plant's first pose.
  std::chrono::milliseconds start_timeout{60000};
  /// No new pose for this long (after the first): the plant is silent, the robot is
  /// stopped and run() ends. 200 plant periods at the default rates; > 0.
  std::chrono::milliseconds plant_silence{1000};
};

class RealtimeLoop final : private Inbox {
 public:
  /// Of a longer gap between two plant-silence checks (a stall of this process) only
  /// this many control periods count as the plant's silence.
  static constexpr std::int64_t kStallPeriods = 5;
  /// A one-way age above this (or negative) compares two different clocks.
  static constexpr std::int64_t kOneWayMaxNs = 10'000'000'000;
  /// A link whose fastest trip (arrival - stamp) is in [0, this] is on this loop's clock.
  static constexpr std::int64_t kSameClockMaxNs = 250'000'000;
  /// A sender's stamp read on this clock: the same clock (0 <= age <= kOneWayMaxNs)?
  static constexpr bool one_way_plausible(std::int64_t age_ns) {
    return age_ns >= 0 && age_ns <= kOneWayMaxNs;
  }

  /// `transport`, `clock` and `sink` must outlive the loop.
  RealtimeLoop(const core::Scenario& sc, int robot, Transport& transport, Clock& clock,
               DiagnosticsSink& sink, const RealtimeOptions& opt);

  RunEnd run(const std::atomic<bool>& stop);

  /// The model's t = 0 (the sample-level network's clock) is now. Before it, the model's
  /// time is 0: a state taken while waiting for the first pose is decided at t = 0 (the
  /// model never lets time run backwards, so a sample decided at the host clock's value
  /// would hold every later one of its link behind it).
  void start() {
    start_ns_ = clock_.now_ns();
    started_ = true;
  }
  /// One period p without waiting: takes everything waiting, releases the network's
  /// copies, steps on the newest pose (none yet: counted in periods_without_pose).
  /// Returns false once the stop signal was seen.
  bool update(std::int64_t p);

  Summary summary() const;
  const NeighbourTracker& tracker() const { return shell_.tracker(); }
  const Follower& follower() const { return shell_.follower(); }
  std::int64_t period_ns() const { return period_ns_; }

 private:
  void on_pose(const PoseSample& p) override;
  void on_state(const StateSample& s) override;
  void on_writer_lost(int robot_id, const char* why, std::uint64_t writer) override {
    shell_.tracker().on_writer_lost(robot_id, why, writer);
  }
  void on_writer_not_alive(int robot_id, std::uint64_t writer) override {
    shell_.tracker().on_writer_not_alive(robot_id, writer, period_);
  }
  void on_stop(std::uint64_t writer) override { shell_.on_stop(writer, period_); }
  void on_dropped(Dropped kind, int robot_id, std::int64_t count) override {
    shell_.on_dropped(kind, robot_id, count);
  }
  bool plant_silent(std::int64_t now_ns);
  std::int64_t silence_since_check(std::int64_t now_ns);
  /// The largest tick the plant's clock can have reached now, extrapolated from the
  /// first pose the loop took (its tick + the plant periods since it arrived + 1 s of
  /// them); any tick before the first pose.
  std::int64_t max_pose_tick() const;

  double net_now_s() const { return started_ ? 1e-9 * static_cast<double>(clock_.now_ns() - start_ns_) : 0.0; }
  void intake(unsigned channels);
  bool wait_fresh_pose(std::int64_t period_end_ns, const std::atomic<bool>& stop);
  void step_period(std::int64_t p);

  const core::Scenario& sc_;
  int i_;
  Transport& tr_;
  Clock& clock_;
  DiagnosticsSink& sink_;
  RealtimeOptions opt_;
  std::int64_t period_ns_, plant_period_ns_;
  LoopShell shell_;
  std::optional<PoseSample> latest_pose_;
  std::int64_t period_ = 0;      // received = this period for states taken now
  std::int64_t start_ns_ = 0;
  bool started_ = false;
  std::int64_t last_used_pose_tick_ = -1;
  std::int64_t last_pose_rx_ns_ = 0;  // when the newest pose arrived (loop clock)
  std::int64_t checked_rx_ns_ = 0;    // last_pose_rx_ns_ at the last silence check
  std::int64_t last_check_ns_ = 0;    // when silence was last checked
  std::int64_t silence_ns_ = 0;       // running time without a new pose
  std::map<int, std::int64_t> fastest_trip_ns_;  // per neighbour: least arrival - stamp
  std::int64_t first_pose_tick_ = -1;  // the plant's clock: the first pose's tick ...
  std::int64_t first_pose_rx_ns_ = 0;  // ... and when it arrived (loop clock)
  Summary stats_;  // the realtime counters
};

}  // namespace cefc::agent
