// Unit tests of core/metrics.hpp on hand-made sequences of law outputs: formation
// completion time, leader IAE and RMS, per-robot maxima, string amplification, the
// Lyapunov bookkeeping of eq. (14), the converged flag and the constructor checks.
#include "core/metrics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace cefc::core {
namespace {

constexpr double kTol = 1e-12;

// One step of a 3-robot chain: errors of robots 1..3 and the chain's V (carried by
// robot 1; the accumulator only sums V_i).
std::vector<LawOutput> step(Vec2 e1, Vec2 e2, Vec2 e3, double V) {
  std::vector<LawOutput> out(4);
  out[1].e = e1;
  out[2].e = e2;
  out[3].e = e3;
  for (size_t i = 1; i <= 3; ++i) out[i].E = out[i].e;
  out[1].V = V;
  return out;
}

// dt = 0.1, threshold 0.5. Follower (i >= 2) errors: step 0 |e_2| = 1 (violates),
// step 1 |e_2| = 0.5 (= threshold: violates, the test is strict), steps 2-3 all < 0.5.
Metrics hand_run() {
  MetricsAccumulator acc(3, 0.1, 0.5);
  acc.add(0, step({3, 4}, {0.6, 0.8}, {0, 0.3}, 10.0).data());
  acc.add(1, step({0, 1}, {0.5, 0}, {0, 0.2}, 12.0).data());
  acc.add(2, step({0.6, 0.8}, {0, 0.1}, {0.4, 0}, 4.0).data());
  acc.add(3, step({0, 0.2}, {0.1, 0}, {0, 0.45}, 1.0).data());
  return acc.finish();
}

TEST(Metrics, FormationTimeIsTheStepAfterTheLastViolation) {
  const Metrics m = hand_run();
  // The last violation is at k = 1, so the formation holds from t_2 = 2 * 0.1 = 0.2 s.
  ASSERT_TRUE(m.formation_time_s.has_value());
  EXPECT_NEAR(*m.formation_time_s, 0.2, kTol);
  EXPECT_EQ(m.steps, 4);
}

TEST(Metrics, LeaderIaeAndRms) {
  const Metrics m = hand_run();
  // |e_1| = 5, 1, 1, 0.2: IAE = (5 + 1 + 1 + 0.2) * 0.1 = 0.72;
  // RMS = sqrt((25 + 1 + 1 + 0.04) / 4) = sqrt(6.76) = 2.6.
  EXPECT_NEAR(m.leader_iae, 0.72, kTol);
  EXPECT_NEAR(m.leader_rms, 2.6, kTol);
}

TEST(Metrics, MaxAndFinalErrorPerRobotAndStringAmplification) {
  const Metrics m = hand_run();
  ASSERT_EQ(m.max_error.size(), 4u);
  // max |e_i| over the run: 5, 1, 0.45; at the last step: 0.2, 0.1, 0.45.
  EXPECT_NEAR(m.max_error[1], 5.0, kTol);
  EXPECT_NEAR(m.max_error[2], 1.0, kTol);
  EXPECT_NEAR(m.max_error[3], 0.45, kTol);
  EXPECT_NEAR(m.final_error[1], 0.2, kTol);
  EXPECT_NEAR(m.final_error[2], 0.1, kTol);
  EXPECT_NEAR(m.final_error[3], 0.45, kTol);
  // Ratios max|e_{i+1}| / max|e_i|: 1 / 5 = 0.2 and 0.45 / 1 = 0.45; the max is 0.45.
  ASSERT_GE(m.string_ratio.size(), 3u);
  EXPECT_NEAR(m.string_ratio[1], 0.2, kTol);
  EXPECT_NEAR(m.string_ratio[2], 0.45, kTol);
  ASSERT_TRUE(m.string_amplification.has_value());
  EXPECT_NEAR(*m.string_amplification, 0.45, kTol);
}

TEST(Metrics, LyapunovBookkeepingAndConverged) {
  const Metrics m = hand_run();
  // V = 10, 12, 4, 1: initial 10, final 1, largest step-to-step increase 12 - 10 = 2.
  EXPECT_EQ(m.V_initial, 10.0);
  EXPECT_EQ(m.V_final, 1.0);
  EXPECT_NEAR(m.V_max_increase, 2.0, kTol);
  // Formation complete, final |e_1| = 0.2 < 0.5, everything finite.
  EXPECT_TRUE(m.finite);
  EXPECT_TRUE(m.converged);
}

TEST(Metrics, LastStepViolatingMeansNoFormation) {
  MetricsAccumulator acc(3, 0.1, 0.5);
  acc.add(0, step({0, 0}, {0, 0}, {0, 0}, 0.0).data());
  acc.add(1, step({0, 0}, {0, 0}, {0, 0.6}, 0.0).data());  // |e_3| = 0.6 >= 0.5
  const Metrics m = acc.finish();
  EXPECT_FALSE(m.formation_time_s.has_value());
  EXPECT_FALSE(m.converged);
}

TEST(Metrics, NeverViolatedMeansFormationAtZero) {
  MetricsAccumulator acc(3, 0.1, 0.5);
  for (int k = 0; k < 3; ++k) acc.add(k, step({2, 0}, {0.1, 0}, {0, 0.1}, 3.0 - k).data());
  const Metrics m = acc.finish();
  ASSERT_TRUE(m.formation_time_s.has_value());
  EXPECT_EQ(*m.formation_time_s, 0.0);
  // Followers fine, but the leader ends at |e_1| = 2 >= 0.5: not converged.
  EXPECT_FALSE(m.converged);
  // V = 3, 2, 1 never grows: the largest increase is 2 - 3 = -1.
  EXPECT_NEAR(m.V_max_increase, -1.0, kTol);
}

TEST(Metrics, LeaderAloneHasNoFollowersToWaitFor) {
  MetricsAccumulator acc(1, 0.5, 0.1);
  std::vector<LawOutput> out(2);
  out[1].e = Vec2(0.03, 0.04);
  out[1].V = 0.5 * 0.0025;
  acc.add(0, out.data());
  const Metrics m = acc.finish();
  // One step of dt = 0.5 at |e_1| = 0.05: IAE = 0.025, RMS = 0.05; one step: no increase.
  EXPECT_NEAR(m.leader_iae, 0.025, kTol);
  EXPECT_NEAR(m.leader_rms, 0.05, kTol);
  EXPECT_EQ(m.V_max_increase, 0.0);
  EXPECT_FALSE(m.string_amplification.has_value());
  ASSERT_TRUE(m.formation_time_s.has_value());
  EXPECT_EQ(*m.formation_time_s, 0.0);
  EXPECT_TRUE(m.converged);  // 0.05 < 0.1
}

TEST(Metrics, NonFiniteStepIsFlagged) {
  MetricsAccumulator acc(3, 0.1, 0.5);
  acc.add(0, step({0, 0}, {0, 0}, {0, 0}, std::numeric_limits<double>::quiet_NaN()).data());
  acc.add(1, step({0, 0}, {0, 0}, {0, 0}, 0.0).data());
  const Metrics m = acc.finish();
  EXPECT_FALSE(m.finite);
  EXPECT_FALSE(m.converged);
}

TEST(Metrics, FusedStepApiEqualsAdd) {
  MetricsAccumulator a(3, 0.1, 0.5), b(3, 0.1, 0.5);
  const auto s0 = step({3, 4}, {0.6, 0.8}, {0, 0.3}, 10.0);
  const auto s1 = step({0, 1}, {0.1, 0}, {0, 0.2}, 12.0);
  a.add(0, s0.data());
  a.add(1, s1.data());
  for (const auto* s : {&s0, &s1}) {
    b.begin_step();
    for (int i = 1; i <= 3; ++i) b.add_robot(i, (*s)[static_cast<size_t>(i)]);
    b.end_step(s == &s0 ? 0 : 1);
  }
  const Metrics ma = a.finish(), mb = b.finish();
  EXPECT_EQ(ma.formation_time_s, mb.formation_time_s);
  EXPECT_EQ(ma.leader_iae, mb.leader_iae);
  EXPECT_EQ(ma.V_max_increase, mb.V_max_increase);
  EXPECT_EQ(ma.max_error, mb.max_error);
}

TEST(Metrics, LyapunovVSumsTheRobots) {
  std::vector<LawOutput> out(3);
  out[1].V = 1.25;
  out[2].V = 0.5;
  out[0].V = 100.0;  // robot 0 is not part of V
  // V = V_1 + V_2 = 1.75.
  EXPECT_EQ(lyapunov_V(out.data(), 2), 1.75);
}

TEST(Metrics, InvalidConstructionThrowsNamingTheField) {
  for (const double thr : {0.0, -0.1, std::numeric_limits<double>::quiet_NaN()}) {
    try {
      MetricsAccumulator acc(3, 0.1, thr);
      FAIL() << "no throw for threshold " << thr;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("metrics.threshold"), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(MetricsAccumulator(0, 0.1, 0.5), std::invalid_argument);
}

}  // namespace
}  // namespace cefc::core
