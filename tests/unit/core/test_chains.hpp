// Seeded random chains shared by the core unit tests.
#pragma once

#include <random>
#include <vector>

#include "core/formation.hpp"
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

}  // namespace cefc::core::test
