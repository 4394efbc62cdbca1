#include "runtime/percentiles.hpp"

#include <algorithm>
#include <cmath>

namespace cefc::runtime {

LatencyPercentiles percentiles_us(std::vector<std::int64_t> ns) {
  LatencyPercentiles r;
  r.samples = ns.size();
  if (ns.empty()) return r;
  std::sort(ns.begin(), ns.end());
  const auto at = [&](double q) {
    const auto idx = static_cast<std::size_t>(std::ceil(q * static_cast<double>(ns.size()))) - 1;
    return 1e-3 * static_cast<double>(ns[std::min(idx, ns.size() - 1)]);
  };
  r.p50_us = at(0.50);
  r.p90_us = at(0.90);
  r.p99_us = at(0.99);
  r.max_us = 1e-3 * static_cast<double>(ns.back());
  return r;
}

PerSecondTail per_second_p99_median_us(const std::vector<std::int64_t>& t_ns,
                                       const std::vector<std::int64_t>& ns) {
  PerSecondTail r;
  if (t_ns.empty() || t_ns.size() != ns.size()) return r;
  std::vector<double> p99s;
  std::vector<std::int64_t> second;
  std::int64_t current = 0;
  const auto close = [&] {
    if (current >= 1 && !second.empty()) p99s.push_back(percentiles_us(second).p99_us);
    second.clear();
  };
  for (std::size_t j = 0; j < ns.size(); ++j) {
    const std::int64_t s = (t_ns[j] - t_ns.front()) / 1000000000LL;
    if (s != current) {
      close();
      current = s;
    }
    second.push_back(ns[j]);
  }
  close();
  if (p99s.empty()) return r;
  std::sort(p99s.begin(), p99s.end());
  r.seconds = p99s.size();
  r.p99_median_us = p99s[(p99s.size() + 1) / 2 - 1];
  return r;
}

}  // namespace cefc::runtime
