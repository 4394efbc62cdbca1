// runtime/latency_histogram.hpp: bucket layout, nearest-rank percentiles within 1/64
// above the exact value, bounded memory, and ddsperf's per-second tail. Hand-checked.
#include "runtime/latency_histogram.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <random>
#include <vector>

#include "runtime/percentiles.hpp"

namespace cefc::runtime {
namespace {

TEST(LatencyHistogram, BucketLayoutIsExactBelow64AndLogLinearAbove) {
  EXPECT_EQ(LatencyHistogram::bucket_of(0), 0u);
  EXPECT_EQ(LatencyHistogram::bucket_of(63), 63u);
  // 64 = 2^6: e = 6, mantissa 64 - 64 = 0 -> bucket 64, holding [64, 64] (width 1).
  EXPECT_EQ(LatencyHistogram::bucket_of(64), 64u);
  EXPECT_EQ(LatencyHistogram::bucket_upper_ns(64), 64);
  // 128 = 2^7: e = 7, width 2, mantissa (128 >> 1) - 64 = 0 -> 64 + 64 + 0 = 128;
  // 129 shares it ([128, 129]).
  EXPECT_EQ(LatencyHistogram::bucket_of(128), 128u);
  EXPECT_EQ(LatencyHistogram::bucket_of(129), 128u);
  EXPECT_EQ(LatencyHistogram::bucket_upper_ns(128), 129);
  // 1000 ns: e = 9 (512), width 8, mantissa (1000 >> 3) - 64 = 61 -> 64 + 3*64 + 61 = 317,
  // holding [1000, 1007].
  EXPECT_EQ(LatencyHistogram::bucket_of(1000), 317u);
  EXPECT_EQ(LatencyHistogram::bucket_upper_ns(317), 1007);
  EXPECT_EQ(LatencyHistogram::bucket_of(-5), 0u);
  EXPECT_EQ(LatencyHistogram::bucket_of(INT64_MAX), LatencyHistogram::kBuckets - 1);
}

TEST(LatencyHistogram, PercentilesAreNearestRankWithinOneSixtyFourthAbove) {
  std::mt19937_64 rng(7);
  std::lognormal_distribution<double> d(11.0, 1.0);  // median about 60 us
  std::vector<std::int64_t> ns;
  LatencyHistogram h;
  for (int i = 0; i < 20000; ++i) {
    const auto v = static_cast<std::int64_t>(d(rng));
    ns.push_back(v);
    h.add(v);
  }
  const LatencyPercentiles exact = percentiles_us(ns);
  const LatencyPercentiles approx = h.percentiles();
  EXPECT_EQ(approx.samples, 20000u);
  for (const auto& [e, a] : {std::pair{exact.p50_us, approx.p50_us}, {exact.p90_us, approx.p90_us},
                             {exact.p99_us, approx.p99_us}}) {
    EXPECT_GE(a, e);
    EXPECT_LE(a, e * (1.0 + 1.0 / 64.0) + 1e-3);
  }
  EXPECT_DOUBLE_EQ(approx.max_us, exact.max_us);
}

TEST(LatencyHistogram, SmallSetsAreExact) {
  // 1, 2, ..., 10 us: p50 = rank 5 = 5 us, p90 = rank 9, p99 = rank 10. Values of whole
  // microseconds are not bucket bounds, so the bucket upper bound is reported, clamped to max.
  LatencyHistogram h;
  for (int i = 1; i <= 10; ++i) h.add(1000 * i);
  EXPECT_NEAR(h.percentiles().p50_us, 5.0, 5.0 / 64);
  EXPECT_NEAR(h.percentiles().p90_us, 9.0, 9.0 / 64);
  EXPECT_DOUBLE_EQ(h.percentiles().p99_us, 10.0);  // clamped to the max
  LatencyHistogram e;
  EXPECT_EQ(e.percentiles().samples, 0u);
  EXPECT_EQ(e.percentile_ns(0.5), 0);
}

TEST(PerSecondTailHistogram, MatchesTheVectorStatistic) {
  // Seconds 0..4, second s has 100 samples of (s + 1) * 10 us plus one outlier of 1 ms:
  // second 0 dropped; p99 of seconds 1..4 = rank 100 of 101 = (s + 1) * 10 us;
  // lower median of {20, 30, 40, 50} = 30 us.
  std::vector<std::int64_t> t, ns;
  PerSecondTailHistogram h;
  for (int s = 0; s < 5; ++s) {
    for (int j = 0; j <= 100; ++j) {
      const std::int64_t at = s * 1000000000LL + j * 1000000LL;
      const std::int64_t v = j == 100 ? 1000000 : (s + 1) * 10000;
      t.push_back(at);
      ns.push_back(v);
      h.add(at, v);
    }
  }
  const PerSecondTail exact = per_second_p99_median_us(t, ns);
  const PerSecondTail approx = h.result();
  EXPECT_EQ(exact.seconds, 4u);
  EXPECT_EQ(approx.seconds, 4u);
  EXPECT_DOUBLE_EQ(exact.p99_median_us, 30.0);
  EXPECT_NEAR(approx.p99_median_us, 30.0, 30.0 / 64);
  EXPECT_EQ(PerSecondTailHistogram{}.result().seconds, 0u);
}

TEST(LatencyHistogram, SizeDoesNotDependOnTheSamples) {
  // The whole state is a fixed array: a million samples take no more memory than one.
  static_assert(sizeof(LatencyHistogram) < 20000);
  LatencyHistogram h;
  for (int i = 0; i < 1000000; ++i) h.add(i);
  EXPECT_EQ(h.count(), 1000000u);
  EXPECT_EQ(h.max_ns(), 999999);
}

}  // namespace
}  // namespace cefc::runtime
