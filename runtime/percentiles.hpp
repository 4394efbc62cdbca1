// Latency statistics of the realtime processes [ns in, us out].
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace cefc::runtime {

/// Nearest-rank percentiles of latencies [ns], in [us] (all 0 when there are none).
struct LatencyPercentiles {
  std::size_t samples = 0;
  double p50_us = 0.0, p90_us = 0.0, p99_us = 0.0, max_us = 0.0;
};
LatencyPercentiles percentiles_us(std::vector<std::int64_t> ns);

/// ddsperf's way of stating a tail, for a like-for-like comparison: latency samples
/// ns[j] taken at times t_ns[j] (ascending, same size) are grouped into whole seconds
/// from the first sample; the first second is dropped (start-up, as the bench drops
/// ddsperf's first line); each second's nearest-rank p99 [us]; their median (the lower
/// one of an even count). `seconds` = the seconds that entered; all 0 when none.
struct PerSecondTail {
  std::size_t seconds = 0;
  double p99_median_us = 0.0;
};
PerSecondTail per_second_p99_median_us(const std::vector<std::int64_t>& t_ns,
                                       const std::vector<std::int64_t>& ns);

}  // namespace cefc::runtime
