#include "plant/command_guard.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace cefc::plant {

const char* to_string(CommandVerdict v) {
  switch (v) {
    case CommandVerdict::kAccepted: return "accepted";
    case CommandVerdict::kClamped: return "clamped";
    case CommandVerdict::kNonFinite: return "nonfinite";
    case CommandVerdict::kImplausible: return "implausible";
    case CommandVerdict::kTickRejected: return "tick_rejected";
    case CommandVerdict::kOutOfOrder: return "out_of_order";
  }
  return "?";
}

CommandGuard::CommandGuard(const CommandGuardConfig& config, int robots, std::int64_t start_ns)
    : cfg_(config), robot_(static_cast<std::size_t>(std::max(robots, 0))) {
  if (!(cfg_.limits.v_max > 0.0)) {
    throw std::invalid_argument("limits.v_max = " + std::to_string(cfg_.limits.v_max) + " (must be > 0)");
  }
  if (!(cfg_.control_hz > 0.0)) {
    throw std::invalid_argument("control_hz = " + std::to_string(cfg_.control_hz) + " (must be > 0)");
  }
  if (cfg_.watchdog_ns <= 0) {
    throw std::invalid_argument("watchdog = " + std::to_string(cfg_.watchdog_ns) + " ns (must be > 0)");
  }
  start(start_ns);
}

void CommandGuard::start(std::int64_t now_ns) {
  for (Robot& r : robot_) r.last_ns = now_ns;
}

bool CommandGuard::implausible(const core::Vec2& v) const {
  const double lim = std::isfinite(cfg_.limits.v_max) ? kImplausibleFactor * cfg_.limits.v_max
                                                      : kNoLimitCeiling;
  if (cfg_.limits.saturation == core::SaturationKind::kNorm) return v.norm() > lim;
  return std::abs(v.x()) > lim || std::abs(v.y()) > lim;
}

bool CommandGuard::beyond_limits(const core::Vec2& v) const {
  const double vm = cfg_.limits.v_max;
  if (!std::isfinite(vm)) return false;
  if (cfg_.limits.saturation == core::SaturationKind::kNorm) {
    return v.squaredNorm() > vm * vm * (1.0 + 1e-12);
  }
  return std::abs(v.x()) > vm || std::abs(v.y()) > vm;
}

void CommandGuard::count_rate(Robot& r, std::int64_t expected, std::int64_t now_ns) {
  const std::int64_t at = cfg_.realtime ? now_ns : expected;
  const std::int64_t window = cfg_.realtime ? kRateWindowNs : kRateWindowSteps;
  if (r.rate_count == 0 || at - r.rate_start >= window || at < r.rate_start) {
    r.rate_start = at;
    r.rate_count = 0;
    r.rate_counted = false;
  }
  ++r.rate_count;
  const double per_window = cfg_.realtime ? cfg_.control_hz : static_cast<double>(kRateWindowSteps);
  if (!r.rate_counted && static_cast<double>(r.rate_count) > kRateFactor * per_window) {
    r.rate_counted = true;
    ++r.c.rate_windows;
  }
}

CommandVerdict CommandGuard::check(int robot, std::int64_t tick, core::Vec2& v,
                                   std::int64_t expected, std::int64_t now_ns) {
  Robot& r = robot_.at(static_cast<std::size_t>(robot));
  count_rate(r, expected, now_ns);
  if (!std::isfinite(v.x()) || !std::isfinite(v.y())) {
    ++r.c.nonfinite;
    return CommandVerdict::kNonFinite;
  }
  if (implausible(v)) {
    ++r.c.implausible;
    return CommandVerdict::kImplausible;
  }
  const bool in_window = cfg_.realtime ? tick <= expected && tick >= r.last_tick
                                       : tick >= expected && tick <= expected + kLockstepAhead;
  if (!in_window) {
    // realtime: a tick older than the newest accepted is plain reordering
    if (cfg_.realtime && tick < r.last_tick) {
      ++r.c.out_of_order;
      return CommandVerdict::kOutOfOrder;
    }
    ++r.c.tick_rejected;
    return CommandVerdict::kTickRejected;
  }
  if (!cfg_.realtime && tick <= r.last_tick) {
    ++r.c.out_of_order;
    return CommandVerdict::kOutOfOrder;
  }
  r.last_tick = tick;
  r.last_ns = now_ns;
  r.stopped = false;
  if (beyond_limits(v)) {
    v = core::saturate(v, cfg_.limits);
    ++r.c.clamped;
    return CommandVerdict::kClamped;
  }
  ++r.c.accepted;
  return CommandVerdict::kAccepted;
}

void CommandGuard::note_applied(int robot, const core::Vec2& v) {
  Robot& r = robot_.at(static_cast<std::size_t>(robot));
  const double s = cfg_.limits.saturation == core::SaturationKind::kNorm
                       ? v.norm()
                       : std::max(std::abs(v.x()), std::abs(v.y()));
  r.c.max_applied_speed = std::max(r.c.max_applied_speed, s);
}

bool CommandGuard::watchdog(int robot, std::int64_t now_ns) {
  Robot& r = robot_.at(static_cast<std::size_t>(robot));
  const std::int64_t age = now_ns - r.last_ns;
  r.c.max_command_age_s = std::max(r.c.max_command_age_s, 1e-9 * static_cast<double>(age));
  if (age <= cfg_.watchdog_ns) return false;
  if (!r.stopped) {
    r.stopped = true;
    ++r.c.watchdog_stops;
  }
  ++r.c.watchdog_periods;
  return true;
}

}  // namespace cefc::plant
