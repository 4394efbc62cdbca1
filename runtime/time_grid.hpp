// The absolute CLOCK_MONOTONIC grid of the realtime loops (clock_nanosleep with
// TIMER_ABSTIME): a period from a rate, t + ns, t in ns, and how late the clock is past t.
#pragma once

#include <time.h>

#include <chrono>
#include <cstdint>

namespace cefc::runtime {

/// round(1e9 / hz) ns; hz > 0 (validated by the caller).
std::chrono::nanoseconds period_from_hz(double hz);

/// t += ns (ns >= 0), keeping tv_nsec in [0, 1e9).
void add_ns(timespec& t, std::int64_t ns);
/// t in ns.
std::int64_t to_ns(const timespec& t);
/// How late [ns] CLOCK_MONOTONIC is now past t (negative: early).
std::int64_t late_ns(const timespec& t);
/// CLOCK_MONOTONIC now [ns].
std::int64_t monotonic_now_ns();

}  // namespace cefc::runtime
