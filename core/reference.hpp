// Robot 0, the virtual robot whose trajectory the chain follows: a piecewise-constant
// world velocity. Segment j holds for t < until_j (exclusive) after the previous one;
// the last segment holds forever.
#pragma once

#include <limits>
#include <vector>

#include "core/types.hpp"

namespace cefc::core {

struct ReferenceSegment {
  double until = std::numeric_limits<double>::infinity();  ///< end time, exclusive [s]
  Vec2 v = Vec2::Zero();                                   ///< world velocity [m/s]
};

class ReferenceProfile {
 public:
  ReferenceProfile() = default;
  /// Throws std::invalid_argument when `until` is not strictly increasing, a value is
  /// not finite, or the list is empty.
  explicit ReferenceProfile(std::vector<ReferenceSegment> segments);

  /// Reference velocity at time t [m/s].
  Vec2 velocity(double t) const {
    for (const auto& s : segments_) {
      if (t < s.until) return s.v;
    }
    return segments_.empty() ? Vec2::Zero() : segments_.back().v;
  }
  const std::vector<ReferenceSegment>& segments() const { return segments_; }

 private:
  std::vector<ReferenceSegment> segments_;
};

}  // namespace cefc::core
