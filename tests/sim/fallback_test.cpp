// The default neighbour fallback under loss (issue 11, docs/fallback.md): with the
// defaults (core::FallbackPolicy: silent_after 50, predict_horizon 50, alive_lease 10,
// predict: reference),
// on the paper scenario and the 6-robot chain of scenarios/chain6.yaml, for the
// baseline, coupled q = 1 and 5 and the meet law, 50 % random loss and `loss gemodel 5% 20%` on every
// link change the formation time by less than 10 % (seeds 1-5) and every run that
// converges without loss still converges; the constant-velocity prediction misses a
// burst at the reference turn (so the test can fail); the old default (silent_after 3, no prediction) fails
// that (so the test can fail); a killed neighbour (a link cut for good) is silent
// within alive_lease periods.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "core/presets.hpp"
#include "sim/netem_network.hpp"
#include "sim/simulator.hpp"

namespace cefc::sim {
namespace {

// `base` with this law and no trajectory rows.
core::Scenario with_law(core::Scenario base, core::LawKind kind, double q) {
  base.law.kind = kind;
  base.law.q = q;
  base.record_every = 0;
  return base;
}

core::Scenario paper(core::LawKind kind, double q) { return with_law(core::Scenario{}, kind, q); }

// scenarios/chain6.yaml, written out (cefc_sim does not read YAML).
core::Scenario chain6(core::LawKind kind, double q) { return with_law(core::chain6_scenario(), kind, q); }

// A run as `cefc sim` does it: the scenario's network section as the sample network.
RunResult net_sim(const core::Scenario& s) {
  const auto network = make_sample_network(s);
  return Simulator(s).run(nullptr, network.get());
}

RunResult run(core::Scenario s, const std::string& spec, std::uint64_t seed = 1) {
  s.network.default_spec = spec;
  s.seed = seed;
  return net_sim(s);
}

struct Case {
  const char* name;
  bool chain;
  core::LawKind kind;
  double q;
};

constexpr Case kCases[] = {
    {"paper baseline", false, core::LawKind::kBaseline, 0.0},
    {"paper coupled q=1", false, core::LawKind::kCoupled, 1.0},
    {"paper coupled q=5", false, core::LawKind::kCoupled, 5.0},
    {"chain6 baseline", true, core::LawKind::kBaseline, 0.0},
    {"chain6 coupled q=1", true, core::LawKind::kCoupled, 1.0},
    {"chain6 coupled q=5", true, core::LawKind::kCoupled, 5.0},
    // The meet law relays its common velocity c before the cap: a lost c is predicted
    // through the reference's change. With the capped c relayed, chain6 under gemodel,
    // seed 2, formed at 20.37 s (+86 %): a burst on 1->2 at the turn, the leader 7 m off
    // the reference, c_x at the cap, so robot 2 predicted c_x 0.3 m/s too low.
    {"paper meet", false, core::LawKind::kMeet, 0.0},
    {"chain6 meet", true, core::LawKind::kMeet, 0.0},
};

core::Scenario scenario(const Case& c) { return c.chain ? chain6(c.kind, c.q) : paper(c.kind, c.q); }

double ft(const RunResult& r) { return r.metrics.formation_time_s.value_or(1e9); }

TEST(DefaultFallback, LossChangesFormationTimeByLessThanTenPercent) {
  for (const Case& c : kCases) {
    const RunResult nominal = run(scenario(c), "");
    for (const char* spec : {"loss 50%", "loss gemodel 5% 20%"}) {
      for (std::uint64_t seed = 1; seed <= 5; ++seed) {
        const RunResult r = run(scenario(c), spec, seed);
        const std::string what = std::string(c.name) + ", " + spec + ", seed " + std::to_string(seed);
        if (!nominal.metrics.converged) continue;  // chain6 q = 5: unstable without loss
        EXPECT_TRUE(r.metrics.converged) << what;
        EXPECT_LT(std::abs(ft(r) - ft(nominal)), 0.10 * ft(nominal))
            << what << ": " << ft(r) << " s against " << ft(nominal) << " s";
      }
    }
  }
}

TEST(DefaultFallback, TheConstantVelocityPredictionMissesTheTurn) {
  // The previous default (fallback.predict: constant): a loss burst on link 1->2 straddles
  // the reference turn at 20 s (paper baseline, gemodel, seed 2: 19 samples lost from
  // step 2001), robot 2 continues robot 1's old velocity east and its error leaves the
  // threshold: measured 20.81 s against 13.06 s. The reference model turns with it.
  core::Scenario s = paper(core::LawKind::kBaseline, 0.0);
  const double nominal = ft(run(s, ""));
  s.fallback.predict = core::PredictModel::kConstant;
  EXPECT_GT(ft(run(s, "loss gemodel 5% 20%", 2)), 1.5 * nominal);
  s.fallback.predict = core::PredictModel::kReference;
  EXPECT_LT(std::abs(ft(run(s, "loss gemodel 5% 20%", 2)) - nominal), 0.01 * nominal);
}

TEST(DefaultFallback, LossOnTheReferenceLinkIsBridgedExactly) {
  // Robot 1's predecessor is robot 0, whose motion is the known reference: with loss on
  // 0->1 only (and the prediction within its horizon) robot 1's view is what the
  // samples would have said, so the run is bit for bit the run without loss.
  for (const char* spec : {"loss 50%", "loss gemodel 5% 20%"}) {
    core::Scenario a = paper(core::LawKind::kCoupled, 5.0), b = a;
    a.network.links["0->1"] = "delay 0ms";
    b.network.links["0->1"] = spec;
    b.seed = 3;
    const RunResult ra = net_sim(a), rb = net_sim(b);
    EXPECT_EQ(ra.metrics.leader_iae, rb.metrics.leader_iae) << spec;
    EXPECT_EQ(ra.metrics.formation_time_s, rb.metrics.formation_time_s) << spec;
  }
}

TEST(DefaultFallback, TheOldDefaultFailsUnderLoss) {
  // silent_after 3 without prediction: 50 % loss flips the baseline between hold and
  // normal (measured 64-76 s against 13.06 s), so the test above can fail.
  core::Scenario s = paper(core::LawKind::kBaseline, 0.0);
  s.fallback = core::FallbackPolicy{3, 0, 10};
  const RunResult nominal = run(s, "");
  const RunResult lossy = run(s, "loss 50%");
  EXPECT_GT(ft(lossy), 2.0 * ft(nominal));
}

TEST(DefaultFallback, NoLossNoPredictionBitIdentical) {
  // Without loss every sample is of the current step: the prediction never applies,
  // and a delay alone (arrivals every step) does not trigger it either.
  for (const char* spec : {"", "delay 50ms"}) {
    core::Scenario a = paper(core::LawKind::kCoupled, 5.0), b = a;
    b.fallback.predict_horizon = 0;
    a.network.default_spec = b.network.default_spec = spec;
    if (std::string(spec).empty()) a.network.links["0->1"] = b.network.links["0->1"] = "delay 0ms";
    const RunResult ra = net_sim(a), rb = net_sim(b);
    EXPECT_EQ(ra.metrics.leader_iae, rb.metrics.leader_iae) << spec;
    EXPECT_EQ(ra.metrics.formation_time_s, rb.metrics.formation_time_s) << spec;
  }
}

TEST(DefaultFallback, AKilledNeighbourIsSilentWithinTheAliveLease) {
  // Robot 3 is cut off from robot 2 for good at t = 10 s (step 1000): the heartbeat
  // stops with the samples (netem::is_cut). The last heartbeat is step 999, so robot 2
  // is the tail from step 999 + alive_lease + 1 = 1010 on (alive_lease = 10 < 50 =
  // silent_after): 10 periods after the cut, every step to the end.
  core::Scenario s = chain6(core::LawKind::kCoupled, 1.0);
  s.duration = 20.0;
  s.network.windows.push_back({10.0, 1e9, {"3->2"}, "loss 100%"});
  const RunResult r = net_sim(s);
  // Tail steps: robot 6 never (it has no follower: normal mode), robot 2 from 1010 to
  // 1999 = 990 steps.
  EXPECT_EQ(r.tail_steps, 2000 - 1010);
  // With a longer lease the data bound (silent_after = 50) decides: 1000 - 1 + 51 = 1050.
  s.fallback.alive_lease = 100;
  EXPECT_EQ(net_sim(s).tail_steps, 2000 - 1050);
}

}  // namespace
}  // namespace cefc::sim
