#include "agent/realtime_loop.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace cefc::agent {
namespace {

std::int64_t period_ns_from_hz(double hz, const char* field) {
  if (!(hz > 0.0) || !std::isfinite(hz)) {
    throw std::invalid_argument(std::string(field) + " = " + std::to_string(hz) + " (must be > 0)");
  }
  return std::llround(1e9 / hz);
}

// The step's configuration with the control period as the prediction's unit.
FollowerConfig realtime_config(const core::Scenario& sc, int robot, double control_hz) {
  FollowerConfig c = FollowerConfig::from_scenario(sc, robot);
  c.period_s = 1e-9 * static_cast<double>(period_ns_from_hz(control_hz, "control_hz"));
  return c;
}

}  // namespace

RealtimeLoop::RealtimeLoop(const core::Scenario& sc, int robot, Transport& transport, Clock& clock,
                           DiagnosticsSink& sink, const RealtimeOptions& opt)
    : sc_(sc),
      i_(robot),
      tr_(transport),
      clock_(clock),
      sink_(sink),
      opt_(opt),
      period_ns_(period_ns_from_hz(opt.control_hz, "control_hz")),
      plant_period_ns_(period_ns_from_hz(opt.plant_hz, "plant_hz")),
      shell_(sc, robot, TimeMode::kRealtime, realtime_config(sc, robot, opt.control_hz), transport,
             sink) {
  stats_.robot = robot;
  stats_.mode = TimeMode::kRealtime;
  if (opt.plant_silence.count() <= 0) {
    throw std::invalid_argument("plant_silence = " + std::to_string(opt.plant_silence.count()) +
                                " ms (must be > 0)");
  }
}

std::int64_t RealtimeLoop::max_pose_tick() const {
  if (first_pose_tick_ < 0) return INT64_MAX;
  const double periods = 1e-9 * static_cast<double>(clock_.now_ns() - first_pose_rx_ns_) * opt_.plant_hz;
  return first_pose_tick_ + static_cast<std::int64_t>(std::min(periods + opt_.plant_hz, 9.0e18));
}

void RealtimeLoop::on_pose(const PoseSample& p) {
  if (!shell_.accept_pose(p, max_pose_tick())) return;
  if (first_pose_tick_ < 0) {
    first_pose_tick_ = p.tick;
    first_pose_rx_ns_ = clock_.now_ns();
  }
  if (!latest_pose_ || p.tick > latest_pose_->tick) {
    latest_pose_ = p;
    last_pose_rx_ns_ = clock_.now_ns();
  }
}

// A neighbour's stamp is its host's CLOCK_MONOTONIC. Per link, the fastest trip seen
// (arrival - stamp, on this clock) tells the clocks apart: in [0, kSameClockMaxNs] the
// link is on this clock and the stamp stays (its age is what meet_delay compensates);
// else the stamp is moved onto this clock by that fastest trip (a clock offset between
// hosts cancels; the link's least latency is then not seen: unsynchronised clocks
// cannot show it) and the state is counted in state_clock_mismatch.
void RealtimeLoop::on_state(const StateSample& s) {
  const std::int64_t trip = clock_.now_ns() - s.stamp_ns;
  auto [it, fresh] = fastest_trip_ns_.try_emplace(s.robot_id, trip);
  if (!fresh) it->second = std::min(it->second, trip);
  const std::int64_t fastest = it->second;
  if (fastest >= 0 && fastest <= kSameClockMaxNs) {
    shell_.tracker().on_sample(s, period_, net_now_s());
    return;
  }
  ++stats_.state_clock_mismatch;
  StateSample mapped = s;
  mapped.stamp_ns = s.stamp_ns + fastest;
  shell_.tracker().on_sample(mapped, period_, net_now_s());
}

// The plant owes a pose every plant period: silent past the bound, the robot is stopped.
// Silence is counted in this process's own running time (silence_since_check): a stall
// of the agent itself (SIGSTOP, a descheduled or migrated VM: its clock jumps between two
// checks) is not a silent plant, and the poses the plant sent meanwhile may still be in
// the receive path: the process's DDS receive threads stalled too and may run after
// this loop on a busy host (seen: SIGSTOP 2 s beside 8 busy loops, "silent for 2028 ms",
// exit 1). When the bound looks exceeded, the transport is polled once more first (the
// poses just taken decide). Meanwhile the plant's watchdog holds the robot stopped.
std::int64_t RealtimeLoop::silence_since_check(std::int64_t now_ns) {
  // Between two checks at most kStallPeriods control periods count: a longer gap is
  // this loop's own stall (a late wake-up of the grid is a short one).
  const std::int64_t gap = std::min(now_ns - last_check_ns_, kStallPeriods * period_ns_);
  if (last_pose_rx_ns_ != checked_rx_ns_) {  // a new pose since the last check
    checked_rx_ns_ = last_pose_rx_ns_;
    silence_ns_ = std::min(now_ns - last_pose_rx_ns_, gap);
  } else {
    silence_ns_ += gap;
  }
  last_check_ns_ = now_ns;
  return silence_ns_;
}

bool RealtimeLoop::plant_silent(std::int64_t now_ns) {
  const std::int64_t bound_ns = std::chrono::nanoseconds(opt_.plant_silence).count();
  if (!latest_pose_) return false;
  if (last_check_ns_ == 0) last_check_ns_ = last_pose_rx_ns_;  // the first check
  if (silence_since_check(now_ns) <= bound_ns) return false;
  tr_.poll(*this, kPoses);
  now_ns = clock_.now_ns();
  const std::int64_t silent_ns = silence_since_check(now_ns);
  if (silent_ns <= bound_ns) return false;
  shell_.stop_robot(latest_pose_->tick, now_ns, silent_ns / 1000000, opt_.plant_silence.count());
  return true;
}

