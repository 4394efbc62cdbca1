// plant/command_guard.hpp: what the plant applies from hostile or broken commands.
// Limits: v_max = 1 m/s per axis unless stated; hand-checked numbers.
#include "plant/command_guard.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace cefc::plant {
namespace {

using core::Vec2;

CommandGuard lockstep_guard(core::SaturationKind kind = core::SaturationKind::kPerAxis) {
  CommandGuardConfig c;
  c.limits.v_max = 1.0;
  c.limits.saturation = kind;
  return CommandGuard(c, 3);
}

TEST(CommandGuard, RealCommandsPassBitForBit) {
  CommandGuard g = lockstep_guard();
  Vec2 v(0.3, -1.0);  // on the per-axis limit: not clamped
  EXPECT_EQ(g.check(1, 0, v, 0, 0), CommandVerdict::kAccepted);
  EXPECT_EQ(v, Vec2(0.3, -1.0));
  // Norm saturation: an agent's saturated command (|v| = 1 up to rounding) is never rescaled.
  CommandGuard n = lockstep_guard(core::SaturationKind::kNorm);
  Vec2 s = core::saturate(Vec2(3.0, 4.0), n.config().limits);  // (0.6, 0.8)
  const Vec2 before = s;
  EXPECT_EQ(n.check(1, 0, s, 0, 0), CommandVerdict::kAccepted);
  EXPECT_EQ(s, before);
}

TEST(CommandGuard, FiftyMetresPerSecondIsDroppedAndTwoIsClamped) {
  CommandGuard g = lockstep_guard();
  Vec2 forged(50.0, 0.0);  // > 10 v_max: implausible
  EXPECT_EQ(g.check(1, 0, forged, 0, 0), CommandVerdict::kImplausible);
  Vec2 huge(1e307, 1e307);
  EXPECT_EQ(g.check(1, 0, huge, 0, 0), CommandVerdict::kImplausible);
  Vec2 fast(2.0, -0.5);  // beyond v_max, plausible: clamped per axis to (1, -0.5)
  EXPECT_EQ(g.check(1, 0, fast, 0, 0), CommandVerdict::kClamped);
  EXPECT_EQ(fast, Vec2(1.0, -0.5));
  Vec2 nan(std::nan(""), 0.0);
  EXPECT_EQ(g.check(2, 0, nan, 0, 0), CommandVerdict::kNonFinite);
  EXPECT_EQ(g.counters(1).implausible, 2);
  EXPECT_EQ(g.counters(1).clamped, 1);
  EXPECT_EQ(g.counters(2).nonfinite, 1);
}

TEST(CommandGuard, NormSaturationClampsToTheCircle) {
  CommandGuard g = lockstep_guard(core::SaturationKind::kNorm);
  Vec2 v(3.0, 4.0);  // |v| = 5 <= 10: clamped to (0.6, 0.8)
  EXPECT_EQ(g.check(1, 0, v, 0, 0), CommandVerdict::kClamped);
  EXPECT_NEAR(v.x(), 0.6, 1e-15);
  EXPECT_NEAR(v.y(), 0.8, 1e-15);
  Vec2 w(8.0, 8.0);  // |w| = 11.3 > 10: implausible
  EXPECT_EQ(g.check(1, 0, w, 0, 0), CommandVerdict::kImplausible);
}

TEST(CommandGuard, AForgedTickFarAheadCannotLockOutTheRealController) {
  CommandGuard g = lockstep_guard();
  Vec2 forged(0.5, 0.0);
  EXPECT_EQ(g.check(1, 4000000000000000000LL, forged, 0, 0), CommandVerdict::kTickRejected);
  // The real command of step 0, then of step 1, are still accepted.
  Vec2 v0(0.1, 0.0), v1(0.2, 0.0);
  EXPECT_EQ(g.check(1, 0, v0, 0, 0), CommandVerdict::kAccepted);
  EXPECT_EQ(g.check(1, 1, v1, 1, 0), CommandVerdict::kAccepted);
  // Old tick (a duplicate of step 1 while waiting for 2): below the window.
  Vec2 dup(0.2, 0.0);
  EXPECT_EQ(g.check(1, 1, dup, 2, 0), CommandVerdict::kTickRejected);
  // One step ahead is a real agent's possibility: accepted; then its repeat is out of order.
  Vec2 ahead(0.3, 0.0);
  EXPECT_EQ(g.check(1, 3, ahead, 2, 0), CommandVerdict::kAccepted);
  Vec2 again(0.3, 0.0);
  EXPECT_EQ(g.check(1, 3, again, 3, 0), CommandVerdict::kOutOfOrder);
  EXPECT_EQ(g.counters(1).tick_rejected, 2);
  EXPECT_EQ(g.last_tick(1), 3);
}

TEST(CommandGuard, RealtimeTicksMustNotBeAheadOfThePlant) {
  CommandGuardConfig c;
  c.realtime = true;
  CommandGuard g(c, 2);
  Vec2 v(0.1, 0.0);
  EXPECT_EQ(g.check(1, 10, v, 12, 0), CommandVerdict::kAccepted);
  EXPECT_EQ(g.check(1, 10, v, 12, 0), CommandVerdict::kAccepted);  // same pose, newer command
  EXPECT_EQ(g.check(1, 13, v, 12, 0), CommandVerdict::kTickRejected);  // from the future
  EXPECT_EQ(g.check(1, 9, v, 12, 0), CommandVerdict::kOutOfOrder);
  EXPECT_EQ(g.check(1, 12, v, 12, 0), CommandVerdict::kAccepted);
}

TEST(CommandGuard, WatchdogStopsAStaleRobotAndReleasesItOnAFreshCommand) {
  // Bound 60 ms (3 periods of 20 ms); periods of 5 ms (200 Hz plant).
  CommandGuardConfig c;
  c.realtime = true;
  c.watchdog_ns = 60000000;
  CommandGuard g(c, 2, 0);
  Vec2 v(0.5, 0.0);
  ASSERT_EQ(g.check(1, 0, v, 0, 10000000), CommandVerdict::kAccepted);  // at 10 ms
  EXPECT_FALSE(g.watchdog(1, 70000000));  // age 60 ms: not beyond the bound
  EXPECT_TRUE(g.watchdog(1, 75000000));   // 65 ms: stopped
  EXPECT_TRUE(g.watchdog(1, 80000000));
  EXPECT_EQ(g.counters(1).watchdog_stops, 1);
  EXPECT_EQ(g.counters(1).watchdog_periods, 2);
  ASSERT_EQ(g.check(1, 16, v, 16, 85000000), CommandVerdict::kAccepted);
  EXPECT_FALSE(g.watchdog(1, 90000000));  // released
  EXPECT_TRUE(g.watchdog(1, 150000000));  // stale again: a second stop
  EXPECT_EQ(g.counters(1).watchdog_stops, 2);
  EXPECT_NEAR(g.counters(1).max_command_age_s, 0.070, 1e-12);  // 10 ms -> 80 ms
  // A robot that never sent a command is stopped once the bound has passed since start.
  EXPECT_TRUE(g.watchdog(0, 61000000));
}

// An honest agent sends one command per control period: 4 x that in a window is the
// limit (realtime 50 Hz: 200 per second; lockstep: 400 per 100 steps); the window beyond
// it is counted once, whatever each command's own verdict.
TEST(CommandGuard, ACommandRateAboveFourTimesTheControlRateIsCountedOncePerWindow) {
  CommandGuardConfig c;
  c.realtime = true;
  c.control_hz = 50.0;
  CommandGuard g(c, 3, 0);
  Vec2 v(0.1, 0.0);
  // Robot 1: 200 commands in the first second (5 ms apart): at the limit, not counted.
  for (int j = 0; j < 200; ++j) g.check(1, 0, v, 0, 5000000LL * j);
  EXPECT_EQ(g.counters(1).rate_windows, 0);
  // Robot 2: 1000 in one second (the 1 kHz): one window counted.
  for (int j = 0; j < 1000; ++j) g.check(2, 0, v, 0, 1000000LL * j);
  EXPECT_EQ(g.counters(2).rate_windows, 1);
  // Its next second at 50 Hz: a fresh window, nothing more.
  for (int j = 0; j < 50; ++j) g.check(2, 0, v, 0, 1000000000LL + 20000000LL * j);
  EXPECT_EQ(g.counters(2).rate_windows, 1);
  EXPECT_EQ(g.counters(1).rate_windows, 0);

  CommandGuard l = lockstep_guard();
  for (std::int64_t k = 0; k < 100; ++k) {
    Vec2 u(0.1, 0.0);
    l.check(1, k, u, k, 0);  // one per step
    for (int extra = 0; extra < 4; ++extra) {
      Vec2 w(0.1, 0.0);
      l.check(1, k, w, k, 0);  // repeats: out of order, but they count towards the rate
    }
  }
  EXPECT_EQ(l.counters(1).rate_windows, 1);  // 500 in 100 steps > 400
  EXPECT_EQ(l.counters(1).accepted, 100);
}

TEST(CommandGuard, RejectsABadConfig) {
  CommandGuardConfig c;
  c.watchdog_ns = 0;
  EXPECT_THROW(CommandGuard(c, 1), std::invalid_argument);
  c.watchdog_ns = 1;
  c.control_hz = 0.0;
  EXPECT_THROW(CommandGuard(c, 1), std::invalid_argument);
  c.control_hz = 50.0;
  c.limits.v_max = 0.0;
  EXPECT_THROW(CommandGuard(c, 1), std::invalid_argument);
  c.limits.v_max = std::numeric_limits<double>::infinity();
  CommandGuard g(c, 2);
  Vec2 v(500.0, 0.0);  // no limit: below the 1000 m/s ceiling, applied
  EXPECT_EQ(g.check(1, 0, v, 0, 0), CommandVerdict::kAccepted);
  Vec2 w(2000.0, 0.0);
  EXPECT_EQ(g.check(1, 1, w, 1, 0), CommandVerdict::kImplausible);
}

}  // namespace
}  // namespace cefc::plant
