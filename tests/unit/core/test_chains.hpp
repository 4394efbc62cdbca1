// Seeded random chains shared by the core unit tests.
#pragma once

#include <random>
#include <vector>

#include "core/formation.hpp"
#include "core/laws.hpp"
#include "core/types.hpp"

namespace cefc::core::test {

/// A chain of n robots: positions p[0..n], offsets[0..n] (offsets[0] = offsets[1] = 0).
struct RandomChain {
  std::vector<Vec2> p;
  std::vector<Vec2> offsets;
  Vec2 v0 = Vec2::Zero();
};

inline Vec2 uniform_vec(std::mt19937_64& rng, double lo, double hi) {
  std::uniform_real_distribution<double> u(lo, hi);
  const double x = u(rng);
  const double y = u(rng);
  return {x, y};
}

/// Positions in [-5, 5]^2, links with L in [0.5, 2] and any bearing, v0 in [-1, 1]^2.
inline RandomChain random_chain(std::mt19937_64& rng, int n) {
  std::uniform_real_distribution<double> u_L(0.5, 2.0), u_psi(-3.14159, 3.14159);
  std::vector<Link> links;
  for (int i = 2; i <= n; ++i) {
    const double L = u_L(rng);
    const double psi = u_psi(rng);
    links.push_back({L, psi});
  }
  const FormationChain chain(n, links);
  RandomChain c;
  c.offsets = chain.offsets();
  for (int i = 0; i <= n; ++i) c.p.push_back(uniform_vec(rng, -5.0, 5.0));
  c.v0 = uniform_vec(rng, -1.0, 1.0);
  return c;
}

/// Robot i's view of chain C (1 <= i <= n, n = c.p.size() - 1): positions and offsets of itself, its
/// predecessor and (if i < n) its follower; the neighbours' velocities left zero.
inline RobotView view_of(const RandomChain& c, int i) {
  const auto u = static_cast<size_t>(i);
  RobotView in;
  in.p_pred = c.p[u - 1];
  in.p_self = c.p[u];
  in.offset = c.offsets[u];
  in.has_follower = u + 1 < c.p.size();
  if (in.has_follower) {
    in.p_follower = c.p[u + 1];
    in.offset_follower = c.offsets[u + 1];
  }
  return in;
}

}  // namespace cefc::core::test
