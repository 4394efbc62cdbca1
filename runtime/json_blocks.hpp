// JSON blocks the processes write into their reports (header-only: nlohmann-json is the
// programs' dependency): latency percentiles and the scheduling policy.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <vector>

#include "runtime/percentiles.hpp"
#include "runtime/scheduling.hpp"

namespace cefc::runtime {

/// Nearest-rank percentiles [us] of latencies [ns]: {samples} alone when there are none.
inline nlohmann::json percentiles_json(const LatencyPercentiles& p) {
  nlohmann::json j = {{"samples", p.samples}};
  if (p.samples == 0) return j;
  j["p50_us"] = p.p50_us;
  j["p90_us"] = p.p90_us;
  j["p99_us"] = p.p99_us;
  j["max_us"] = p.max_us;
  return j;
}

inline nlohmann::json percentiles_json(std::vector<std::int64_t> ns) {
  return percentiles_json(percentiles_us(std::move(ns)));
}

inline nlohmann::json scheduling_json(const FifoScheduling& s) {
  return {{"fifo_priority", s.requested}, {"applied", s.applied}, {"error", s.error}};
}

}  // namespace cefc::runtime
