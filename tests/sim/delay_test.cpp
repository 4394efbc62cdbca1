// Closed-loop tests of the meet_delay law under delay (docs/stability.md, "Long chains
// under delay") on the paper's spacing (robot i starts at (-4 i, 2), L = 1, psi = pi/2)
// and reference profile, per-axis saturation 1 m/s, k = 1, dt = 0.01 s, threshold
// 0.05 m, run length 6 n + 150 s, every directed link impaired alike:
//   - n = 20 and 50 under 20 ms, 50 +- 10 ms and 20 ms + 30 % loss: converged (the
//     leader included) and at most half the baseline's formation time on that network;
//   - without a network within 5 % of the meet law's formation time;
//   - the stability condition: with the schedule off (fixed beta = 1) the predicted
//     boundary at 200 ms lies between n = 19 and 20 (studies/delay_model.py); n = 12
//     converges, n = 30 does not, and the scheduled law converges at n = 30;
//   - the meet law's own failure the law removes (n = 50, 20 ms: the leader runs away).
//   - the gain: on one geometry and profile beyond these, k = 2 forms at half the
//     baseline's time where the default k = 1 does not;
//   - a random chain whose chain-free bound is above half the baseline's time: no law
//     can form in half of it, and meet_delay forms near the bound.
// The other geometries and the second reference profile are in studies/delay.yaml
// (k = 2: its meet_delay_k2 case).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "core/bounds.hpp"
#include "core/presets.hpp"
#include "sim/netem_network.hpp"
#include "sim/simulator.hpp"

