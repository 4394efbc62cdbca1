// A path with the points inside straight stretches dropped: robot 0 moves on a piecewise
// straight reference, so its path keeps only the corners (and the ends).
#pragma once

#include <cmath>
#include <vector>

#include "core/types.hpp"

namespace cefc::io {

class StraightRuns {
 public:
  void add(const core::Vec2& p) {
    if (pts_.size() >= 2) {
      const core::Vec2 a = pts_[pts_.size() - 2], b = pts_.back();
      const core::Vec2 u = b - a, w = p - a;
      const double cross = u.x() * w.y() - u.y() * w.x();
      if (std::abs(cross) <= 1e-9 * u.norm() * w.norm() && u.dot(w) >= 0) {
        pts_.back() = p;  // on the same straight line: extend it
        return;
      }
    }
    if (pts_.empty() || pts_.back() != p) pts_.push_back(p);
  }
  const std::vector<core::Vec2>& points() const { return pts_; }

 private:
  std::vector<core::Vec2> pts_;
};

}  // namespace cefc::io
