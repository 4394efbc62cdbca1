// LockstepDriver: robot i's lockstep control loop over a Transport (docs/design.md, "One lockstep step k").
// Step k: take the pose of tick k, wait for s_{i-1}(k) and s_{i+1}(k) (later ticks are
// buffered by the NeighbourTracker: a neighbour may be ahead), take them (through the
// scenario's sample-level network, the simulator's receive path), run the ChainFollower
// step, send CommandSample(k, v_i(k)) and record row k every record_every steps
// (t = k dt). The arithmetic is sim::Simulator's: the rows equal `cefc sim`'s bit for bit.
// States: s_i(k) = (p_i(k), v_i(k-1)) with v_i(-1) = 0 and the law diagnostics of step
// k-1. s_i(0) is sent on pose 0. s_i(k+1), k+1 < the scenario's steps, is sent right
// after the command of step k, its
// pose from the model of the robot's own plant (core::RobotBody from the scenario's
// initial pose, stepped with each command sent: the plant's integration, so it equals the
// plant's pose bit for bit while the plant applies the commands as sent); so a step needs
// one round trip with the plant, not a third hop for the states. Each pose k is checked
// against the model: when it differs (the plant clamped or replaced a command, or runs
// another scenario) the miss is counted (Summary::prediction_misses, kPredictionMiss; the
// neighbours used the model's p_i(k) at step k) and every later state is sent on its
// pose, with the pose measured. A pose 0 that is not the scenario's: no early state at
// all.
//
// advance() never blocks: it takes what arrived and advances at most one step (a caller may
// drive several robots from one thread). run() steps on the transport's receive thread
// when the transport offers a data callback (Transport::set_data_callback; DDS: a
// DATA_AVAILABLE listener, so a step costs no wake-up of the loop's thread): the callback
// polls the channel that has data and steps under the driver's mutex; run()'s thread wakes every 50 ms (or on a
// stop or failure) for the stop flag, the timeouts and plant silence, and removes the
// callback before it returns. Without a callback, run() loops advance() and
// Transport::wait (50 ms slices).
// Stop tick: only from the plant's tick writer (Transport::plant_tick_writer); any
// other is ignored and counted (rejected_stop_ticks, kStopRejected).
// Plant silence: once the first pose arrived, no progress for longer than plant_silence
// (default kDefaultPlantSilence, above the plant's 5 s command timeout so the plant's own
// stop tick comes first) -- waiting for the next pose, or for the neighbours' states of a
// step whose pose came (a plant stopped between two robots' poses) -- or the plant gone
// (Transport::peer_gone): the robot is stopped (a zero command for the step) and run()
// ends with kPlantSilent (Summary::plant_silent, kPlantSilent).
// Errors: the constructor throws std::invalid_argument (bad robot index, scenario);
// run() ends with RunEnd (timeout, plant silent or gone, a send refused); nothing throws
// later.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <vector>

#include "agent/chain_follower.hpp"
#include "agent/diagnostics.hpp"
#include "agent/loop_shell.hpp"
#include "agent/neighbour_tracker.hpp"
#include "agent/transport.hpp"
#include "core/plant_step.hpp"

namespace cefc::agent {

/// How a loop's run() ended.
enum class RunEnd : std::uint8_t {
  kDone,        ///< stop signal (plant's stop tick) or stop flag
  kTimeout,     ///< lockstep: no pose or neighbour state within the step timeout
  kPeerGone,    ///< the plant disappeared while waiting
  kSendFailed,  ///< the transport refused a state or command
  kPlantSilent, ///< no pose for the plant-silence bound: robot stopped (zero command)
};

/// The process exit code of a run's end (the daemon's contract, agent.hpp; agent.cpp
/// checks these against runtime/options.hpp): kDone 0, kTimeout 4, kPeerGone,
/// kPlantSilent and kSendFailed 1.
constexpr int exit_code(RunEnd end) {
  switch (end) {
    case RunEnd::kDone: return 0;
    case RunEnd::kTimeout: return 4;
    case RunEnd::kPeerGone:
    case RunEnd::kPlantSilent:
    case RunEnd::kSendFailed: return 1;
  }
  return 1;
}

class LockstepDriver final : private Inbox {
 public:
  static constexpr std::chrono::milliseconds kDefaultPlantSilence{8000};
  enum class Progress : std::uint8_t { kStepped, kWaiting, kStopped, kFailed };