namespace cefc::sim {
namespace {

core::Scenario chain(int n, core::LawKind kind, const std::string& net = "") {
  return core::long_chain_scenario(n, kind, net);
}

RunResult run(const core::Scenario& s) { return simulate_over_network(s); }

// chain() with generate_chain's geometry, its own reference profile (the last segment
// open-ended: `until` ignored) and gain k.
core::Scenario chain_with(int n, core::LawKind kind, const std::string& net, double k, core::Pose2 leader,
                          core::Vec2 step, core::Link link, std::vector<core::ReferenceSegment> reference) {
  core::Scenario s = chain(n, kind, net);
  core::generate_chain(s, n, leader, step, link);
  reference.back().until = std::numeric_limits<double>::infinity();
  s.reference = std::move(reference);
  s.law.k = k;
  return s;
}

// Measured (cefc sim, the same conditions): meet_delay / baseline formation times [s]
//   n = 20: 20 ms 41.67 / 107.33, 50 +- 10 ms 42.11 / 107.34, 20 ms + 30 % 41.72 / 107.33;
//   n = 50: 20 ms 102.31 / 278.50, 50 +- 10 ms 103.67 / 278.15, 20 ms + 30 % 102.47 / 278.51;
// every meet_delay run ends with |e_1| < 1e-11 m.
void expect_converges_at_half_the_baseline(int n) {
  for (const char* net : {"delay 20ms", "delay 50ms 10ms", "delay 20ms loss 30%"}) {
    const RunResult md = run(chain(n, core::LawKind::kMeetDelay, net));
    ASSERT_TRUE(md.metrics.converged) << "n = " << n << ", " << net;
    EXPECT_LT(md.metrics.final_error[1], 1e-6) << "n = " << n << ", " << net;  // the leader too
    const RunResult base = run(chain(n, core::LawKind::kBaseline, net));
    ASSERT_TRUE(base.metrics.converged) << "n = " << n << ", " << net;
    EXPECT_LE(*md.metrics.formation_time_s, 0.5 * *base.metrics.formation_time_s) << "n = " << n << ", " << net;
  }
}

TEST(MeetDelayClosedLoop, TwentyRobotsConvergeUnderDelayJitterAndLossAtHalfTheBaseline) {
  expect_converges_at_half_the_baseline(20);
}

TEST(MeetDelayClosedLoop, FiftyRobotsConvergeUnderDelayJitterAndLossAtHalfTheBaseline) {
  expect_converges_at_half_the_baseline(50);
}

TEST(MeetDelayClosedLoop, WithoutANetworkWithinFivePercentOfTheMeetLaw) {
  // Measured: meet 21.34 / 41.30 / 101.24 s, meet_delay 21.40 / 41.46 / 101.65 s (beta
  // 1/2 instead of 1: the leader's error decays at k/2).
  for (int n : {10, 20, 50}) {
    const RunResult md = run(chain(n, core::LawKind::kMeetDelay));
    const RunResult meet = run(chain(n, core::LawKind::kMeet));
    ASSERT_TRUE(md.metrics.converged) << "n = " << n;
    ASSERT_TRUE(meet.metrics.converged) << "n = " << n;
    EXPECT_NEAR(*md.metrics.formation_time_s, *meet.metrics.formation_time_s, 0.05 * *meet.metrics.formation_time_s)
        << "n = " << n;
  }
}

// The gain (docs/stability.md, "The gain"): a geometry and profile beyond the tests above
// (studies/delay.yaml "right", "zigzag": 1 m links at -90 deg, robot 1 at (0, -3),
// robots 4 m below one another; (0.2, -0.2), (-0.1, 0.25) from 30 s, (0.25, 0.1) from
// 70 s), n = 20, 50 +- 10 ms. The chain-free bound leaves room (T_free 0.45 of the
// baseline's time); the default k = 1 misses half the baseline (measured 32.59 s against
// 63.72 s: 0.511), k = 2 makes it (30.65 s: 0.481), the leader converging in both.
TEST(MeetDelayClosedLoop, GainTwoFormsAtHalfTheBaselineWhereGainOneDoesNot) {
  const auto right_zigzag = [](core::LawKind kind, double k) {
    return chain_with(20, kind, "delay 50ms 10ms", k, {0.0, -3.0, 0.0}, {0.0, -4.0}, {1.0, -M_PI / 2},
                      {{30.0, {0.2, -0.2}}, {70.0, {-0.1, 0.25}}, {0.0, {0.25, 0.1}}});
  };
  const RunResult base = run(right_zigzag(core::LawKind::kBaseline, 1.0));
  ASSERT_TRUE(base.metrics.converged);
  const double b = *base.metrics.formation_time_s;
  EXPECT_LT(core::formation_bounds(right_zigzag(core::LawKind::kBaseline, 1.0)).chain_free_s, 0.47 * b);
  const RunResult k1 = run(right_zigzag(core::LawKind::kMeetDelay, 1.0));
  const RunResult k2 = run(right_zigzag(core::LawKind::kMeetDelay, 2.0));
  for (const RunResult* r : {&k1, &k2}) {
    ASSERT_TRUE(r->metrics.converged);
    EXPECT_LT(r->metrics.final_error[1], 1e-6);  // the leader too
  }
  EXPECT_GT(*k1.metrics.formation_time_s, 0.5 * b);
  EXPECT_LE(*k2.metrics.formation_time_s, 0.5 * b);
}

// Where the bound forbids it (docs/stability.md, "Random geometries"): chain r05 of
// studies/delay_random.yaml (1.01 m links at -0.4181 rad, robot 1 at (-6.88, -9.28),
// steps (3.45, 1.62), its own reference profile), n = 20, 50 +- 10 ms. The chain-free
// bound is 0.63 of the baseline's formation time, so no law can form in half of it;
// meet_delay converges within 1.1 T_free (measured: T_free 24.01 s, baseline 38.18 s,
// k = 1 28.05 s, k = 2 26.14 s).
TEST(MeetDelayClosedLoop, WhereTheBoundForbidsHalfTheBaselineTheLawFormsNearTheBound) {
  const auto r05 = [](core::LawKind kind, double k) {
    return chain_with(20, kind, "delay 50ms 10ms", k, {-6.88, -9.28, 0.0}, {3.45, 1.62}, {1.01, -0.4181},
                      {{36.2, {0.141, -0.156}}, {73.3, {0.102, -0.138}}, {0.0, {-0.234, 0.084}}});
  };
  const RunResult base = run(r05(core::LawKind::kBaseline, 1.0));
  ASSERT_TRUE(base.metrics.converged);
  const double free = core::formation_bounds(r05(core::LawKind::kBaseline, 1.0)).chain_free_s;
  EXPECT_GT(free, 0.5 * *base.metrics.formation_time_s);  // no law: half is below the bound
  for (const double k : {1.0, 2.0}) {
    const RunResult md = run(r05(core::LawKind::kMeetDelay, k));
    ASSERT_TRUE(md.metrics.converged) << "k = " << k;
    EXPECT_GE(*md.metrics.formation_time_s, free) << "k = " << k;  // the bound holds
    EXPECT_LE(*md.metrics.formation_time_s, (k == 1.0 ? 1.2 : 1.1) * free) << "k = " << k;
  }
}

TEST(MeetDelayClosedLoop, FixedBetaStableBelowThePredictedBoundaryUnstableAbove) {
  // docs/stability.md: with beta fixed at 1 the leader-tail pair loses stability at a
  // relay age k (n - 1)(d + dt) = 3.70; at d = 200 ms between n = 19 (stable) and 20.
  // Rightmost roots: n = 12 -0.088 /s, n = 30 +0.029 /s; the schedule's at n = 30 -0.146 /s.
  auto s = chain(12, core::LawKind::kMeetDelay, "delay 200ms");
  s.law.schedule = false;
  s.law.beta = 1.0;
  RunResult r = run(s);
  EXPECT_TRUE(r.metrics.converged);  // measured: formed at 78.06 s, |e_1| 1.9e-7 m
  s = chain(30, core::LawKind::kMeetDelay, "delay 200ms");
  s.law.schedule = false;
  s.law.beta = 1.0;
  r = run(s);
  EXPECT_FALSE(r.metrics.converged);
  EXPECT_GT(r.metrics.final_error[1], 0.5);  // measured: |e_1| = 1.09 m after 330 s, growing
  s.law.schedule = true;
  r = run(s);
  EXPECT_TRUE(r.metrics.converged);  // measured: formed at 71.99 s
  EXPECT_LT(r.metrics.final_error[1], 1e-6);
}

TEST(MeetDelayClosedLoop, TheMeetLawsLeaderRunsAwayWhereMeetDelayConverges) {
  // n = 50, 20 ms: the meet law forms (101.5 s) and then its leader runs away (final
  // |e_1| = 41.9 m); meet_delay converges (above).
  const RunResult meet = run(chain(50, core::LawKind::kMeet, "delay 20ms"));
  EXPECT_FALSE(meet.metrics.converged);
  EXPECT_GT(meet.metrics.final_error[1], 1.0);
}

core::Scenario paper_over(core::LawKind kind, double q, const char* net, core::PredictAge age) {
  core::Scenario s;  // the paper's scenario (n = 2, 80 s)
  s.law.kind = kind;
  s.law.q = q;
  s.record_every = 0;
  s.network.default_spec = net;
  s.fallback.age = age;
  return s;
}

TEST(FallbackAge, FromPublicationRemovesTheDelayLagOfTheBaselineAndCoupledQ1) {
  // docs/fallback.md. Final |e_1| [m], arrival -> publication (measured): 50 +- 10 ms
  // baseline 0.0158 -> 0.0000, coupled q = 1 0.0472 -> 0.0000; 20 ms coupled q = 5
  // 0.066 (not converged) -> 0.011 (converged). At 50 +- 10 ms coupled q = 5 does not
  // converge either way (0.17 -> 0.37 m): advancing by the age feeds the step-old
  // velocities further forward, the exchange mode's path.
  using core::LawKind;
  using core::PredictAge;
  for (const auto& [kind, q] : {std::pair{LawKind::kBaseline, 0.0}, std::pair{LawKind::kCoupled, 1.0}}) {
    const RunResult a = run(paper_over(kind, q, "delay 50ms 10ms", PredictAge::kArrival));
    const RunResult p = run(paper_over(kind, q, "delay 50ms 10ms", PredictAge::kPublication));
    EXPECT_GT(a.metrics.final_error[1], 0.01) << core::to_string(kind);
    ASSERT_TRUE(p.metrics.converged) << core::to_string(kind);
    EXPECT_LT(p.metrics.final_error[1], 1e-3) << core::to_string(kind);
  }
  EXPECT_FALSE(run(paper_over(LawKind::kCoupled, 5.0, "delay 20ms", PredictAge::kArrival)).metrics.converged);
  EXPECT_TRUE(run(paper_over(LawKind::kCoupled, 5.0, "delay 20ms", PredictAge::kPublication)).metrics.converged);
  EXPECT_FALSE(run(paper_over(LawKind::kCoupled, 5.0, "delay 50ms 10ms", PredictAge::kPublication)).metrics.converged);
}

}  // namespace
}  // namespace cefc::sim
