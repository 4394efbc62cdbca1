// The simulator's discrete semantics (README, "Discrete semantics"), checked by hand.
#include <gtest/gtest.h>

#include <vector>

#include "sim/simulator.hpp"

namespace cefc::sim {
namespace {

struct Recorder : StepSink {
  std::vector<std::vector<Pose2>> poses;
  std::vector<std::vector<Vec2>> v;
  std::vector<std::vector<LawOutput>> law;
  void on_step(const StepView& s) override {
    poses.emplace_back(s.poses, s.poses + s.n + 1);
    v.emplace_back(s.v_applied, s.v_applied + s.n + 1);
    law.emplace_back(s.law, s.law + s.n + 1);
  }
};

core::Scenario paper(core::LawKind kind) {
  core::Scenario s;  // defaults are the paper's scenario
  s.law.kind = kind;
  return s;
}

TEST(Semantics, FirstTwoStepsOfThePaperScenarioByHand) {
  core::Scenario s = paper(core::LawKind::kCoupled);  // q = 5, k = 1, v_max = 1, dt = 0.01
  s.duration = 0.02;
  Recorder rec;
  Simulator(s).run(&rec);
  ASSERT_EQ(rec.law.size(), 2u);
  // k = 0: e_1 = p_0 - p_1 = (0,0) - (-4,2) = (4,-2);
  //        e_2 = p_1 + (L cos psi, L sin psi) - p_2 = (-4,2) + (0,1) - (-8,2) = (4,1).
  EXPECT_NEAR(rec.law[0][1].e.x(), 4.0, 1e-12);
  EXPECT_NEAR(rec.law[0][1].e.y(), -2.0, 1e-12);
  EXPECT_NEAR(rec.law[0][2].e.x(), 4.0, 1e-12);
  EXPECT_NEAR(rec.law[0][2].e.y(), 1.0, 1e-12);
  // E_1 = e_1 - 5 e_2 = (4 - 20, -2 - 5) = (-16, -7); velocities of step -1 are 0, so
  // v_1 = 0 + 1 * (-16, -7), saturated per axis to (-1, -1).
  EXPECT_NEAR(rec.law[0][1].E.x(), -16.0, 1e-12);
  EXPECT_NEAR(rec.law[0][1].E.y(), -7.0, 1e-12);
  EXPECT_EQ(rec.v[0][1], Vec2(-1.0, -1.0));
  // Tail: E_2 = e_2, v_2 = v_1(-1) + e_2 = (4, 1) -> (1, 1). Robot 0 moves at (0.3, 0).
  EXPECT_EQ(rec.law[0][2].q, 0.0);
  EXPECT_EQ(rec.v[0][2], Vec2(1.0, 1.0));
  EXPECT_EQ(rec.v[0][0], Vec2(0.3, 0.0));
  // k = 1: p = p(0) + 0.01 v(0): p_0 = (0.003, 0), p_1 = (-4.01, 1.99), p_2 = (-7.99, 2.01).
  EXPECT_NEAR(rec.poses[1][0].x, 0.003, 1e-15);
  EXPECT_NEAR(rec.poses[1][1].x, -4.01, 1e-15);
  EXPECT_NEAR(rec.poses[1][1].y, 1.99, 1e-15);
  EXPECT_NEAR(rec.poses[1][2].x, -7.99, 1e-15);
  // Delayed reading: robot 1 now uses v_0(0) = (0.3, 0) and v_2(0) = (1, 1):
  // e_1 = (0.003 + 4.01, -1.99) = (4.013, -1.99); e_2 = (-4.01 + 7.99, 1.99 + 1 - 2.01) = (3.98, 0.98)
  // E_1 = (4.013 - 19.9, -1.99 - 4.9) = (-15.887, -6.89)
  // v_1 = ((0.3, 0) + 5 (1, 1)) / 6 + E_1 = (0.883.. - 15.887, 0.833.. - 6.89) -> (-1, -1)
  EXPECT_NEAR(rec.law[1][1].E.x(), -15.887, 1e-12);
  EXPECT_NEAR(rec.law[1][1].v.x(), 5.3 / 6.0 - 15.887, 1e-12);
  // Tail: v_2 = v_1(0) + e_2 = (-1 + 3.98, -1 + 0.98) = (2.98, -0.02) -> (1, -0.02).
  EXPECT_NEAR(rec.v[1][2].x(), 1.0, 1e-15);
  EXPECT_NEAR(rec.v[1][2].y(), -0.02, 1e-12);
}

TEST(Semantics, ReferenceSegmentsAreUntilExclusive) {
  core::Scenario s = paper(core::LawKind::kBaseline);
  s.dt = 0.5;
  s.duration = 41.0;
  s.record_every = 1;
  Recorder rec;
  Simulator(s).run(&rec);
  // t = 19.5 -> (0.3, 0); t = 20 -> (0, 0.3) (until exclusive); t = 40 -> (0.3, 0).
  EXPECT_EQ(rec.v[39][0], Vec2(0.3, 0.0));
  EXPECT_EQ(rec.v[40][0], Vec2(0.0, 0.3));
  EXPECT_EQ(rec.v[80][0], Vec2(0.3, 0.0));
}

TEST(Semantics, RecordEveryNthStep) {
  core::Scenario s = paper(core::LawKind::kCoupled);
  s.duration = 1.0;
  s.record_every = 10;
  Recorder rec;
  const auto r = Simulator(s).run(&rec);
  EXPECT_EQ(r.steps, 100);
  EXPECT_EQ(rec.poses.size(), 10u);
}

TEST(Semantics, RunsAreDeterministic) {
  core::Scenario s = paper(core::LawKind::kAdaptive);
  const auto a = simulate(s), b = simulate(s);
  EXPECT_EQ(a.metrics.leader_iae, b.metrics.leader_iae);
  EXPECT_EQ(a.metrics.formation_time_s, b.metrics.formation_time_s);
}

// A network that delivers every sample at once must not change a single bit.
struct PerfectNetwork : SampleNetwork {
  core::HeldSample deliver(int, int, std::int64_t, const core::HeldSample& s) override { return s; }
};
// A network that never delivers the follower's state.
struct NoFollowerNetwork : SampleNetwork {
  core::HeldSample deliver(int from, int to, std::int64_t, const core::HeldSample& s) override {
    return from > to ? core::HeldSample{} : s;
  }
};

TEST(Semantics, PerfectSampleNetworkIsBitIdenticalToNone) {
  core::Scenario s = paper(core::LawKind::kCoupled);
  s.robots = {{0, 0, 0}, {-4, 2, 0}, {-8, 2, 0}, {-12, 1, 0}, {-15, 3, 0}};
  s.formation = {{1.0, 1.57}, {1.5, 3.0}, {0.7, -2.0}};
  Recorder a, b;
  PerfectNetwork net;
  Simulator(s).run(&a);
  Simulator(s).run(&b, &net);
  ASSERT_EQ(a.poses.size(), b.poses.size());
  for (size_t k = 0; k < a.poses.size(); ++k) {
    for (size_t i = 0; i < a.poses[k].size(); ++i) {
      ASSERT_EQ(a.poses[k][i].x, b.poses[k][i].x) << "step " << k << " robot " << i;
      ASSERT_EQ(a.poses[k][i].y, b.poses[k][i].y) << "step " << k << " robot " << i;
    }
  }
}

TEST(Semantics, SilentFollowersTurnTheCoupledLawIntoTheBaseline) {
  // With every follower silent each robot acts as the tail, v_i = v_{i-1} + k e_i,
  // which is the baseline law (19) exactly.
  core::Scenario coupled = paper(core::LawKind::kCoupled);
  core::Scenario baseline = paper(core::LawKind::kBaseline);
  NoFollowerNetwork net;
  const auto a = Simulator(coupled).run(nullptr, &net);
  const auto b = Simulator(baseline).run();
  EXPECT_EQ(a.metrics.leader_iae, b.metrics.leader_iae);
  EXPECT_EQ(a.metrics.formation_time_s, b.metrics.formation_time_s);
  EXPECT_EQ(a.tail_steps, a.steps);  // robot 1 was the tail at every step
}

TEST(Semantics, NonFiniteStartIsNotCalledConverged) {
  core::Scenario s = paper(core::LawKind::kCoupled);
  s.duration = 1.0;
  s.robots[2].x = 1e308;
  s.robots[1].x = -1e308;
  const auto r = simulate(s);
  EXPECT_GT(r.nonfinite_steps, 0);
  EXPECT_FALSE(r.metrics.converged);
}

}  // namespace
}  // namespace cefc::sim