  /// `transport` and `sink` must outlive the driver.
  LockstepDriver(const core::Scenario& sc, int robot, Transport& transport, DiagnosticsSink& sink);

  /// Polls the transport and advances at most one step. kWaiting: the pose or the
  /// neighbours' states of step() are missing; kStopped: stop signal seen (and nothing
  /// to step); kFailed: a send was refused.
  Progress advance();
  /// Runs until the stop signal, `stop`, a timeout (no progress for step_timeout) or the
  /// plant is gone; waits in slices of 50 ms so `stop` is seen.
  RunEnd run(const std::atomic<bool>& stop, std::chrono::milliseconds step_timeout,
             std::chrono::milliseconds plant_silence = kDefaultPlantSilence);

  /// The step being worked on (= steps done).
  std::int64_t step() const { return k_; }
  bool waiting_for_neighbours() const { return have_pose_; }
  Summary summary() const;
  const NeighbourTracker& tracker() const { return shell_.tracker(); }
  const Follower& follower() const { return shell_.follower(); }

 private:
  void on_pose(const PoseSample& p) override;
  void on_state(const StateSample& s) override { shell_.tracker().on_sample(s); }
  void on_writer_lost(int robot_id, const char* why, std::uint64_t writer) override {
    shell_.tracker().on_writer_lost(robot_id, why, writer);
  }
  void on_stop(std::uint64_t writer) override { shell_.on_stop(writer, k_); }
  void on_dropped(Dropped kind, int robot_id, std::int64_t count) override {
    shell_.on_dropped(kind, robot_id, count);
  }
  /// Zero command for the current step (the plant is silent or gone).
  void stop_robot(std::int64_t silent_ms, std::int64_t bound_ms) {
    shell_.stop_robot(k_, clock_.now_ns(), silent_ms, bound_ms);
  }
  /// The transport's data callback (receive thread): polls `channel`, then steps as
  /// far as the samples taken so far allow (each arrival has its own callback).
  void on_data(unsigned channel);
  /// Polls `channels`, then lets the transport's admission follow the tracker's pins.
  void poll(unsigned channels) {
    tr_.poll(*this, channels);
    shell_.sync_pins();
  }
  /// advance() with a poll of `channels` before each attempt (0: no poll).
  Progress advance_with(unsigned channels);
  /// Sends s_i(tick) = (pose, v_i(tick-1), law of tick-1); false (and kSendFailed) when
  /// refused.
  bool send_state(std::int64_t tick, const core::Pose2& pose);
  /// Step k_ once its pose and the neighbours' states are there: the command, s_i(k+1)
  /// from the model, the row.
  Progress step_and_send();

  const core::Scenario& sc_;
  int i_;
  Transport& tr_;
  MonotonicClock clock_;  // stamps only (the arithmetic does not depend on time)
  DiagnosticsSink& sink_;
  LoopShell shell_;
  std::vector<PoseSample> poses_;  // by tick, ascending
  PoseSample pose_;                // the pose of step k_ once have_pose_
  bool have_pose_ = false;
  std::int64_t k_ = 0;
  core::RobotBody body_;            // the model of the robot's plant, at step k_
  bool predicting_ = true;         // the model held so far: states go out one step early
  bool state_sent_ = false;        // s_i(k_) is out (sent at the end of step k_-1)
  std::int64_t predicted_states_ = 0;
  std::int64_t prediction_misses_ = 0;
  // run() with a data callback: mu_ guards every member above between run()'s thread and
  // the callback; cv_ wakes run() on a stop or a failure.
  std::mutex mu_;
  std::condition_variable cv_;
  bool driven_ = false;  // the callback may step
  bool failed_ = false;  // a send failed in the callback
};

}  // namespace cefc::agent
