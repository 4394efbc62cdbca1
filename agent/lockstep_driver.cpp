#include "agent/lockstep_driver.hpp"

#include <algorithm>
#include <cmath>

namespace cefc::agent {

LockstepDriver::LockstepDriver(const core::Scenario& sc, int robot, Transport& transport,
                               DiagnosticsSink& sink)
    : sc_(sc),
      i_(robot),
      tr_(transport),
      sink_(sink),
      tracker_(sc, robot, TimeMode::kLockstep, &sink),
      follower_(FollowerConfig::from_scenario(sc, robot)),
      body_(sc.plant, sc.robots.at(static_cast<std::size_t>(robot))) {
  poses_.reserve(16);
}

namespace {
bool same_pose(const core::Pose2& a, const core::Pose2& b) {
  return a.x == b.x && a.y == b.y && a.theta == b.theta;
}
}  // namespace

bool LockstepDriver::send_state(std::int64_t tick, const core::Pose2& pose) {
  StateSample s;
  s.robot_id = i_;
  s.tick = tick;
  s.stamp_ns = clock_.now_ns();
  s.pose = pose;
  s.v = v_prev_;
  s.set_law(out_);  // step tick-1's diagnostics and meet relay, as v
  if (tr_.send_state(s)) return true;
  sink_.on_event({EventKind::kSendFailed, i_, tick, 0, "state"});
  return false;
}

void LockstepDriver::on_pose(const PoseSample& p) {
  if (p.robot_id != i_) return;
  if (!std::isfinite(p.pose.x) || !std::isfinite(p.pose.y) || !std::isfinite(p.pose.theta)) {
    ++pose_nonfinite_;
    return;
  }
  const auto at = std::lower_bound(poses_.begin(), poses_.end(), p.tick,
                                   [](const PoseSample& a, std::int64_t t) { return a.tick < t; });
  if (at == poses_.end() || at->tick != p.tick) poses_.insert(at, p);
}

void LockstepDriver::on_stop(std::uint64_t writer) {
  const std::uint64_t plant = tr_.plant_tick_writer();
  if (plant != 0 && writer != plant) {
    ++rejected_stops_;
    sink_.on_event({EventKind::kStopRejected, i_, k_});
    return;
  }
  stop_signal_ = true;
}

void LockstepDriver::stop_robot(std::int64_t silent_ms, std::int64_t bound_ms) {
  CommandSample c;
  c.robot_id = i_;
  c.tick = k_;
  c.stamp_ns = clock_.now_ns();
  c.v_world = core::Vec2::Zero();
  tr_.send_command(c);  // best effort: the plant may be gone
  plant_silent_ = true;
  plant_silent_ms_ = bound_ms;
  sink_.on_event({EventKind::kPlantSilent, i_, silent_ms, bound_ms});
}

LockstepDriver::Progress LockstepDriver::advance() { return advance_with(kAll); }

LockstepDriver::Progress LockstepDriver::advance_with(unsigned channels) {
  for (;;) {
    if (channels != 0) tr_.poll(*this, channels);
    if (!have_pose_) {
      // (1) the pose of tick k
      const auto at = std::lower_bound(poses_.begin(), poses_.end(), k_,
                                       [](const PoseSample& a, std::int64_t t) { return a.tick < t; });
      if (at == poses_.end() || at->tick != k_) return stop_signal_ ? Progress::kStopped : Progress::kWaiting;
      pose_ = *at;
      poses_.erase(poses_.begin(), at + 1);
      have_pose_ = true;
      // (2) s_i(k) = (p_i(k), v_i(k-1)) and the law diagnostics of step k-1: sent at the
      // end of step k-1 with the model's p_i(k) while the model holds; else now.
      const bool model_holds = same_pose(pose_.pose, body_.pose());
      if (state_sent_) {
        if (!model_holds) {
          ++prediction_misses_;
          predicting_ = false;
          sink_.on_event({EventKind::kPredictionMiss, i_, k_});
        }
        state_sent_ = false;
      } else {
        if (k_ == 0 && !model_holds) predicting_ = false;  // the plant started elsewhere
        if (!send_state(k_, pose_.pose)) return Progress::kFailed;
      }
      continue;  // the neighbours' states may be waiting already
    }
    // (3) the neighbours' s_j(k)
    if (!tracker_.has_tick(k_)) return stop_signal_ ? Progress::kStopped : Progress::kWaiting;
    tracker_.take_lockstep(k_);
    const FollowerOutput& r = follower_.step(pose_.pose.position(), tracker_, k_);
    // (4) the command
    CommandSample c;
    c.robot_id = i_;
    c.tick = k_;
    c.stamp_ns = clock_.now_ns();
    c.v_world = r.v_world;
    if (!tr_.send_command(c)) {
      sink_.on_event({EventKind::kSendFailed, i_, k_, 0, "command"});
      return Progress::kFailed;
    }
    v_prev_ = r.v_world;
    out_ = r.law;
    have_pose_ = false;
    const std::int64_t k = k_++;
    // (5) s_i(k+1) at once, with the pose the plant will report for it (the model of
    // its own plant), so the neighbours need not wait for it after pose k+1; none after
    // the scenario's last step (should the plant run on, it goes out on the pose).
    if (predicting_ && k_ < sc_.steps()) {
      body_.step(sc_.swerve, v_prev_, sc_.dt);
      if (!send_state(k_, body_.pose())) return Progress::kFailed;
      state_sent_ = true;
      ++predicted_states_;
    }
    // (6) the record, after what the others wait for
    const int every = sc_.record_every;
    if (every > 0 && k % every == 0) {
      sink_.on_row(Row{core::step_time(k, sc_.dt), i_, pose_.pose, r.v_world, r.law});
    }
    return Progress::kStepped;
  }
}

void LockstepDriver::on_data(unsigned channel) {
  const std::lock_guard<std::mutex> lock(mu_);
  if (!driven_) return;
  tr_.poll(*this, channel);
  Progress p;
  do {
    p = advance_with(0);
  } while (p == Progress::kStepped);
  if (p == Progress::kFailed) failed_ = true;
  if (p == Progress::kFailed || p == Progress::kStopped) cv_.notify_one();
}

RunEnd LockstepDriver::run(const std::atomic<bool>& stop, std::chrono::milliseconds step_timeout,
                           std::chrono::milliseconds plant_silence) {
  using Steady = std::chrono::steady_clock;
  std::unique_lock<std::mutex> lock(mu_);
  auto wait_start = Steady::now();
  auto deadline = wait_start + step_timeout;
  for (const auto& [robot, writer] : tr_.neighbour_writers()) tracker_.pin_writer(robot, writer);
  // The callback may start at once: it waits for mu_, held until the first wait below.
  driven_ = true;
  failed_ = false;
  lock.unlock();
  const bool callback = tr_.set_data_callback([this](unsigned ch) { on_data(ch); }, kAll);
  lock.lock();
  driven_ = callback;
  // Removes the callback (without mu_: the transport waits for a callback in progress,
  // which may be waiting for mu_) on every way out.
  struct Unhook {
    LockstepDriver& d;
    std::unique_lock<std::mutex>& lock;
    bool on;
    ~Unhook() {
      if (!on) return;
      d.driven_ = false;
      lock.unlock();
      d.tr_.set_data_callback({}, kAll);
      lock.lock();
    }
  } unhook{*this, lock, callback};
  std::int64_t k_seen = k_;
  bool pose_seen = have_pose_;
  for (;;) {
    const Progress p = advance();
    if (p == Progress::kFailed || failed_) return RunEnd::kSendFailed;
    if (k_ != k_seen || have_pose_ != pose_seen) {  // a new wait starts
      k_seen = k_;
      pose_seen = have_pose_;
      wait_start = Steady::now();
      deadline = wait_start + step_timeout;
    }
    if (p == Progress::kStepped) continue;
    if (p == Progress::kStopped || stop.load(std::memory_order_relaxed)) return RunEnd::kDone;
    const char* what = have_pose_ ? "the neighbours' state" : "the pose";
    const auto now = Steady::now();
    // The plant is silent: it has started (a pose arrived) and nothing moved for the
    // bound: it owes us the pose of step k, or it stopped in the middle of step k (our
    // pose written, a neighbour's not, so its state never comes). A live plant ends a
    // stalled step first (its command timeout, below the bound, then the stop tick).
    if ((have_pose_ || k_ > 0) && now - wait_start > plant_silence) {
      stop_robot(std::chrono::duration_cast<std::chrono::milliseconds>(now - wait_start).count(),
                 plant_silence.count());
      return RunEnd::kPlantSilent;
    }
    if (now > deadline) {
      sink_.on_event({EventKind::kTimeout, i_, k_, 0, what});
      return RunEnd::kTimeout;
    }
    if (tr_.peer_gone()) {
      sink_.on_event({EventKind::kPeerGone, i_, k_, 0, what});
      stop_robot(std::chrono::duration_cast<std::chrono::milliseconds>(now - wait_start).count(), 0);
      return RunEnd::kPeerGone;
    }
    if (callback) {
      cv_.wait_for(lock, std::chrono::milliseconds(50));
    } else {
      lock.unlock();
      tr_.wait(std::chrono::milliseconds(50), kAll);
      lock.lock();
    }
  }
}

Summary LockstepDriver::summary() const {
  Summary s;
  s.robot = i_;
  s.mode = TimeMode::kLockstep;
  s.steps = k_;
  tracker_.report(s);
  s.hold_periods = follower_.hold_steps();
  s.tail_periods = follower_.tail_steps();
  s.law_nonfinite = follower_.law_nonfinite();
  s.pose_nonfinite = pose_nonfinite_;
  s.rejected_stop_ticks = rejected_stops_;
  s.plant_silent = plant_silent_;
  s.plant_silent_ms = plant_silent_ms_;
  s.predicted_states = predicted_states_;
  s.prediction_misses = prediction_misses_;
  return s;
}

}  // namespace cefc::agent
