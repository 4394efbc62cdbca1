// The sample-level network in the simulator (sim/netem_network.hpp): a perfect network
// changes nothing, a dead follower link turns the coupled law into the baseline, delays
// count in whole steps, seeds reproduce, counters add up.
#include <gtest/gtest.h>

#include <cstring>
#include <vector>

#include "core/presets.hpp"
#include "sim/netem_network.hpp"
#include "sim/simulator.hpp"

namespace cefc::sim {
namespace {

core::Scenario scenario(core::LawKind kind, int n = 2) {
  core::Scenario s;
  s.law.kind = kind;
  s.duration = 40.0;
  s.record_every = 1;
  if (n != 2) {  // a straight chain of n followers on the paper's 4 m spacing
    core::paper_chain(s, n);
  }
  return s;
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// Every recorded position and applied velocity.
struct Recorder : StepSink {
  std::vector<double> values;
  void on_step(const StepView& s) override {
    for (int i = 0; i <= s.n; ++i) {
      values.insert(values.end(), {s.poses[i].x, s.poses[i].y, s.v_applied[i].x(), s.v_applied[i].y()});
    }
  }
};

std::vector<double> trajectory(const core::Scenario& s, SampleNetwork* net) {
  Recorder r;
  Simulator(s).run(&r, net);
  return r.values;
}

void expect_bit_identical(const std::vector<double>& a, const std::vector<double>& b) {
  ASSERT_EQ(a.size(), b.size());
  size_t differ = 0;
  for (size_t j = 0; j < a.size(); ++j) differ += same_bits(a[j], b[j]) ? 0 : 1;
  EXPECT_EQ(differ, 0u) << "of " << a.size() << " values";
}

TEST(NetemSampleNetwork, EmptyNetworkIsBitIdenticalToNoNetwork) {
  for (auto kind : {core::LawKind::kBaseline, core::LawKind::kCoupled, core::LawKind::kAdaptive}) {
    const core::Scenario s = scenario(kind, 4);
    EXPECT_EQ(make_sample_network(s), nullptr);  // cefc sim takes the plain path
    NetemSampleNetwork net(s);                   // and the networked path agrees with it
    expect_bit_identical(trajectory(s, &net), trajectory(s, nullptr));
    for (const auto& [key, c] : net.counters()) {
      EXPECT_EQ(c.dropped, 0u) << key;
      EXPECT_EQ(c.delivered, c.sent) << key;
    }
  }
}

TEST(NetemSampleNetwork, DeadFollowerLinksGiveTheBaselineLaw) {
  // Every i+1 -> i link loses everything: each robot acts as the tail (eq. 13), which is
  // the baseline law (eq. 19), so the coupled run equals the baseline run bit for bit.
  for (int n : {2, 6}) {
    core::Scenario coupled = scenario(core::LawKind::kCoupled, n);
    coupled.law.q = 5.0;
    for (int i = 1; i < n; ++i) coupled.network.links[std::to_string(i + 1) + "->" + std::to_string(i)] = "loss 100%";
    auto net = make_sample_network(coupled);
    ASSERT_NE(net, nullptr);
    const core::Scenario baseline = scenario(core::LawKind::kBaseline, n);
    expect_bit_identical(trajectory(coupled, net.get()), trajectory(baseline, nullptr));
    const auto c = net->counters();
    EXPECT_EQ(c.at("2->1").delivered, 0u);
    EXPECT_EQ(c.at("2->1").sent, static_cast<std::uint64_t>(coupled.steps()));
  }
}

// Wraps a network and records how old each returned sample is.
struct AgeSpy : SampleNetwork {
  SampleNetwork* inner;
  std::vector<std::int64_t> ages, arrival_lag;
  explicit AgeSpy(SampleNetwork* n) : inner(n) {}
  core::HeldSample deliver(int from, int to, std::int64_t k, const core::HeldSample& pub) override {
    core::HeldSample h = inner->deliver(from, to, k, pub);
    ages.push_back(h.tick < 0 ? -1 : k - h.tick);
    arrival_lag.push_back(h.tick < 0 ? -1 : k - h.received);
    return h;
  }
};

TEST(NetemSampleNetwork, Delay50msAtDt10msGivesSamplesFiveStepsOld) {
  core::Scenario s = scenario(core::LawKind::kCoupled);
  s.network.default_spec = "delay 50ms";
  s.fallback.silent_after = 100;
  NetemSampleNetwork net(s);
  AgeSpy spy(&net);
  Simulator(s).run(nullptr, &spy);
  // 3 links into followers (0->1, 2->1, 1->2): 3 calls per step; steps 0..4 hold nothing.
  ASSERT_EQ(spy.ages.size(), 3u * static_cast<size_t>(s.steps()));
  for (size_t j = 0; j < spy.ages.size(); ++j) {
    const auto k = static_cast<std::int64_t>(j / 3);
    ASSERT_EQ(spy.ages[j], k < 5 ? -1 : 5) << "step " << k;
    ASSERT_EQ(spy.arrival_lag[j], k < 5 ? -1 : 0) << "step " << k;  // a fresh sample every step
  }
}

TEST(LinkReceiver, HoldsTheFreshestAndStampsItsArrival) {
  // delay 50ms 30ms (uniform [20, 80) ms): copies arrive 2..8 steps late and out of
  // order; the held tick never goes back and `received` is the step the held copy came.
  netem::NetworkConfig cfg;
  cfg.default_spec = "delay 50ms 30ms";
  cfg.seed = 3;
  netem::Network net(cfg, 1);
  LinkReceiver rx(net, 0, 1, 0.01);
  std::int64_t last_tick = -1, changes = 0;
  for (std::int64_t k = 0; k < 2000; ++k) {
    const core::HeldSample& h = rx.on_step(k, core::HeldSample{{double(k), 0.0}, {}, k, k, -1, {}});
    if (h.tick != last_tick) {
      ASSERT_GT(h.tick, last_tick);
      ASSERT_EQ(h.received, k);
      ++changes;
    }
    if (h.tick >= 0) {
      ASSERT_GE(k - h.tick, 2);
      ASSERT_LE(k - h.tick, 8);
      ASSERT_EQ(h.p.x(), double(h.tick));  // the sample published at h.tick
    }
    last_tick = h.tick;
  }
  EXPECT_GT(changes, 500);
}

TEST(NetemSampleNetwork, SameSeedSameRunOtherSeedOtherRun) {
  core::Scenario s = scenario(core::LawKind::kCoupled, 4);
  s.network.default_spec = "delay 60ms 20ms loss 10%";
  s.fallback.silent_after = 20;
  s.seed = 7;
  NetemSampleNetwork a(s), b(s);
  const auto ta = trajectory(s, &a);
  expect_bit_identical(ta, trajectory(s, &b));
  s.seed = 8;
  NetemSampleNetwork c(s);
  const auto tc = trajectory(s, &c);
  ASSERT_EQ(ta.size(), tc.size());
  size_t differ = 0;
  for (size_t j = 0; j < ta.size(); ++j) differ += same_bits(ta[j], tc[j]) ? 0 : 1;
  EXPECT_GT(differ, ta.size() / 2);
}

TEST(NetemSampleNetwork, CountersAddUp) {
  core::Scenario s = scenario(core::LawKind::kCoupled, 3);
  s.network.default_spec = "delay 30ms 10ms loss 10% duplicate 5% reorder 20%";
  s.network.links["2->1"] = "loss gemodel 5% 20%";
  s.network.windows.push_back({10.0, 15.0, {}, "loss 100%"});
  s.fallback.silent_after = 50;
  NetemSampleNetwork net(s);
  Simulator(s).run(nullptr, &net);
  const auto c = net.counters();
  ASSERT_EQ(c.size(), 5u);  // 0->1, 1->2, 2->1, 2->3, 3->2
  for (const auto& [key, x] : c) {
    EXPECT_EQ(x.sent, static_cast<std::uint64_t>(s.steps())) << key;
    EXPECT_EQ(x.delivered, x.sent + x.duplicated - x.dropped) << key;
    // the 5 s blackout alone drops 500 samples per link
    EXPECT_GE(x.dropped, 500u) << key;
  }
  EXPECT_GT(c.at("1->2").duplicated, 0u);
  EXPECT_GT(c.at("1->2").reordered, 0u);
}

TEST(NetemSampleNetwork, ExactReadingWithANetworkIsRejected) {
  core::Scenario s = scenario(core::LawKind::kCoupled);
  s.reading = core::Reading::kExact;
  EXPECT_EQ(make_sample_network(s), nullptr);
  s.network.default_spec = "loss 1%";
  EXPECT_THROW((void)make_sample_network(s), std::invalid_argument);
}

TEST(NetemSampleNetwork, BadSpecIsRejected) {
  core::Scenario s = scenario(core::LawKind::kCoupled);
  s.network.default_spec = "delay 50xs";
  EXPECT_THROW(NetemSampleNetwork{s}, std::invalid_argument);
}

}  // namespace
}  // namespace cefc::sim
