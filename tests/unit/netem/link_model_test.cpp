// Statistical tests of the link model: each runs a large seeded sample and checks the
// measured rate or moment against the model's exact value inside a 99.9 % interval
// computed here (Wilson for i.i.d. events, batch means for Markov/correlated ones).
#include "netem/link_model.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "netem/dist_tables.hpp"
#include "stats.hpp"

namespace cefc::netem {
namespace {

using test::batch_mean_interval;
using test::Interval;
using test::mean_interval;
using test::moments;
using test::var_interval;
using test::wilson;

constexpr std::uint64_t kSeed = 20240611;
constexpr int kN = 1'000'000;

// An event fires when the threshold is >= a uniform u32: probability (u + 1) / 2^32.
double fire_probability(std::uint32_t u) { return (static_cast<double>(u) + 1.0) / 4294967296.0; }

LinkModel model(const char* spec, int from = 1, int to = 2) {
  return LinkModel(parse_spec(spec), kSeed, from, to);
}

// Lost (1) or not (0) per packet, packets 1 ms apart.
std::vector<double> loss_sequence(LinkModel& m, int n = kN) {
  std::vector<double> lost(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) lost[static_cast<std::size_t>(i)] = m.decide(i * 1e-3, 100).dropped();
  return lost;
}

void report(const char* what, double measured, Interval ci) {
  std::printf("  %-44s measured %.6f  interval [%.6f, %.6f]\n", what, measured, ci.lo, ci.hi);
}

TEST(LinkModel, IdentityDeliversEverythingAtOnce) {
  LinkModel m = model("");
  for (int i = 0; i < 1000; ++i) {
    const Decision d = m.decide(i * 0.01, 100);
    ASSERT_EQ(d.size(), 1u);
    EXPECT_EQ(d[0].delay_s, 0.0);
    EXPECT_FALSE(d[0].delayed);
  }
  EXPECT_EQ(m.counters().delivered, 1000u);
}

TEST(LinkModel, RandomLossRate) {
  LinkModel m = model("loss 10%");
  const auto lost = loss_sequence(m);
  const double p = fire_probability(probability_to_u32(0.10));
  const Interval ci = wilson(static_cast<double>(m.counters().dropped), kN);
  report("loss 10%: loss fraction", static_cast<double>(m.counters().dropped) / kN, ci);
  EXPECT_TRUE(ci.contains(p)) << p;
  EXPECT_EQ(m.counters().sent, static_cast<std::uint64_t>(kN));
}

TEST(LinkModel, CorrelatedLossDriftsBelowTheNominalRate) {
  // With correlation c the kernel's draw is X_n = (1-c) U_n + c X_{n-1}: its stationary
  // law is sum_k (1-c) c^k U_k, not uniform, so P(loss) = P(X <= p) != p. Compute that
  // law by convolving the uniform terms on a grid and compare the measured rate.
  const double p = 0.10, c_nominal = 0.50;
  const double c = (static_cast<double>(probability_to_u32(c_nominal)) + 1.0) / 4294967296.0;
  const int grid = 1000000;
  const double h = 1.0 / grid;
  const auto at = [](std::vector<double>& v, int i) -> double& { return v[static_cast<std::size_t>(i)]; };
  std::vector<double> f(grid + 1, 0.0), cdf(grid + 2, 0.0);
  double w = 1.0 - c;  // weight of the newest term
  for (int i = 0; i <= grid; ++i) at(f, i) = (i * h < w) ? 1.0 / w : 0.0;
  while (w * c / h >= 8.0) {  // convolve with U[0, w c] while it spans >= 8 grid cells
    w *= c;
    for (int i = 0; i <= grid; ++i) at(cdf, i + 1) = at(cdf, i) + at(f, i) * h;
    const int shift = static_cast<int>(std::lround(w / h));
    for (int i = 0; i <= grid; ++i)
      at(f, i) = (at(cdf, i + 1) - at(cdf, std::max(0, i - shift) + 1)) / (shift * h);
  }
  // The remaining terms (total weight w c / (1 - c) < 16 cells) enter by their mean.
  const double tail_mean = 0.5 * w * c / (1.0 - c);
  double expected = 0.0;
  for (int i = 0; i * h <= p - tail_mean; ++i) expected += at(f, i) * h;

  LinkModel m = model("loss 10% 50%");
  const auto lost = loss_sequence(m);
  const Interval ci = batch_mean_interval(lost);
  const double measured = static_cast<double>(m.counters().dropped) / kN;
  report("loss 10% 50%: loss fraction (expect drift)", measured, ci);
  std::printf("  stationary P(X <= 0.1) = %.6f\n", expected);
  EXPECT_TRUE(ci.contains(expected)) << expected;
  EXPECT_LT(ci.hi, 0.08);  // the documented drift: well below the nominal 10 %
}

TEST(LinkModel, CorrelatedGeneratorMoments) {
  // get_crandom as a real AR(1): X_n = (1-c) U_n + c X_{n-1}, so lag-1 autocorrelation c,
  // mean 1/2 and variance (1-c) / (12 (1+c)) instead of 1/12.
  Xoshiro256ss rng(kSeed);
  CorrelatedRandom cr{probability_to_u32(0.5), rng.next_u32()};
  std::vector<double> x(kN);
  for (auto& v : x) v = cr.next(rng) / 4294967296.0;
  const auto s = moments(x);
  double lag = 0.0;
  for (int i = 1; i < kN; ++i)
    lag += (x[static_cast<std::size_t>(i)] - s.mean) * (x[static_cast<std::size_t>(i) - 1] - s.mean);
  lag /= (kN - 1) * s.var;
  std::printf("  corr 50%%: lag-1 %.4f, var %.6f (expect %.6f)\n", lag, s.var, 0.5 / (12 * 1.5));
  EXPECT_NEAR(lag, 0.5, 0.005);
  EXPECT_NEAR(s.mean, 0.5, 0.002);
  EXPECT_NEAR(s.var, 0.5 / (12 * 1.5), 0.0005);
}

TEST(LinkModel, DelayCorrelationBarelyCorrelatesDelays) {
  // The kernel reduces the correlated draw modulo 2 sigma (uniform) or the table size,
  // which keeps only its low bits: "delay 50ms 10ms 50%" delays are almost uncorrelated
  // and keep the uniform spread. Kept as the kernel does it (documented in README.md).
  LinkModel m = model("delay 50ms 10ms 50%");
  std::vector<double> d(kN);
  for (int i = 0; i < kN; ++i) d[static_cast<std::size_t>(i)] = m.decide(i * 1.0, 100)[0].delay_s;
  const auto s = moments(d);
  double lag = 0.0;
  for (int i = 1; i < kN; ++i)
    lag += (d[static_cast<std::size_t>(i)] - s.mean) * (d[static_cast<std::size_t>(i) - 1] - s.mean);
  lag /= (kN - 1) * s.var;
  std::printf("  delay 50ms 10ms 50%%: lag-1 corr %.4f, std %.4f ms\n", lag, std::sqrt(s.var) * 1e3);
  EXPECT_LT(std::abs(lag), 0.05);
  EXPECT_NEAR(std::sqrt(s.var), 0.010 / std::sqrt(3.0), 1e-4);
}

TEST(LinkModel, DuplicateRate) {
  LinkModel m = model("duplicate 5%");
  for (int i = 0; i < kN; ++i) m.decide(i * 1e-3, 100);
  const double p = fire_probability(probability_to_u32(0.05));
  const Interval ci = wilson(static_cast<double>(m.counters().duplicated), kN);
  report("duplicate 5%: duplicate fraction", static_cast<double>(m.counters().duplicated) / kN, ci);
  EXPECT_TRUE(ci.contains(p));
  EXPECT_EQ(m.counters().delivered, m.counters().sent + m.counters().duplicated);
}

TEST(LinkModel, DuplicateAndLossDecisionOrder) {
  // copies = 1 + dup - loss; the clone draws its own loss. With d = 10 %, l = 20 %:
  // E[delivered] = (1-d)(1-l) + d l + d (1-l) (1 + (1-l)) = 0.884.
  LinkModel m = model("duplicate 10% loss 20%");
  std::vector<double> delivered(kN);
  for (int i = 0; i < kN; ++i)
    delivered[static_cast<std::size_t>(i)] = static_cast<double>(m.decide(i * 1e-3, 100).size());
  const double d = fire_probability(probability_to_u32(0.10));
  const double l = fire_probability(probability_to_u32(0.20));
  const double expected = (1 - d) * (1 - l) + d * l + d * (1 - l) * (2 - l);
  const Interval ci = mean_interval(moments(delivered));
  report("dup 10% loss 20%: copies per packet", moments(delivered).mean, ci);
  EXPECT_TRUE(ci.contains(expected)) << expected;
  const auto& c = m.counters();
  EXPECT_EQ(c.delivered, c.sent + c.duplicated - c.dropped);
}

TEST(LinkModel, EcnMarksInsteadOfDropping) {
  LinkModel m = model("loss 50% ecn");
  for (int i = 0; i < 100000; ++i) ASSERT_EQ(m.decide(i * 1e-3, 100).size(), 1u);
  const Interval ci = wilson(static_cast<double>(m.counters().ce_marked), 100000);
  EXPECT_TRUE(ci.contains(fire_probability(probability_to_u32(0.5))));
  EXPECT_EQ(m.counters().dropped, 0u);
}

TEST(LinkModel, GilbertElliottBadFractionAndBurstLength) {
  // p = 1 %, r = 10 %, 1-h = 100 %, 1-k = 0: a packet is lost iff it starts in Bad.
  // Stationary Bad fraction p / (p + r); Bad sojourns are geometric with mean 1 / r.
  LinkModel m = model("loss gemodel 1% 10%");
  const auto lost = loss_sequence(m);
  const double p = static_cast<double>(probability_to_u32(0.01)) / 4294967296.0;
  const double r = static_cast<double>(probability_to_u32(0.10)) / 4294967296.0;
  const Interval ci = batch_mean_interval(lost);
  const double measured = static_cast<double>(m.counters().dropped) / kN;
  report("gemodel 1% 10%: loss = Bad fraction", measured, ci);
  EXPECT_TRUE(ci.contains(p / (p + r))) << p / (p + r);

  std::vector<double> bursts;
  double run = 0;
  for (double x : lost) {
    if (x > 0) ++run;
    else if (run > 0) bursts.push_back(run), run = 0;
  }
  const auto bs = moments(bursts);
  const Interval bci = mean_interval(bs);
  report("gemodel 1% 10%: mean loss burst [packets]", bs.mean, bci);
  EXPECT_TRUE(bci.contains(1.0 / r));
  // Geometric: variance (1 - r) / r^2.
  EXPECT_TRUE(var_interval(bs).contains((1 - r) / (r * r)));
}

TEST(LinkModel, GilbertElliottLossInBothStates) {
  // p = 5 %, r = 20 %, 1-h = 70 %, 1-k = 1 %: loss = piG (1-k) + piB (1-h).
  LinkModel m = model("loss gemodel 5% 20% 70% 1%");
  const auto lost = loss_sequence(m);
  const double p = 0.05, r = 0.20;
  const double pib = p / (p + r);
  const double expected = (1 - pib) * 0.01 + pib * 0.70;
  const Interval ci = batch_mean_interval(lost);
  report("gemodel 5% 20% 70% 1%: loss fraction", static_cast<double>(m.counters().dropped) / kN, ci);
  EXPECT_TRUE(ci.contains(expected)) << expected;
}

TEST(LinkModel, FourStateLossRate) {
  // loss state p13 p31 p32 p23 p14: the packet is lost when the chain moves into 3 or 4
  // (or stays in 3). Stationary law of the 4-state chain by power iteration.
  const double p13 = 0.01, p31 = 0.30, p32 = 0.10, p23 = 0.40, p14 = 0.005;
  double P[4][4] = {{1 - p13 - p14, 0, p13, p14},
                    {0, 1 - p23, p23, 0},
                    {p31, p32, 1 - p31 - p32, 0},
                    {1, 0, 0, 0}};
  double pi[4] = {1, 0, 0, 0};
  for (int it = 0; it < 20000; ++it) {
    double nx[4] = {0, 0, 0, 0};
    for (int a = 0; a < 4; ++a)
      for (int b = 0; b < 4; ++b) nx[b] += pi[a] * P[a][b];
    for (int a = 0; a < 4; ++a) pi[a] = nx[a];
  }
  const double expected = pi[2] + pi[3];
  std::printf("  4-state stationary loss pi3 + pi4 = %.6f\n", expected);
  LinkModel m = model("loss state 1% 30% 10% 40% 0.5%");
  const auto lost = loss_sequence(m);
  const Interval ci = batch_mean_interval(lost);
  report("state 1% 30% 10% 40% 0.5%: loss fraction", static_cast<double>(m.counters().dropped) / kN,
         ci);
  EXPECT_TRUE(ci.contains(expected)) << expected;

  // Isolated losses (state 4) last exactly one packet: with p13 = 0 every burst is 1.
  LinkModel iso = model("loss state 0% 0% 0% 0% 2%");
  const auto l2 = loss_sequence(iso, 200000);
  for (std::size_t i = 1; i < l2.size(); ++i) ASSERT_FALSE(l2[i] > 0 && l2[i - 1] > 0) << i;
  const Interval ci2 = batch_mean_interval(l2);
  EXPECT_TRUE(ci2.contains(0.02 / 1.02));  // pi4 = p14 / (1 + p14)
}

struct DelayCase {
  const char* spec;
  Distribution dist;
};

TEST(LinkModel, DelayMeanAndStdPerDistribution) {
  const double mu = 0.050, sigma = 0.010;
  for (DelayCase dc : {DelayCase{"delay 50ms 10ms", Distribution::kUniform},
                       DelayCase{"delay 50ms 10ms distribution normal", Distribution::kNormal},
                       DelayCase{"delay 50ms 10ms distribution pareto", Distribution::kPareto},
                       DelayCase{"delay 50ms 10ms distribution paretonormal",
                                 Distribution::kParetoNormal}}) {
    // Expected law: uniform on [mu - sigma, mu + sigma); with a table, mu + sigma t/8192
    // with t uniform over the 4096 entries (the table's actual mean and spread).
    double em = mu, ev = sigma * sigma / 3.0;
    const auto& t = distribution_table(dc.dist);
    if (!t.empty()) {
      double tm = 0.0, tv = 0.0;
      for (auto v : t) tm += v;
      tm /= static_cast<double>(t.size());
      for (auto v : t) tv += (v - tm) * (v - tm);
      tv /= static_cast<double>(t.size());
      em = mu + sigma * tm / 8192.0;
      ev = sigma * sigma * tv / (8192.0 * 8192.0);
    }
    LinkModel m = model(dc.spec);
    std::vector<double> d(kN);
    double lo = 1e9, hi = -1e9;
    for (int i = 0; i < kN; ++i) {
      const double x = m.decide(i * 1.0, 100)[0].delay_s;  // 1 s apart: no queueing
      d[static_cast<std::size_t>(i)] = x;
      lo = std::min(lo, x);
      hi = std::max(hi, x);
    }
    const auto s = moments(d);
    std::printf("  %-44s mean %.4f ms (exp %.4f)  std %.4f ms (exp %.4f)\n", dc.spec, s.mean * 1e3,
                em * 1e3, std::sqrt(s.var) * 1e3, std::sqrt(ev) * 1e3);
    // Rounding to whole ns adds at most 1 ns to the interval.
    Interval mi = mean_interval(s);
    EXPECT_TRUE(em >= mi.lo - 1e-9 && em <= mi.hi + 1e-9) << dc.spec;
    EXPECT_TRUE(var_interval(s).contains(ev)) << dc.spec;
    if (dc.dist == Distribution::kUniform) {
      EXPECT_GE(lo, mu - sigma);
      EXPECT_LT(hi, mu + sigma);
    }
  }
}

TEST(LinkModel, NegativeDelayIsSentNow) {
  // mu = 10 ms, sigma = 20 ms normal: table entries below -4096 give a negative delay.
  const auto& t = distribution_table(Distribution::kNormal);
  double neg = 0;
  for (auto v : t) neg += (0.010 + 0.020 * v / 8192.0 <= 0.0) ? 1 : 0;
  const double expected = neg / static_cast<double>(t.size());
  LinkModel m = model("delay 10ms 20ms distribution normal");
  int zero = 0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const Delivery d = m.decide(i * 1.0, 100)[0];
    ASSERT_GE(d.delay_s, 0.0);
    zero += d.delay_s == 0.0;
  }
  EXPECT_TRUE(wilson(zero, n).contains(expected)) << zero << " " << expected;
}

TEST(LinkModel, ReorderFractionGapOne) {
  LinkModel m = model("delay 10ms reorder 25%");
  for (int i = 0; i < kN; ++i) m.decide(i * 1e-3, 100);
  const double p = fire_probability(probability_to_u32(0.25));
  const Interval ci = wilson(static_cast<double>(m.counters().reordered), kN);
  report("delay 10ms reorder 25%: reordered fraction", static_cast<double>(m.counters().reordered) / kN,
         ci);
  EXPECT_TRUE(ci.contains(p));
}

TEST(LinkModel, ReorderFractionWithGap) {
  // gap 5: after a reorder 4 packets are always delayed, then each draws: cycles of
  // 4 + Geometric(p) packets with one reorder each -> fraction p / (1 + 4 p).
  LinkModel m = model("delay 10ms reorder 25% gap 5");
  std::vector<double> r(kN);
  for (int i = 0; i < kN; ++i) r[static_cast<std::size_t>(i)] = m.decide(i * 1e-3, 100)[0].reordered;
  const double p = fire_probability(probability_to_u32(0.25));
  const double expected = p / (1 + 4 * p);
  const Interval ci = batch_mean_interval(r);
  report("reorder 25% gap 5: reordered fraction", static_cast<double>(m.counters().reordered) / kN, ci);
  EXPECT_TRUE(ci.contains(expected)) << expected;
  // Reordered packets overtake: they are released before earlier delayed packets.
  LinkModel m2 = model("delay 10ms reorder 100% gap 3");
  std::vector<Delivery> d;
  for (int i = 0; i < 6; ++i) d.push_back(m2.decide(i * 1e-3, 100)[0]);
  EXPECT_FALSE(d[0].reordered);
  EXPECT_FALSE(d[1].reordered);
  EXPECT_TRUE(d[2].reordered);
  EXPECT_LT(d[2].release_s, d[0].release_s);
}

TEST(LinkModel, RateSpacing) {
  // 1000 B at 1 mbit = 125000 B/s: 8 ms each; back-to-back packets queue behind the last.
  LinkModel m = model("rate 1mbit");
  for (int i = 0; i < 100; ++i) {
    const Decision d = m.decide(0.0, 1000);
    ASSERT_EQ(d[0].release_ns, (i + 1) * 8'000'000LL);
  }
  // Overhead and cells: (1000 + 20) in 100-byte cells -> 11 cells of 105 B = 1155 B.
  LinkModel c = model("rate 1mbit 20 100 5");
  EXPECT_EQ(c.decide(0.0, 1000)[0].release_ns, 1155LL * 8'000);
  EXPECT_EQ(c.decide(0.0, 1000)[0].release_ns, 2 * 1155LL * 8'000);
  // With delay: send = max(now + delay, last send) + transmit.
  LinkModel dl = model("delay 50ms rate 1mbit");
  EXPECT_EQ(dl.decide(0.0, 1000)[0].release_ns, 58'000'000);
  EXPECT_EQ(dl.decide(0.001, 1000)[0].release_ns, 66'000'000);  // max(51, 58) + 8
  EXPECT_EQ(dl.decide(1.0, 1000)[0].release_ns, 1'058'000'000);  // queue drained
  // Sustained offered load above the rate: the delivered spacing is the transmit time.
  LinkModel s = model("rate 8mbit limit 100000");
  double last = 0.0;
  std::vector<double> gaps;
  for (int i = 0; i < 10000; ++i) {
    const Decision d = s.decide(i * 0.5e-3, 1500);  // offered 24 mbit
    if (i > 0) gaps.push_back(d[0].release_s - last);
    last = d[0].release_s;
  }
  for (double g : gaps) ASSERT_NEAR(g, 1.5e-3, 1e-12);
}

TEST(LinkModel, QueueLimitDrops) {
  LinkModel m = model("delay 1s limit 10");
  for (int i = 0; i < 20; ++i) m.decide(0.0, 100);
  EXPECT_EQ(m.counters().delivered, 10u);
  EXPECT_EQ(m.counters().dropped, 10u);
  EXPECT_EQ(m.counters().limit_drops, 10u);
  // Once released, they have left the queue.
  EXPECT_EQ(m.decide(1.0, 100).size(), 1u);
}

TEST(LinkModel, Reproducibility) {
  const Spec s = parse_spec(
      "delay 20ms 5ms 25% distribution normal loss gemodel 2% 30% duplicate 3% reorder 10% 20%");
  auto run = [&](std::uint64_t seed, int from, int to) {
    LinkModel m(s, seed, from, to);
    std::vector<std::int64_t> out;
    for (int i = 0; i < 20000; ++i) {
      const Decision d = m.decide(i * 1e-3, 200);
      out.push_back(static_cast<std::int64_t>(d.size()));
      for (const auto& x : d) out.push_back(x.release_ns * 4 + x.reordered * 2 + x.duplicated);
    }
    return out;
  };
  const auto a = run(7, 2, 1);
  EXPECT_EQ(a, run(7, 2, 1));
  EXPECT_NE(a, run(7, 1, 2));  // the reverse direction has its own stream
  EXPECT_NE(a, run(7, 3, 2));
  EXPECT_NE(a, run(8, 2, 1));
}

TEST(LinkModel, SetSpecKeepsQueueAndCounters) {
  LinkModel m = model("delay 100ms");
  m.decide(0.0, 100);
  m.set_spec(parse_spec("delay 1ms rate 1mbit"));
  // The 100 ms packet is still queued: the rate path queues behind it.
  EXPECT_EQ(m.decide(0.0, 1000)[0].release_ns, 108'000'000);
  EXPECT_EQ(m.counters().sent, 2u);
}

}  // namespace
}  // namespace cefc::netem
