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
      shell_(sc, robot, TimeMode::kLockstep, FollowerConfig::from_scenario(sc, robot), transport, sink),
      body_(sc.plant, sc.robots.at(static_cast<std::size_t>(robot))) {
  poses_.reserve(16);
}

namespace {
bool same_pose(const core::Pose2& a, const core::Pose2& b) {
  return a.x == b.x && a.y == b.y && a.theta == b.theta;
}
}  // namespace

bool LockstepDriver::send_state(std::int64_t tick, const core::Pose2& pose) {
  if (tr_.send_state(shell_.state(tick, clock_.now_ns(), pose))) return true;
  sink_.on_event({EventKind::kSendFailed, i_, tick, 0, "state"});
  return false;
}

void LockstepDriver::on_pose(const PoseSample& p) {
  // The plant sends pose k + 1 only after this robot's command of step k: a tick further
  // ahead than the step in progress + 1 is no pose the plant sent.
  if (!shell_.accept_pose(p, k_ + 1)) return;
  const auto at = std::lower_bound(poses_.begin(), poses_.end(), p.tick,
                                   [](const PoseSample& a, std::int64_t t) { return a.tick < t; });
  if (at == poses_.end() || at->tick != p.tick) poses_.insert(at, p);
}

LockstepDriver::Progress LockstepDriver::advance() { return advance_with(kAll); }

LockstepDriver::Progress LockstepDriver::advance_with(unsigned channels) {
  const auto waiting = [this] { return shell_.stop_signal() ? Progress::kStopped : Progress::kWaiting; };
  for (;;) {
    if (channels != 0) poll(channels);
    if (!have_pose_) {
      // (1) the pose of tick k
      const auto at = std::lower_bound(poses_.begin(), poses_.end(), k_,
                                       [](const PoseSample& a, std::int64_t t) { return a.tick < t; });
      if (at == poses_.end() || at->tick != k_) return waiting();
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
    if (!shell_.tracker().has_tick(k_)) return waiting();
    shell_.tracker().take_lockstep(k_);
    return step_and_send();
  }
}

LockstepDriver::Progress LockstepDriver::step_and_send() {
  const FollowerOutput& r = shell_.step(pose_.pose.position(), k_);
  // (4) the command
  if (!tr_.send_command(shell_.command(k_, clock_.now_ns(), r.v_world))) {
    sink_.on_event({EventKind::kSendFailed, i_, k_, 0, "command"});
    return Progress::kFailed;
  }
  shell_.applied(r);
  have_pose_ = false;
  const std::int64_t k = k_++;
  // (5) s_i(k+1) at once, with the pose the plant will report for it (the model of
  // its own plant), so the neighbours need not wait for it after pose k+1; none after
  // the scenario's last step (should the plant run on, it goes out on the pose).
  if (predicting_ && k_ < sc_.steps()) {
    body_.step(sc_.swerve, shell_.v_prev(), sc_.dt);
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

void LockstepDriver::on_data(unsigned channel) {
  const std::lock_guard<std::mutex> lock(mu_);
  if (!driven_) return;
  poll(channel);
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
  shell_.pin_writers();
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
  s.mode = TimeMode::kLockstep;
  s.steps = k_;
  shell_.report(s);
  s.predicted_states = predicted_states_;
  s.prediction_misses = prediction_misses_;
  return s;
}

}  // namespace cefc::agent
