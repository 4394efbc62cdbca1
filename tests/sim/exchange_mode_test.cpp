// The one-step exchange mode of the coupled law in the delayed reading (docs/stability.md,
// "Why coupled q = 5 and adaptive fail on chain6"): on scenarios/chain6.yaml (n = 6,
// k dt = 0.01) the linearised law has an eigenvalue near -1 that leaves the unit circle
// at q* = 1.239 (studies/delay_model.py: |z| = 0.9838 at q = 1, z = -1.0408 at q = 5).
// Closed loop, no impairment: q = 1.2 converges and the mode dies out; q = 1.3 (just
// above q*) and q = 5 keep robot 3's applied velocity jumping back and forth every step
// (a period-2 oscillation held by saturation); the adaptive law (k_d = 50: q > q* while
// |e_{i+1}| > 0.0248 m) does too, and converges with 5 % and 20 % random loss, which
// breaks the exchange (a lost sample is bridged by the fallback's prediction from the
// velocity of the step before, whose sign the mode has flipped).
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "core/presets.hpp"
#include "sim/netem_network.hpp"
#include "sim/simulator.hpp"

namespace cefc::sim {
namespace {

/// Robot 3's applied v_x of every recorded step.
class VxOfRobot3 : public StepSink {
 public:
  void on_step(const StepView& s) override { vx.push_back(s.v_applied[3].x()); }
  std::vector<double> vx;
};

struct Exchange {
  double largest_jump = 0.0;  ///< max |v(k+1) - v(k)| over the last 40 steps [m/s]
  int alternations = 0;       ///< steps where the jump changes sign (39 = every step)
  bool converged = false;
};

Exchange run_chain6(core::LawKind kind, double q, const std::string& net = "") {
  core::Scenario s = core::chain6_scenario();
  s.law.kind = kind;
  s.law.q = q;
  s.record_every = 1;
  s.network.default_spec = net;
  VxOfRobot3 sink;
  const RunResult r = simulate_over_network(s, &sink);
  Exchange x;
  x.converged = r.metrics.converged;
  const std::size_t end = sink.vx.size();
  std::vector<double> d;
  for (std::size_t k = end - 41; k + 1 < end; ++k) d.push_back(sink.vx[k + 1] - sink.vx[k]);
  for (std::size_t k = 0; k < d.size(); ++k) {
    x.largest_jump = std::max(x.largest_jump, std::abs(d[k]));
    if (k + 1 < d.size() && d[k] * d[k + 1] < 0.0) ++x.alternations;
  }
  return x;
}

TEST(ExchangeMode, CoupledConvergesBelowQStarAndOscillatesEveryStepAbove) {
  // Measured: q = 1.2 largest jump 2.9e-8 m/s; q = 1.3: 1.18 m/s (v_x between -0.29 and
  // 0.89), q = 5: 1.995 m/s (between -1 and 1, saturated); 39 of 39 sign changes.
  const Exchange below = run_chain6(core::LawKind::kCoupled, 1.2);
  EXPECT_TRUE(below.converged);
  EXPECT_LT(below.largest_jump, 1e-6);
  for (double q : {1.3, 5.0}) {
    const Exchange above = run_chain6(core::LawKind::kCoupled, q);
    EXPECT_GT(above.largest_jump, 0.5) << "q = " << q;
    EXPECT_EQ(above.alternations, 39) << "q = " << q;
  }
  EXPECT_FALSE(run_chain6(core::LawKind::kCoupled, 5.0).converged);
}

TEST(ExchangeMode, AdaptiveOscillatesWithoutLossAndConvergesWithLoss) {
  // Measured: no loss: jump 1.999 m/s, every step, q = 2.34 at the end (> q*); with
  // 5 % and 20 % loss formed at 28.74 s and 29.13 s (seed 1).
  const Exchange clean = run_chain6(core::LawKind::kAdaptive, 0.0);
  EXPECT_FALSE(clean.converged);
  EXPECT_GT(clean.largest_jump, 1.5);
  EXPECT_EQ(clean.alternations, 39);
  for (const char* net : {"loss 5%", "loss 20%"}) {
    const Exchange lossy = run_chain6(core::LawKind::kAdaptive, 0.0, net);
    EXPECT_TRUE(lossy.converged) << net;
    EXPECT_LT(lossy.largest_jump, 0.01) << net;
  }
}

}  // namespace
}  // namespace cefc::sim
