#include "plant/node.hpp"

namespace cefc::plant::detail {

int Plant::run_lockstep() {
  const std::int64_t steps = sc_.steps();
  const int every = sc_.record_every;
  Vec2 v0_prev = Vec2::Zero();  // v_0(-1) = 0
  for (std::int64_t k = 0; k < steps; ++k) {
    if (runtime::stop_requested()) return kExitOk;
    const double t = core::step_time(k, sc_.dt);
    // (1) poses and s_0(k). No per-step tick: the pose carries k (a reliable tick to
    // every agent each step cost a datagram, an ACKNACK and a wake-up per agent); the
    // tick writer sends only the stop tick (run()).
    const std::int64_t t0 = dds::monotonic_ns();
    prof_.last_stamp = prof_.last_take = 0;
    publish(k, v0_prev, k);
    v_[0] = ref_.velocity(t);
    prof_.publish.add(dds::monotonic_ns() - t0);
    // (3) every served agent's command of tick k
    expected_tick_ = k;
    const auto deadline = Clock::now() + std::chrono::milliseconds(opt_.command_timeout_ms);
    for (;;) {
      drain_commands();
      const auto it = pending_.find(k);
      if (it != pending_.end() && it->second.size() == followers_.size()) break;
      if (runtime::stop_requested()) return kExitOk;
      if (Clock::now() > deadline) {
        ++command_timeouts_;
        std::vector<int> missing;
        for (int r : followers_) {
          if (it == pending_.end() || it->second.count(r) == 0) missing.push_back(r);
        }
        log_->error("command timeout at tick {}: no command from robots [{}] within {} ms", k,
                    join(missing), opt_.command_timeout_ms);
        return kExitCommandTimeout;
      }
      waitset_->wait(std::chrono::milliseconds(50));
      ++prof_.waits;
    }
    if (prof_.last_stamp > 0) {
      prof_.agents.add(prof_.last_stamp - t0);
      prof_.command.add(prof_.last_take - prof_.last_stamp);
    }
    for (const auto& [r, v] : pending_.at(k)) v_[static_cast<std::size_t>(r)] = v;
    pending_.erase(pending_.begin(), pending_.upper_bound(k));
    if (csv_ && every > 0 && k % every == 0) record0(t);
    // (4) integrate, next step
    integrate(sc_.dt);
    v0_prev = v_[0];
    steps_ = k + 1;
    prof_.step.add(dds::monotonic_ns() - t0);
  }
  return kExitOk;
}

int Plant::run_realtime() {
  const double dt = 1.0 / opt_.plant_hz;
  const std::int64_t period_ns = runtime::period_from_hz(opt_.plant_hz).count();
  const auto ratio = std::max<std::int64_t>(1, std::llround(opt_.plant_hz / opt_.control_hz));
  const std::int64_t total = std::llround(sc_.duration * opt_.plant_hz);
  const int every = sc_.record_every;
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
    publish(j, v0_prev, control_tick ? c : -1);
    v_[0] = ref_.velocity(t);
    if (csv_ && control_tick && every > 0 && c % every == 0) record0(t);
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
  return kExitOk;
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
