#include "plant/node.hpp"

namespace cefc::plant::detail {

// Step k starts: the poses of step k, then robot 0's states ahead (publish_state0_ahead;
// the agents send theirs one step early too, agent/lockstep_driver.hpp), so a step is
// one round trip: poses out, commands in. No per-step tick: the pose carries k (a
// reliable tick to every agent each step cost a datagram, an ACKNACK and a wake-up per
// agent); the tick writer sends only the stop tick (run()).
void Plant::begin_step() {
  ls_.t0 = dds::monotonic_ns();
  prof_.last_stamp = prof_.last_take = 0;
  expected_tick_ = ls_.k;
  publish(ls_.k);
  v_[0] = ref_.velocity(core::step_time(ls_.k, sc_.dt));
  publish_state0_ahead();
  prof_.publish.add(dds::monotonic_ns() - ls_.t0);
  ls_.deadline = Clock::now() + std::chrono::milliseconds(opt_.command_timeout_ms);
}

void Plant::publish_state0_ahead() {
  const std::int64_t k = ls_.k;
  if (k == 0) publish_state0(0, pose_of(0), Vec2::Zero());
  if (k % kState0Ahead != 0) return;
  core::RobotBody body = bodies_[0];  // robot 0, ahead of integrate()
  const std::int64_t last = std::min(k + kState0Ahead, ls_.steps - 1);
  for (std::int64_t j = k; j < last; ++j) {
    const Vec2 v = ref_.velocity(core::step_time(j, sc_.dt));  // v_[0] of step j
    body.step(sc_.swerve, v, sc_.dt);
    publish_state0(j + 1, body.pose(), v, /*flush=*/j + 1 == last);
  }
}

// Takes the commands; while every served agent's command of step k is in: apply them,
// record, integrate, and begin step k + 1 (or end the run after the last step, or on a
// stop request).
void Plant::advance_lockstep() {
  drain_commands();
  const int every = sc_.record_every;
  while (!ls_.done) {
    const auto it = pending_.find(ls_.k);
    if (it == pending_.end() || it->second.size() != followers_.size()) return;
    if (prof_.last_stamp > 0) {
      prof_.agents.add(prof_.last_stamp - ls_.t0);
      prof_.command.add(prof_.last_take - prof_.last_stamp);
    }
    for (const auto& [r, v] : it->second) v_[static_cast<std::size_t>(r)] = v;
    pending_.erase(pending_.begin(), pending_.upper_bound(ls_.k));
    // Robot 0's row of step k, written once step k + 1 is out (off the step's path).
    const bool record = csv_ && every > 0 && ls_.k % every == 0;
    const double t = core::step_time(ls_.k, sc_.dt);
    const core::Pose2 pose0 = pose_of(0);
    const Vec2 v0 = v_[0];
    integrate(sc_.dt);
    steps_ = ls_.k + 1;
    prof_.step.add(dds::monotonic_ns() - ls_.t0);
    const bool last = ++ls_.k >= ls_.steps;
    const bool stop = !last && runtime::stop_requested();  // SIGTERM/SIGINT: no new step
    if (!last && !stop) begin_step();
    if (record) record0(t, pose0, v0);
    if (last) {
      ls_.done = true;
      return;
    }
    if (stop) {  // run_lockstep returns
      step_cv_.notify_one();
      return;
    }
    drain_commands();  // commands may be waiting already (an embedding's instant agents)
  }
}

// The steps run on Cyclone's receive thread (a DATA_AVAILABLE listener on the command
// reader calls advance_lockstep under step_mu_), so a step costs no wake-up of this
// thread; this thread wakes every 50 ms for the stop flag and the command timeout.
int Plant::run_lockstep() {
  std::unique_lock<std::mutex> lock(step_mu_);
  ls_ = LockstepState{};
  ls_.steps = sc_.steps();
  if (ls_.steps <= 0) return runtime::kExitOk;
  ls_.driven = true;
  lock.unlock();
  auto listener = std::make_unique<dds::DataListener>(cmd_reader_, [this] {
    const std::lock_guard<std::mutex> l(step_mu_);
    if (!ls_.driven || ls_.done) return;
    advance_lockstep();
    if (ls_.done) step_cv_.notify_one();
  });
  lock.lock();
  begin_step();
  int rc = runtime::kExitOk;
  for (;;) {
    advance_lockstep();  // what arrived before the listener, or a missed callback
    if (ls_.done || runtime::stop_requested()) break;
    if (Clock::now() > ls_.deadline) {
      ++command_timeouts_;
      std::vector<int> missing;
      const auto it = pending_.find(ls_.k);
      for (int r : followers_) {
        if (it == pending_.end() || it->second.count(r) == 0) missing.push_back(r);
      }
      log_->error("command timeout at tick {}: no command from robots [{}] within {} ms", ls_.k,
                  join(missing), opt_.command_timeout_ms);
      rc = runtime::kExitCommandTimeout;
      break;
    }
    check_announcements(false);  // a second agent or plant mid-run: counted
    ++prof_.waits;
    step_cv_.wait_for(lock, std::chrono::milliseconds(50));
  }
  // Without step_mu_: the listener's destructor waits for a callback in progress.
  ls_.driven = false;
  lock.unlock();
  listener.reset();
  return rc;
}

int Plant::run_realtime() {
  const double dt = 1.0 / opt_.plant_hz;
  const std::int64_t period_ns = runtime::period_from_hz(opt_.plant_hz).count();
  const auto ratio = std::max<std::int64_t>(1, std::llround(opt_.plant_hz / opt_.control_hz));
  const std::int64_t total = std::llround(sc_.duration * opt_.plant_hz);
  const int every = sc_.record_every;
  // Announcements mid-run (a second agent or plant) are only counted and logged, the pins
  // drop their commands meanwhile: checked 10 times a second, not every control period.
  const auto announce_every = std::max<std::int64_t>(1, std::llround(opt_.control_hz / 10.0));
  Vec2 v0_prev = Vec2::Zero();
  timespec next{};
  clock_gettime(CLOCK_MONOTONIC, &next);
  guard_.start(runtime::to_ns(next));
  for (std::int64_t j = 0; j < total; ++j) {
    if (runtime::stop_requested()) break;
    const double t = core::step_time(j, dt);
    drain_commands();
    const bool control_tick = j % ratio == 0;
    const std::int64_t c = j / ratio;
    // No periodic tick in realtime (the poses carry the plant step; a reliable tick to
    // every agent each period cost a datagram and an ACKNACK per agent): only the stop tick.
    publish(j);
    if (control_tick) publish_state0(c, pose_of(0), v0_prev);
    if (control_tick && c % announce_every == 0) check_announcements(false);
    v_[0] = ref_.velocity(t);
    if (csv_ && control_tick && every > 0 && c % every == 0) record0(t, pose_of(0), v_[0]);
    apply_watchdog();
    integrate(dt);
    if (control_tick) v0_prev = v_[0];
    steps_ = j + 1;
    runtime::add_ns(next, period_ns);
    if (runtime::late_ns(next) > period_ns) ++late_periods_;
    // Sleep until the next period, taking commands as they arrive (their receive time
    // is the end of the latency measured in note_latency).
    for (;;) {
      const std::int64_t left = -runtime::late_ns(next);
      if (left <= 0 || runtime::stop_requested()) break;
      waitset_->wait(std::chrono::nanoseconds(left));
      drain_commands();
    }
  }
  return runtime::kExitOk;
}

// Realtime: a robot whose newest command is older than the bound is brought to zero
// velocity until a fresh command arrives (command_guard.hpp).
void Plant::apply_watchdog() {
  const std::int64_t now = dds::monotonic_ns();
  for (int r : followers_) {
    const auto i = static_cast<std::size_t>(r);
    const std::int64_t stops = guard_.counters(r).watchdog_stops;
    if (!guard_.watchdog(r, now)) continue;
    v_[i] = Vec2::Zero();
    if (guard_.counters(r).watchdog_stops != stops) {
      log_->warn("robot {}: no fresh command for {:.0f} ms: stopped (watchdog)", r,
                 1e-6 * static_cast<double>(guard_.config().watchdog_ns));
    }
  }
}

}  // namespace cefc::plant::detail
