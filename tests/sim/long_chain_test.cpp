// Closed-loop tests of the meet law (docs/long_chains.md) on the paper's spacing (robot
// i starts at (-4 i, 2), L = 1, psi = pi/2), per-axis saturation 1 m/s, k = 1,
// dt = 0.01 s, threshold 0.05 m: bounded, converging (the leader included) in the
// delayed and the exact reading, at least 30 % faster than the baseline from n = 10 on,
// and never faster than the lower bounds of core/bounds.hpp.
#include <gtest/gtest.h>

#include <cmath>

#include "core/bounds.hpp"
#include "core/presets.hpp"
#include "sim/netem_network.hpp"
#include "sim/simulator.hpp"

namespace cefc::sim {
namespace {

core::Scenario chain(int n, core::LawKind kind, core::Reading reading = core::Reading::kDelayed) {
  core::Scenario s;
  s.law.kind = kind;
  s.reading = reading;
  s.record_every = 0;
  core::paper_chain(s, n);
  s.duration = 400.0;
  return s;
}

TEST(MeetLaw, ConvergesAndBeatsTheBaselineByThirtyPercentOnLongChains) {
  // Measured (delayed): 5.49 / 11.36 / 21.34 / 41.30 / 101.24 s against the baseline's
  // 13.06 / 27.97 / 50.20 / 107.34 / 278.77 s.
  for (int n : {2, 5, 10, 20, 50}) {
    const auto s = chain(n, core::LawKind::kMeet);
    const auto r = simulate(s);
    ASSERT_TRUE(r.metrics.converged) << "n = " << n;
    EXPECT_LT(r.metrics.final_error[1], 1e-6) << "n = " << n;  // the leader is on the reference
    const auto b = core::formation_bounds(s);
    EXPECT_GE(*r.metrics.formation_time_s, b.chain_free_s) << "n = " << n;
    EXPECT_LE(*r.metrics.formation_time_s, 1.15 * b.chain_free_s + 3.5) << "n = " << n;
    if (n >= 10) {
      const auto base = simulate(chain(n, core::LawKind::kBaseline));
      ASSERT_TRUE(base.metrics.converged);
      EXPECT_LE(*r.metrics.formation_time_s, 0.7 * *base.metrics.formation_time_s) << "n = " << n;
      EXPECT_GE(*base.metrics.formation_time_s, *b.leader_on_reference_s) << "n = " << n;
    }
  }
}

TEST(MeetLaw, ExactReadingConvergesLikeTheDelayedOne) {
  for (int n : {2, 10, 50}) {
    const auto d = simulate(chain(n, core::LawKind::kMeet));
    const auto e = simulate(chain(n, core::LawKind::kMeet, core::Reading::kExact));
    ASSERT_TRUE(e.metrics.converged) << "n = " << n;
    // The relays are n hops stale in the delayed reading: within 0.2 s of each other.
    EXPECT_NEAR(*e.metrics.formation_time_s, *d.metrics.formation_time_s, 0.2) << "n = " << n;
  }
}

TEST(MeetLaw, BoundedErrorsAndNormSaturation) {
  // Bounded: no follower's error exceeds its initial |(4, 1)| by more than the chain's
  // compression (measured max 4.12 m = the start); with norm saturation it converges too.
  auto s = chain(20, core::LawKind::kMeet);
  auto r = simulate(s);
  for (int i = 2; i <= 20; ++i) EXPECT_LE(r.metrics.max_error[i], std::sqrt(17.0) + 1e-9) << i;
  s.limits.saturation = core::SaturationKind::kNorm;
  r = simulate(s);
  EXPECT_TRUE(r.metrics.converged);
  // With v_track >= v_max the common part takes all the authority and the chain can no
  // longer correct while it chases the reference at full speed: slower (measured).
  s = chain(10, core::LawKind::kMeet);
  const double ft_margin = *simulate(s).metrics.formation_time_s;
  s.law.vtrack = 1.0;
  r = simulate(s);
  ASSERT_TRUE(r.metrics.converged);
  EXPECT_GT(*r.metrics.formation_time_s, ft_margin + 1.0);
}

RunResult net_sim(const core::Scenario& s) {
  const auto network = make_sample_network(s);
  return Simulator(s).run(nullptr, network.get());
}

TEST(MeetLaw, RelaysThroughTheSampleNetworkAreTheInProcessOnes) {
  // A network that delivers every sample at once: each robot's step is
  // agent::ChainFollower on the samples it holds (relays in core::HeldSample), the
  // result is the in-process chain's, bit for bit.
  auto s = chain(10, core::LawKind::kMeet);
  s.duration = 60.0;
  const RunResult a = simulate(s);
  s.network.default_spec = "delay 0ms";
  const RunResult b = net_sim(s);
  ASSERT_TRUE(a.metrics.formation_time_s);  // 21.34 s (the leader is still on its way back)
  EXPECT_EQ(a.metrics.formation_time_s, b.metrics.formation_time_s);
  EXPECT_EQ(a.metrics.leader_iae, b.metrics.leader_iae);
  EXPECT_EQ(a.metrics.max_error, b.metrics.max_error);
}

TEST(MeetLaw, ConvergesOverDelayAndLoss) {
  // n = 10, 400 s, every link impaired alike. Measured: nominal 21.34 s; delay 20 ms
  // (2 steps per hop) 21.18 s; loss 50 % 21.32-21.37 s; gemodel 5 % 20 % 21.26-21.50 s
  // (seeds 1-5, docs/long_chains.md). Delay 50 ms: not converged (the leader's lag).
  auto s = chain(10, core::LawKind::kMeet);
  const double nominal = *simulate(s).metrics.formation_time_s;
  s.network.default_spec = "delay 20ms";
  const RunResult d = net_sim(s);
  ASSERT_TRUE(d.metrics.converged);
  EXPECT_LT(*d.metrics.formation_time_s, 1.10 * nominal);
  for (const char* spec : {"loss 50%", "loss gemodel 5% 20%"}) {
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
      s.network.default_spec = spec;
      s.seed = seed;
      const RunResult r = net_sim(s);
      ASSERT_TRUE(r.metrics.converged) << spec << ", seed " << seed;
      EXPECT_LT(std::abs(*r.metrics.formation_time_s - nominal), 0.10 * nominal) << spec << ", seed " << seed;
    }
  }
}

}  // namespace
}  // namespace cefc::sim
