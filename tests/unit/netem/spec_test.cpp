#include "netem/spec.hpp"

#include <gtest/gtest.h>

#include <climits>
#include <cmath>
#include <stdexcept>
#include <string>

namespace cefc::netem {
namespace {

std::uint32_t pct(double percent) {
  return static_cast<std::uint32_t>(std::rint(percent / 100.0 * UINT32_MAX));
}

std::string error_of(const std::string& text) {
  try {
    parse_spec(text);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "<no error>";
}

TEST(Spec, EmptyIsIdentity) {
  EXPECT_TRUE(parse_spec("").is_identity());
  EXPECT_TRUE(parse_spec("   \t ").is_identity());
  EXPECT_TRUE(parse_spec("limit 50").is_identity());
  EXPECT_EQ(parse_spec("").limit, 1000u);  // tc's default
  EXPECT_FALSE(parse_spec("delay 1ms").is_identity());
  EXPECT_FALSE(parse_spec("loss gemodel 1%").is_identity());
}

TEST(Spec, TimeUnitsAsTcGetTime) {
  EXPECT_EQ(parse_spec("delay 50ms").latency_ns, 50'000'000);
  EXPECT_EQ(parse_spec("delay 50msec").latency_ns, 50'000'000);
  EXPECT_EQ(parse_spec("delay 50MSECS").latency_ns, 50'000'000);
  EXPECT_EQ(parse_spec("delay 1.5s").latency_ns, 1'500'000'000);
  EXPECT_EQ(parse_spec("delay 2sec").latency_ns, 2'000'000'000);
  EXPECT_EQ(parse_spec("delay 10us").latency_ns, 10'000);
  EXPECT_EQ(parse_spec("delay 10usec").latency_ns, 10'000);
  // A bare number is microseconds, and tc truncates to whole microseconds.
  EXPECT_EQ(parse_spec("delay 100").latency_ns, 100'000);
  EXPECT_EQ(parse_spec("delay 1.9us").latency_ns, 1'000);
  EXPECT_EQ(parse_spec("latency 3ms").latency_ns, 3'000'000);
}

TEST(Spec, DelayJitterCorrelationDistribution) {
  const Spec s = parse_spec("delay 50ms 10ms 25% distribution normal");
  EXPECT_EQ(s.latency_ns, 50'000'000);
  EXPECT_EQ(s.jitter_ns, 10'000'000);
  EXPECT_EQ(s.delay_corr, pct(25));
  EXPECT_EQ(s.distribution, Distribution::kNormal);
  EXPECT_EQ(parse_spec("delay 5ms 1ms").distribution, Distribution::kUniform);
  EXPECT_EQ(parse_spec("delay 5ms 1ms distribution pareto").distribution, Distribution::kPareto);
  EXPECT_EQ(parse_spec("delay 5ms 1ms distribution paretonormal").distribution,
            Distribution::kParetoNormal);
  EXPECT_EQ(parse_spec("delay 5ms 1ms distribution uniform").distribution,
            Distribution::kUniform);
  // The kernel's tabledist takes a 32-bit signed sigma in ns.
  EXPECT_EQ(parse_spec("delay 5s 3s").jitter_ns, INT32_MAX);
}

TEST(Spec, PercentagesAsTc) {
  // rint(p * UINT32_MAX); a bare number is a percentage too (tc's parse_percent).
  EXPECT_EQ(parse_spec("loss 10%").loss, 429496730u);
  EXPECT_EQ(parse_spec("loss 10").loss, 429496730u);
  EXPECT_EQ(parse_spec("loss 0.5%").loss, pct(0.5));
  EXPECT_EQ(parse_spec("loss 100%").loss, UINT32_MAX);
  EXPECT_EQ(parse_spec("loss 0%").loss, 0u);
  EXPECT_EQ(probability_to_u32(0.1), 429496730u);
  EXPECT_NEAR(u32_to_probability(pct(10)), 0.1, 1e-9);  // 32-bit resolution
}

TEST(Spec, RandomLossForms) {
  Spec s = parse_spec("loss random 1% 25%");
  EXPECT_EQ(s.loss_model, LossModel::kRandom);
  EXPECT_EQ(s.loss, pct(1));
  EXPECT_EQ(s.loss_corr, pct(25));
  s = parse_spec("loss 3% 10%");
  EXPECT_EQ(s.loss, pct(3));
  EXPECT_EQ(s.loss_corr, pct(10));
  EXPECT_EQ(parse_spec("drop 2%").loss, pct(2));
}

TEST(Spec, FourStateDefaultsAndFullForm) {
  Spec s = parse_spec("loss state 5%");
  EXPECT_EQ(s.loss_model, LossModel::kFourState);
  EXPECT_EQ(s.four_state.p13, pct(5));
  EXPECT_EQ(s.four_state.p31, pct(95));  // 1 - p13
  EXPECT_EQ(s.four_state.p32, 0u);
  EXPECT_EQ(s.four_state.p23, UINT32_MAX);
  EXPECT_EQ(s.four_state.p14, 0u);
  s = parse_spec("loss state 1% 30% 10% 40% 0.5%");
  EXPECT_EQ(s.four_state.p13, pct(1));
  EXPECT_EQ(s.four_state.p31, pct(30));
  EXPECT_EQ(s.four_state.p32, pct(10));
  EXPECT_EQ(s.four_state.p23, pct(40));
  EXPECT_EQ(s.four_state.p14, pct(0.5));
}

TEST(Spec, GilbertElliottDefaultsAndFullForm) {
  Spec s = parse_spec("loss gemodel 1%");
  EXPECT_EQ(s.loss_model, LossModel::kGilbertElliott);
  EXPECT_EQ(s.gilbert_elliott.p, pct(1));
  EXPECT_EQ(s.gilbert_elliott.r, pct(99));  // 1 - p
  EXPECT_EQ(s.gilbert_elliott.h, 0u);       // tc's 1-h = 100 %
  EXPECT_EQ(s.gilbert_elliott.k1, 0u);
  s = parse_spec("loss gemodel 1% 10% 70% 0.1%");
  EXPECT_EQ(s.gilbert_elliott.r, pct(10));
  EXPECT_EQ(s.gilbert_elliott.h, UINT32_MAX - pct(70));  // tc sends h, the user gives 1-h
  EXPECT_EQ(s.gilbert_elliott.k1, pct(0.1));
}

TEST(Spec, DuplicateReorderGapCorrupt) {
  Spec s = parse_spec("delay 10ms duplicate 1% 10% reorder 25% 50% corrupt 0.1%");
  EXPECT_EQ(s.duplicate, pct(1));
  EXPECT_EQ(s.dup_corr, pct(10));
  EXPECT_EQ(s.reorder, pct(25));
  EXPECT_EQ(s.reorder_corr, pct(50));
  EXPECT_EQ(s.gap, 1u);  // tc's default when reorder is given
  EXPECT_EQ(s.corrupt, pct(0.1));
  EXPECT_EQ(parse_spec("delay 10ms reorder 25% gap 5").gap, 5u);
  EXPECT_EQ(parse_spec("gap 5 delay 10ms reorder 25%").gap, 5u);  // gap is a keyword anywhere
}

TEST(Spec, RateUnitsAsTc) {
  EXPECT_EQ(parse_spec("rate 1mbit").rate_bytes_per_s, 125'000u);
  EXPECT_EQ(parse_spec("rate 1Mbit").rate_bytes_per_s, 125'000u);  // case-insensitive
  EXPECT_EQ(parse_spec("rate 8000").rate_bytes_per_s, 1'000u);     // bare = bit/s
  EXPECT_EQ(parse_spec("rate 800bit").rate_bytes_per_s, 100u);
  EXPECT_EQ(parse_spec("rate 100kbit").rate_bytes_per_s, 12'500u);
  EXPECT_EQ(parse_spec("rate 100kbps").rate_bytes_per_s, 100'000u);  // bps = bytes/s
  EXPECT_EQ(parse_spec("rate 2bps").rate_bytes_per_s, 2u);
  EXPECT_EQ(parse_spec("rate 1gbit").rate_bytes_per_s, 125'000'000u);
  EXPECT_EQ(parse_spec("rate 1kibit").rate_bytes_per_s, 128u);
  EXPECT_EQ(parse_spec("rate 1mibps").rate_bytes_per_s, 1'048'576u);
  const Spec s = parse_spec("rate 1mbit -10 100 5");
  EXPECT_EQ(s.packet_overhead, -10);
  EXPECT_EQ(s.cell_size, 100u);
  EXPECT_EQ(s.cell_overhead, 5);
}

TEST(Spec, LimitAndEcn) {
  EXPECT_EQ(parse_spec("limit 50").limit, 50u);
  EXPECT_TRUE(parse_spec("loss 1% ecn").ecn);
}

TEST(Spec, BadSpecsNameTheToken) {
  EXPECT_EQ(error_of("delay 50xs"),
            "netem spec \"delay 50xs\": token 2 \"50xs\": expected a time such as 50ms");
  EXPECT_EQ(error_of("delay"),
            "netem spec \"delay\": token 2 (end of spec): expected a time such as 50ms");
  EXPECT_EQ(error_of("delay 10ms bogus"),
            "netem spec \"delay 10ms bogus\": token 3 \"bogus\": expected a netem keyword "
            "(delay, distribution, loss, duplicate, reorder, gap, corrupt, ecn, rate, limit)");
  EXPECT_EQ(error_of("loss 150%"),
            "netem spec \"loss 150%\": token 2 \"150%\": expected a probability such as 1% "
            "between 0% and 100%");
  EXPECT_EQ(error_of("loss foo"),
            "netem spec \"loss foo\": token 2 \"foo\": expected random, state, gemodel or a "
            "probability such as 1%");
  EXPECT_EQ(error_of("loss 1% loss 2%"),
            "netem spec \"loss 1% loss 2%\": token 3 \"loss\": given twice");
  EXPECT_EQ(error_of("delay 1ms 1ms distribution cauchy"),
            "netem spec \"delay 1ms 1ms distribution cauchy\": token 5 \"cauchy\": expected a "
            "distribution: uniform, normal, pareto, paretonormal");
  EXPECT_EQ(error_of("reorder 5%"),
            "netem spec \"reorder 5%\": token 1 \"reorder\": reordering not possible without "
            "specifying some delay");
  EXPECT_EQ(error_of("delay 1ms gap 5"),
            "netem spec \"delay 1ms gap 5\": token 3 \"gap\": gap specified without reorder "
            "probability");
  EXPECT_EQ(error_of("delay 10ms distribution normal"),
            "netem spec \"delay 10ms distribution normal\": token 3 \"distribution\": "
            "distribution specified but no latency and jitter values");
  EXPECT_EQ(error_of("ecn"), "netem spec \"ecn\": token 1 \"ecn\": ecn requested without loss model");
  EXPECT_EQ(error_of("rate 1mbitx"),
            "netem spec \"rate 1mbitx\": token 2 \"1mbitx\": expected a rate such as 1mbit");
  EXPECT_EQ(error_of("rate 0bit"),
            "netem spec \"rate 0bit\": token 2 \"0bit\": expected a rate of at least 8bit (1 "
            "byte/s)");
  EXPECT_EQ(error_of("limit -1"),
            "netem spec \"limit -1\": token 2 \"-1\": expected a packet count such as 1000");
  EXPECT_EQ(error_of("delay -5ms"),
            "netem spec \"delay -5ms\": token 2 \"-5ms\": expected a time such as 50ms");
  EXPECT_EQ(error_of("delay 10ms 5ms 2x"),
            "netem spec \"delay 10ms 5ms 2x\": token 4 \"2x\": expected a correlation such as 25%");
  EXPECT_EQ(error_of("loss gemodel"),
            "netem spec \"loss gemodel\": token 3 (end of spec): expected a probability p such "
            "as 1%");
  for (const char* bad : {"delay 50xs", "loss 1% loss 2%", "reorder 5%", "rate x"})
    EXPECT_EQ(error_of(bad).find('\n'), std::string::npos) << bad;
}

}  // namespace
}  // namespace cefc::netem
