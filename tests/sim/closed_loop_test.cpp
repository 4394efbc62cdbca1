// The paper's claims (docs/paper.md, claims 1-4) as closed-loop tests on the paper's scenario
// at the gains the README documents: k = 1, dt = 0.01 s, 80 s, threshold 0.05 m,
// saturation |v| <= 1 per axis, delayed reading. The README's verdict table states
// which claims hold there; the tests below assert exactly those statements, including
// the ones that fail (so a change that alters a verdict fails a test).
#include <gtest/gtest.h>

#include <vector>

#include "core/presets.hpp"
#include "sim/simulator.hpp"

namespace cefc::sim {
namespace {

core::Scenario paper(core::LawKind kind, double q_or_kd = 0.0) {
  core::Scenario s;
  s.law.kind = kind;
  if (kind == core::LawKind::kCoupled) s.law.q = q_or_kd;
  if (kind == core::LawKind::kAdaptive) s.law.kd = q_or_kd;
  s.record_every = 0;
  return s;
}

struct LeaderError : StepSink {
  std::vector<double> e1;
  void on_step(const StepView& s) override { e1.push_back(s.law[1].e.norm()); }
};

double ft(const RunResult& r) { return r.metrics.formation_time_s.value_or(1e9); }

TEST(Claim1, CoupledQ5CompletesTheFormationFasterThanTheBaseline) {
  const auto base = simulate(paper(core::LawKind::kBaseline));
  const auto ce = simulate(paper(core::LawKind::kCoupled, 5.0));
  ASSERT_TRUE(base.metrics.converged);
  ASSERT_TRUE(ce.metrics.converged);
  // Measured: 11.41 s against 13.06 s (-13 %).
  EXPECT_LT(ft(ce), 0.92 * ft(base));
}

TEST(Claim1, TheLeaderFirstMovesTowardTheFollower) {
  core::Scenario s = paper(core::LawKind::kCoupled, 5.0);
  s.record_every = 1;
  LeaderError rec;
  Simulator(s).run(&rec);
  // The leader's own tracking error grows from |(4,-2)| = 4.47 m before it falls.
  size_t argmax = 0;
  for (size_t k = 0; k < rec.e1.size(); ++k) argmax = rec.e1[k] > rec.e1[argmax] ? k : argmax;
  EXPECT_GT(rec.e1[argmax], rec.e1[0] + 1.0);
  const double t_peak = static_cast<double>(argmax) * s.dt;
  EXPECT_GT(t_peak, 1.0);
  EXPECT_LT(t_peak, 10.0);  // the paper: "for the first ~8 s"
}

TEST(Claim2, LargerQWorsensTrajectoryTracking) {
  double prev = simulate(paper(core::LawKind::kBaseline)).metrics.leader_iae;
  for (double q : {1.0, 5.0, 10.0, 50.0}) {
    const double iae = simulate(paper(core::LawKind::kCoupled, q)).metrics.leader_iae;
    EXPECT_GT(iae, prev) << "q = " << q;
    prev = iae;
  }
}

TEST(Claim2, LargerQCompletesFasterOnlyUpToQ5AtDt10ms) {
  const double f1 = ft(simulate(paper(core::LawKind::kCoupled, 1.0)));
  const double f5 = ft(simulate(paper(core::LawKind::kCoupled, 5.0)));
  const double f10 = ft(simulate(paper(core::LawKind::kCoupled, 10.0)));
  EXPECT_LT(f5, f1);
  // Documented failure: beyond q = 5 the one-step-old neighbour velocities make the
  // chain slower again (q = 10: 11.83 s > 11.41 s).
  EXPECT_GT(f10, f5);
}

TEST(Claim2, WithA20cmThresholdLargerQCompletesFasterAllTheWay) {
  // The threshold is not given by the paper. Within 0.2 m, formation time falls
  // monotonically along q = 1, 5, 10, 50 at the documented gains.
  double prev = 1e9;
  for (double q : {1.0, 5.0, 10.0, 50.0}) {
    core::Scenario s = paper(core::LawKind::kCoupled, q);
    s.threshold = 0.2;
    const double f = ft(simulate(s));
    EXPECT_LT(f, prev) << "q = " << q;
    prev = f;
  }
}

TEST(Claim4, BoundedAndConvergentForBaselineQ1Q5AndAdaptive) {
  for (const auto& s : {paper(core::LawKind::kBaseline), paper(core::LawKind::kCoupled, 1.0),
                        paper(core::LawKind::kCoupled, 5.0), paper(core::LawKind::kAdaptive, 50.0)}) {
    const auto r = simulate(s);
    EXPECT_TRUE(r.metrics.converged) << core::to_string(s.law.kind) << " q " << s.law.q;
    EXPECT_LT(r.metrics.final_error[1], 1e-3);
    EXPECT_LT(r.metrics.final_error[2], 1e-3);
    EXPECT_LT(r.metrics.max_error[1], 8.0);  // bounded: a few times the initial 4.47 m
  }
}

TEST(Claim4, DelayedReadingWithQ10LimitCyclesAtDt10msButConvergesAtDt1ms) {
  // Documented failure: with one-step-old velocities and q = 10 the chain settles into a
  // saturated period-2 oscillation (final |e_1| about 0.09 m > threshold) at dt = 10 ms;
  // with dt = 1 ms the same gains converge (README, claim 4).
  core::Scenario coarse = paper(core::LawKind::kCoupled, 10.0);
  const auto r = simulate(coarse);
  EXPECT_FALSE(r.metrics.converged);
  EXPECT_GT(r.metrics.final_error[1], coarse.threshold);
  EXPECT_LT(r.metrics.max_error[1], 10.0);  // still bounded
  core::Scenario fine = coarse;
  fine.dt = 0.001;
  EXPECT_TRUE(simulate(fine).metrics.converged);
}

TEST(Claim3, AdaptiveTracksBetterThanLargeQButIsNotFaster) {
  const auto ad = simulate(paper(core::LawKind::kAdaptive, 50.0));
  const auto q50 = simulate(paper(core::LawKind::kCoupled, 50.0));
  const auto q1 = simulate(paper(core::LawKind::kCoupled, 1.0));
  const auto base = simulate(paper(core::LawKind::kBaseline));
  EXPECT_LT(ad.metrics.leader_iae, 0.5 * q50.metrics.leader_iae);  // 57 vs 139
  EXPECT_GT(ad.metrics.leader_iae, 2.0 * q1.metrics.leader_iae);   // 57 vs 23: not "close"
  EXPECT_GT(ft(ad), ft(base));  // 13.66 s vs 13.06 s: the claim's speed-up is not seen
}

TEST(ExactReading, ConstantQWithoutSaturationDecaysLikeTheorem2) {
  core::Scenario s = paper(core::LawKind::kCoupled, 5.0);
  s.reading = core::Reading::kExact;
  s.limits.v_max = 1e9;
  s.dt = 0.001;
  s.duration = 20.0;
  const auto r = simulate(s);
  EXPECT_TRUE(r.metrics.converged);
  EXPECT_LE(r.metrics.V_max_increase, 0.0);  // V non-increasing
  EXPECT_LT(r.metrics.V_final, 1e-12 * r.metrics.V_initial);
}

core::Scenario chain(core::LawKind kind, double q_or_kd, int n) {
  core::Scenario s = paper(kind, q_or_kd);  // the paper's spacing: 4 m behind, L = 1, psi = pi/2
  core::paper_chain(s, n);
  s.duration = 200.0;
  return s;
}

TEST(LongerChains, BaselineConvergesUpToTwentyRobots) {
  for (int n : {2, 5, 10, 20}) {
    EXPECT_TRUE(simulate(chain(core::LawKind::kBaseline, 0, n)).metrics.converged) << "n = " << n;
  }
}

TEST(LongerChains, CoupledQ5WithSaturationDivergesFromFiveRobots) {
  // Documented failure: every robot's coupled error pulls it back toward its follower;
  // with the velocity saturated the pull never balances and the leader drifts off
  // (final |e_1| of 15 m at n = 5). q = 1 still converges at n = 5.
  EXPECT_TRUE(simulate(chain(core::LawKind::kCoupled, 5.0, 2)).metrics.converged);
  const auto r5 = simulate(chain(core::LawKind::kCoupled, 5.0, 5));
  EXPECT_FALSE(r5.metrics.converged);
  EXPECT_GT(r5.metrics.final_error[1], 1.0);
  EXPECT_TRUE(simulate(chain(core::LawKind::kCoupled, 1.0, 5)).metrics.converged);
}

TEST(LongerChains, AdaptiveConvergesUpToTwentyRobotsAtDt1ms) {
  for (int n : {5, 20}) {
    auto s = chain(core::LawKind::kAdaptive, 50.0, n);
    s.dt = 0.001;
    EXPECT_TRUE(simulate(s).metrics.converged) << "n = " << n;
  }
}

TEST(SwervePlant, CompletesTheFormationLikeTheIdealPlant) {
  core::Scenario ideal = paper(core::LawKind::kCoupled, 5.0);
  core::Scenario swerve = ideal;
  swerve.plant = core::PlantKind::kSwerve;
  const auto a = simulate(ideal), b = simulate(swerve);
  ASSERT_TRUE(b.metrics.converged);
  EXPECT_NEAR(ft(b), ft(a), 0.1 * ft(a));
}

}  // namespace
}  // namespace cefc::sim
