#include "runtime/latency_histogram.hpp"

#include <algorithm>
#include <bit>
#include <cmath>

namespace cefc::runtime {

std::size_t LatencyHistogram::bucket_of(std::int64_t ns) {
  constexpr std::uint64_t kSub = 1u << kSubBits;
  const auto v = static_cast<std::uint64_t>(std::max<std::int64_t>(ns, 0));
  if (v < kSub) return static_cast<std::size_t>(v);
  const int e = static_cast<int>(std::bit_width(v)) - 1;  // floor(log2 v) >= kSubBits
  if (e > kMaxExponent) return kBuckets - 1;
  const std::uint64_t mantissa = (v >> (e - kSubBits)) - kSub;  // [0, 64)
  return static_cast<std::size_t>(kSub + static_cast<std::uint64_t>(e - kSubBits) * kSub + mantissa);
}

std::int64_t LatencyHistogram::bucket_upper_ns(std::size_t b) {
  constexpr std::uint64_t kSub = 1u << kSubBits;
  if (b < kSub) return static_cast<std::int64_t>(b);
  const std::uint64_t e = (b - kSub) / kSub + kSubBits;
  const std::uint64_t m = (b - kSub) % kSub + kSub;
  return static_cast<std::int64_t>(((m + 1) << (e - kSubBits)) - 1);
}

void LatencyHistogram::add(std::int64_t ns) {
  ++counts_[bucket_of(ns)];
  ++count_;
  max_ = std::max(max_, std::max<std::int64_t>(ns, 0));
}

void LatencyHistogram::clear() {
  counts_.fill(0);
  count_ = 0;
  max_ = 0;
}

std::int64_t LatencyHistogram::percentile_ns(double q) const {
  if (count_ == 0) return 0;
  return at_rank_ns(std::max<std::uint64_t>(
      1, static_cast<std::uint64_t>(std::ceil(q * static_cast<double>(count_)))));
}

std::int64_t LatencyHistogram::at_rank_ns(std::uint64_t rank) const {
  if (count_ == 0) return 0;
  std::uint64_t seen = 0;
  for (std::size_t b = 0; b < kBuckets; ++b) {
    seen += counts_[b];
    if (seen >= rank) return std::min(bucket_upper_ns(b), max_);
  }
  return max_;
}

LatencyPercentiles LatencyHistogram::percentiles() const {
  LatencyPercentiles r;
  r.samples = static_cast<std::size_t>(count_);
  if (count_ == 0) return r;
  r.p50_us = 1e-3 * static_cast<double>(percentile_ns(0.50));
  r.p90_us = 1e-3 * static_cast<double>(percentile_ns(0.90));
  r.p99_us = 1e-3 * static_cast<double>(percentile_ns(0.99));
  r.max_us = 1e-3 * static_cast<double>(max_);
  return r;
}

void PerSecondTailHistogram::add(std::int64_t t_ns, std::int64_t ns) {
  if (first_ns_ < 0) first_ns_ = t_ns;
  const std::int64_t s = (t_ns - first_ns_) / 1000000000LL;
  if (s != current_) {
    if (current_ >= 1 && second_.count() > 0) p99s_.add(second_.percentile_ns(0.99));
    second_.clear();
    current_ = s;
  }
  second_.add(ns);
}

PerSecondTail PerSecondTailHistogram::result() const {
  LatencyHistogram all = p99s_;
  if (current_ >= 1 && second_.count() > 0) all.add(second_.percentile_ns(0.99));
  PerSecondTail r;
  r.seconds = static_cast<std::size_t>(all.count());
  if (r.seconds == 0) return r;
  // The lower median of an even count, as per_second_p99_median_us.
  r.p99_median_us = 1e-3 * static_cast<double>(all.at_rank_ns((all.count() + 1) / 2));
  return r;
}

}  // namespace cefc::runtime
