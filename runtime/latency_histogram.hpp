// Latency statistics in bounded space, for processes that run for hours: a log-linear
// histogram of non-negative durations [ns] (HdrHistogram's layout, 64 sub-buckets per
// power of two), and ddsperf's per-second p99 tail built on it.
//
//   bucket of v: v < 64 -> v itself (exact); else with e = floor(log2 v) >= 6,
//   64 + 64 (e - 6) + (v >> (e - 6)) - 64, covering [m 2^(e-6), (m + 1) 2^(e-6)).
//   Values >= 2^kMaxExponent ns (about 18 min) go to the last bucket.
// A percentile is the nearest rank's bucket, reported as the bucket's upper bound minus
// 1 ns clamped to the largest value seen: at most 1/64 (1.6 %) above the exact
// nearest-rank value, never below it. Memory: kBuckets counters (18 kB), whatever the
// number of samples.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "runtime/percentiles.hpp"

namespace cefc::runtime {

class LatencyHistogram {
 public:
  static constexpr int kSubBits = 6;
  static constexpr int kMaxExponent = 40;
  static constexpr std::size_t kBuckets = (1u << kSubBits) * (kMaxExponent - kSubBits + 1);

  /// Adds one duration [ns]; negative values count as 0.
  void add(std::int64_t ns);
  void clear();
  std::uint64_t count() const { return count_; }
  std::int64_t max_ns() const { return max_; }
  /// Nearest-rank percentile q in (0, 1] [ns] (see the header); 0 when empty.
  std::int64_t percentile_ns(double q) const;
  /// The value of rank r in [1, count()] (1 = smallest) [ns], as percentile_ns reports it.
  std::int64_t at_rank_ns(std::uint64_t rank) const;
  /// p50, p90, p99 and max in [us], as percentiles_us gives them for a vector.
  LatencyPercentiles percentiles() const;

  static std::size_t bucket_of(std::int64_t ns);
  /// Largest value of bucket b [ns].
  static std::int64_t bucket_upper_ns(std::size_t b);

 private:
  std::array<std::uint64_t, kBuckets> counts_{};
  std::uint64_t count_ = 0;
  std::int64_t max_ = 0;
};

/// ddsperf's tail (percentiles.hpp per_second_p99_median_us) in bounded space: samples
/// are grouped into whole seconds from the first one, the first second is dropped, each
/// later second's p99 goes into a second histogram, whose median is the result.
class PerSecondTailHistogram {
 public:
  /// A sample `ns` taken at t_ns (non-decreasing).
  void add(std::int64_t t_ns, std::int64_t ns);
  /// The seconds that entered and the median of their p99s [us]; closes the current second.
  PerSecondTail result() const;

 private:
  LatencyHistogram second_;     // the current second's samples
  LatencyHistogram p99s_;       // one entry per closed second
  std::int64_t first_ns_ = -1;
  std::int64_t current_ = 0;    // index of the current second
};

}  // namespace cefc::runtime
