// Rate limiting for log lines: allow() is true at most once per period (the first call
// always), and counts the calls it refused, so a flood of one kind of event costs one
// line a period while the event counters elsewhere keep every event.
// Inputs: the period (default 1 s, steady clock). Not thread-safe (one per loop).
#pragma once

#include <chrono>
#include <cstdint>

namespace cefc::runtime {

class RateLimiter {
 public:
  using Clock = std::chrono::steady_clock;
  explicit RateLimiter(Clock::duration period = std::chrono::seconds(1)) : period_(period) {}

  /// True when the last allowed call is at least one period ago (or there was none).
  bool allow() {
    const auto now = Clock::now();
    if (allowed_once_ && now - last_ < period_) {
      ++suppressed_;
      return false;
    }
    allowed_once_ = true;
    last_ = now;
    return true;
  }
  /// Calls refused so far.
  std::int64_t suppressed() const { return suppressed_; }

 private:
  Clock::duration period_;
  Clock::time_point last_{};
  bool allowed_once_ = false;
  std::int64_t suppressed_ = 0;
};

}  // namespace cefc::runtime
