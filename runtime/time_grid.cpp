#include "runtime/time_grid.hpp"

#include <cmath>

namespace cefc::runtime {

std::chrono::nanoseconds period_from_hz(double hz) {
  return std::chrono::nanoseconds(static_cast<std::int64_t>(std::llround(1e9 / hz)));
}

void add_ns(timespec& t, std::int64_t ns) {
  const std::int64_t total = t.tv_nsec + ns;
  t.tv_sec += static_cast<time_t>(total / 1000000000LL);
  t.tv_nsec = static_cast<long>(total % 1000000000LL);
}

std::int64_t to_ns(const timespec& t) {
  return static_cast<std::int64_t>(t.tv_sec) * 1000000000LL + t.tv_nsec;
}

std::int64_t monotonic_now_ns() {
  timespec now{};
  clock_gettime(CLOCK_MONOTONIC, &now);
  return to_ns(now);
}

std::int64_t late_ns(const timespec& t) { return monotonic_now_ns() - to_ns(t); }

}  // namespace cefc::runtime
