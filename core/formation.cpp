#include "core/formation.hpp"

#include <stdexcept>
#include <string>

namespace cefc::core {

FormationChain::FormationChain(int n_robots, const std::vector<Link>& links) : n_(n_robots) {
  if (n_robots < 1) {
    throw std::invalid_argument("formation: the chain needs at least 1 robot besides robot 0, got " +
                                std::to_string(n_robots));
  }
  if (static_cast<int>(links.size()) < n_robots - 1) {
    throw std::invalid_argument("formation: " + std::to_string(links.size()) + " links for " +
                                std::to_string(n_robots - 1) +
                                " followers (one link per follower, robots 2..n, is required)");
  }
  offsets_.assign(static_cast<size_t>(n_robots) + 1, Vec2::Zero());
  for (int i = 2; i <= n_robots; ++i) {
    const Link& l = links[static_cast<size_t>(i - 2)];
    if (!std::isfinite(l.L) || !std::isfinite(l.psi) || l.L < 0.0) {
      throw std::invalid_argument("formation[" + std::to_string(i - 2) + "]: L = " + std::to_string(l.L) +
                                  ", psi = " + std::to_string(l.psi) +
                                  " (L must be finite and >= 0, psi finite)");
    }
    offsets_[static_cast<size_t>(i)] = l.offset();
  }
}

}  // namespace cefc::core