void RealtimeLoop::intake(unsigned channels) {
  tr_.poll(*this, channels);
  if (channels & kStates) {
    shell_.tracker().release(period_, net_now_s());
    shell_.sync_pins();
  }
}

bool RealtimeLoop::wait_fresh_pose(std::int64_t period_end_ns, const std::atomic<bool>& stop) {
  const std::int64_t held_tick = latest_pose_ ? latest_pose_->tick : -1;
  const std::int64_t tick_ns = clock_.now_ns();
  // At most 2 plant periods (a pose one plant period late, a busy host's wake-up of the
  // plant, is still waited for) and never past mid-period: the rest is left for the step
  // and a loaded host's wake-ups.
  const std::int64_t deadline =
      std::min(tick_ns + plant_period_ns_ * 2, period_end_ns - period_ns_ / 2);
  for (;;) {
    if (latest_pose_ && latest_pose_->tick > held_tick) {
      ++stats_.pose_triggered;
      return true;
    }
    if (stop.load(std::memory_order_relaxed) || shell_.stop_signal()) return false;
    const std::int64_t left = deadline - clock_.now_ns();
    if (left <= 0) {
      ++stats_.pose_wait_timeouts;
      return true;
    }
    tr_.wait(std::chrono::nanoseconds(left), kPoses | kControl);
    intake(kPoses | kControl);
  }
}

void RealtimeLoop::step_period(std::int64_t p) {
  const std::int64_t now_ns = clock_.now_ns();
  shell_.tracker().note_ages(now_ns, p, period_ns_);
  if (!latest_pose_) {
    ++stats_.periods_without_pose;
    return;
  }
  const PoseSample& pose = *latest_pose_;
  // This period's state: the pose and the previous step's applied velocity, diagnostics
  // and meet relay.
  const StateSample s = shell_.state(p, now_ns, pose.pose);
  const FollowerOutput& r = shell_.step(pose.pose.position(), p);
  // Age of a new pose when the loop uses it (transport + its wait for the period): the
  // plant's stamp against this clock, one host only (see the header).
  if (pose.tick != last_used_pose_tick_) {
    const std::int64_t age = now_ns - pose.stamp_ns;
    if (one_way_plausible(age)) {
      stats_.pose_age_ns.add(age);
    } else {
      ++stats_.pose_age_clock_mismatch;
    }
  }
  last_used_pose_tick_ = pose.tick;
  // tick = the plant's pose tick it was computed from (latency probe); best effort: a
  // lost command is the plant's to notice.
  tr_.send_command(shell_.command(pose.tick, clock_.now_ns(), r.v_world));
  // The state after the command: its datagrams are not on the pose -> command path the
  // plant waits for; neighbours read it next period.
  tr_.send_state(s);
  const int every = sc_.record_every;
  if (every > 0 && p % every == 0) {
    // Plant time: the pose's plant step time plus the time since it arrived (this
    // clock only: the plant's stamp may be another host's clock).
    const double t = core::step_time(pose.tick, 1.0 / opt_.plant_hz) +
                     1e-9 * static_cast<double>(now_ns - last_pose_rx_ns_);
    sink_.on_row(Row{t, i_, pose.pose, r.v_world, r.law});
  }
  shell_.applied(r);
  stats_.steps = p + 1;
}

bool RealtimeLoop::update(std::int64_t p) {
  period_ = p;
  intake(kAll);
  if (shell_.stop_signal()) return false;
  step_period(p);
  return true;
}

RunEnd RealtimeLoop::run(const std::atomic<bool>& stop) {
  shell_.pin_writers();
  // The control loop starts with the plant: its first pose.
  const std::int64_t first_deadline =
      clock_.now_ns() + std::chrono::nanoseconds(opt_.start_timeout).count();
  for (;;) {
    intake(kAll);
    if (latest_pose_) break;
    if (stop.load(std::memory_order_relaxed) || shell_.stop_signal()) return RunEnd::kDone;
    if (clock_.now_ns() > first_deadline) {
      sink_.on_event({EventKind::kTimeout, i_, 0, 0, "the plant's first pose"});
      return RunEnd::kTimeout;
    }
    if (tr_.peer_gone()) {
      sink_.on_event({EventKind::kPeerGone, i_, 0, 0, "the plant's first pose"});
      return RunEnd::kPeerGone;
    }
    tr_.wait(std::chrono::milliseconds(50), kAll);
  }
  start();
  std::int64_t next = clock_.now_ns();  // the start of period p on the grid
  std::int64_t p = 0;
  while (!stop.load(std::memory_order_relaxed)) {
    period_ = p;
    intake(kAll);
    if (shell_.stop_signal()) break;
    if (!wait_fresh_pose(next + period_ns_, stop)) break;
    if (plant_silent(clock_.now_ns())) return RunEnd::kPlantSilent;
    intake(kStates);
    step_period(p);
    // Next period on the absolute grid; a late wake-up skips whole periods.
    next += period_ns_;
    const std::int64_t late = clock_.now_ns() - next;
    if (late > 0) {
      const std::int64_t skipped = late / period_ns_ + 1;
      stats_.missed_periods += skipped;
      if (stats_.late_events.size() < Summary::kMaxLateEvents) {
        stats_.late_events.push_back(
            {1e-9 * static_cast<double>(clock_.now_ns() - start_ns_), late / 1000, skipped});
      }
      next += skipped * period_ns_;
      p += skipped;
      sink_.on_event({EventKind::kLate, i_, late / 1000, skipped});
    }
    clock_.sleep_until(next);
    ++p;
  }
  return RunEnd::kDone;
}

Summary RealtimeLoop::summary() const {
  Summary s = stats_;
  shell_.report(s);
  return s;
}

}  // namespace cefc::agent
