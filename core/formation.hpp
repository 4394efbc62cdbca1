// Formation chain, eq. (6): robot i's desired position is its predecessor's position
// plus the link offset L_i (cos psi_i, sin psi_i); the leader's (i = 1) desired
// position is robot 0's, i.e. a zero offset.
#pragma once

#include <vector>

#include "core/types.hpp"

namespace cefc::core {

/// One link of the chain: spacing L [m] and bearing psi [rad] of robot i as seen from
/// robot i-1 (world frame).
struct Link {
  double L = 1.0;
  double psi = 0.0;
  /// Offset of robot i's desired position from robot i-1's, eq. (6) [m].
  Vec2 offset() const { return {L * std::cos(psi), L * std::sin(psi)}; }
};

/// Position error of robot i, eq. (7): e_i = p_{i-1} + offset_i - p_i [m].
inline Vec2 position_error(const Vec2& p_pred, const Vec2& offset, const Vec2& p_self) {
  return p_pred + offset - p_self;
}

/// The link offsets of a chain of n robots (1..n); offsets()[i] belongs to robot i,
/// offsets()[0] and offsets()[1] are zero (robot 0 is the reference, robot 1 tracks it).
class FormationChain {
 public:
  /// links[j] is the link of robot j + 2. Throws std::invalid_argument when the sizes
  /// do not match (n robots need n - 1 links) or a link is not finite or L < 0.
  FormationChain(int n_robots, const std::vector<Link>& links);

  int size() const { return n_; }
  const std::vector<Vec2>& offsets() const { return offsets_; }
  const Vec2& offset(int i) const { return offsets_[i]; }

 private:
  int n_;
  std::vector<Vec2> offsets_;
};

}  // namespace cefc::core
