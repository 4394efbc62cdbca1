#include "agent/transport.hpp"

#include <time.h>

#include <cerrno>

namespace cefc::agent {

std::int64_t MonotonicClock::now_ns() const {
  timespec t{};
  clock_gettime(CLOCK_MONOTONIC, &t);
  return static_cast<std::int64_t>(t.tv_sec) * 1000000000 + t.tv_nsec;
}

void MonotonicClock::sleep_until(std::int64_t t_ns) {
  timespec t{};
  t.tv_sec = static_cast<time_t>(t_ns / 1000000000);
  t.tv_nsec = static_cast<long>(t_ns % 1000000000);
  clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &t, nullptr);  // EINTR: the caller re-checks
}

}  // namespace cefc::agent
