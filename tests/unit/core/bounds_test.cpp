// Unit tests of core/bounds.hpp: both formation-time bounds on hand-worked cases.
#include "core/bounds.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "core/scenario.hpp"

namespace cefc::core {
namespace {

constexpr double kTol = 1e-6;

// The paper's spacing: robot 0 at the origin, robot i at (-4 i, 2), links (L 1, psi pi/2).
struct Chain {
  std::vector<Vec2> p, off;
};
Chain paper_chain(int n) {
  Chain c;
  c.p.push_back(Vec2::Zero());
  c.off.assign(static_cast<size_t>(n) + 1, Vec2::Zero());
  for (int i = 1; i <= n; ++i) c.p.emplace_back(-4.0 * i, 2.0);
  for (int i = 2; i <= n; ++i) c.off[i] = Vec2(0.0, 1.0);
  return c;
}
Limits lim(SaturationKind k) { return Limits{1.0, k}; }

TEST(Bounds, SingleRobotHasNothingToForm) {
  const Chain c = paper_chain(1);
  const auto b = formation_bounds(c.p, c.off, ReferenceProfile(paper_reference()), lim(SaturationKind::kPerAxis));
  EXPECT_EQ(b.chain_free_s, 0.0);
  ASSERT_TRUE(b.leader_on_reference_s);
  EXPECT_EQ(*b.leader_on_reference_s, 0.0);
}

TEST(Bounds, PaperScenarioPerAxisAndNorm) {
  const Chain c = paper_chain(2);
  const ReferenceProfile ref(paper_reference());
  // r_1 = (-4, 2), r_2 = (-8, 2) - (0, 1) = (-8, 1): x range 4, y range 1 -> 4 / 2 / 1 = 2 s.
  auto b = formation_bounds(c.p, c.off, ref, lim(SaturationKind::kPerAxis));
  EXPECT_NEAR(b.chain_free_s, 2.0, kTol);
  // Tail target (0.3 T, 1) from (-8, 2) before 20 s: 8 + 0.3 T = T -> T = 8 / 0.7.
  ASSERT_TRUE(b.leader_on_reference_s);
  EXPECT_NEAR(*b.leader_on_reference_s, 8.0 / 0.7, kTol);
  // Norm: half the distance |r_1 - r_2| = sqrt(17) / 2; sqrt((8 + 0.3 T)^2 + 1) = T gives
  // 0.91 T^2 - 4.8 T - 65 = 0.
  b = formation_bounds(c.p, c.off, ref, lim(SaturationKind::kNorm));
  EXPECT_NEAR(b.chain_free_s, std::sqrt(17.0) / 2.0, kTol);
  EXPECT_NEAR(*b.leader_on_reference_s, (4.8 + std::sqrt(4.8 * 4.8 + 4 * 0.91 * 65)) / 1.82, kTol);
}

TEST(Bounds, TenRobotsOnThePaperSpacing) {
  const Chain c = paper_chain(10);
  const auto b = formation_bounds(c.p, c.off, ReferenceProfile(paper_reference()),
                                  lim(SaturationKind::kPerAxis));
  // x range of r_i: -4 .. -40 -> 36 / 2 = 18 s.
  EXPECT_NEAR(b.chain_free_s, 18.0, kTol);
  // The tail (from x = -40) reaches x_0(T) = 6 + 0.3 (T - 40) after 40 s: 46 + 0.3 (T - 40) = T.
  EXPECT_NEAR(*b.leader_on_reference_s, 34.0 / 0.7, kTol);
  // Fifty: the tail from -200: 0.3 T - 6 + 200 = T -> T = 194 / 0.7; free: 196 / 2.
  const Chain c50 = paper_chain(50);
  const auto b50 = formation_bounds(c50.p, c50.off, ReferenceProfile(paper_reference()),
                                    lim(SaturationKind::kPerAxis));
  EXPECT_NEAR(b50.chain_free_s, 98.0, kTol);
  EXPECT_NEAR(*b50.leader_on_reference_s, 194.0 / 0.7, kTol);
}

TEST(Bounds, MovingReferenceAndAnUnreachableOne) {
  // Robot 1 on robot 0 at the origin, robot 2 10 m behind with a zero-length link.
  const std::vector<Vec2> p{Vec2::Zero(), Vec2::Zero(), Vec2(-10.0, 0.0)};
  const std::vector<Vec2> off(3, Vec2::Zero());
  // Reference 0.5 m/s in x: 10 + 0.5 T = T -> 20 s; free: 10 / 2 = 5 s.
  auto b = formation_bounds(p, off, ReferenceProfile({{std::numeric_limits<double>::infinity(), Vec2(0.5, 0.0)}}),
                            lim(SaturationKind::kPerAxis));
  EXPECT_NEAR(*b.leader_on_reference_s, 20.0, kTol);
  EXPECT_NEAR(b.chain_free_s, 5.0, kTol);
  // A reference at v_max can never be caught: empty.
  b = formation_bounds(p, off, ReferenceProfile({{std::numeric_limits<double>::infinity(), Vec2(1.0, 0.0)}}),
                       lim(SaturationKind::kPerAxis));
  EXPECT_FALSE(b.leader_on_reference_s);
  // Diagonal reference (0.6, 0.6): per axis 0.6 < 1 is catchable (10 + 0.6 T = T -> 25 s),
  // in the norm |(0.6, 0.6)| = 0.85 < 1: sqrt((10 + 0.6 T)^2 + (0.6 T)^2) = T.
  const ReferenceProfile diag({{std::numeric_limits<double>::infinity(), Vec2(0.6, 0.6)}});
  b = formation_bounds(p, off, diag, lim(SaturationKind::kPerAxis));
  EXPECT_NEAR(*b.leader_on_reference_s, 25.0, kTol);
  b = formation_bounds(p, off, diag, lim(SaturationKind::kNorm));
  // 0.28 T^2 - 12 T - 100 = 0.
  EXPECT_NEAR(*b.leader_on_reference_s, (12.0 + std::sqrt(144.0 + 112.0)) / 0.56, kTol);
}

TEST(Bounds, EnclosingCircleAndRatio) {
  // Equilateral triangle of side 1: circumradius 1 / sqrt(3); plus an inner point.
  EXPECT_NEAR(enclosing_circle_radius({{0, 0}, {1, 0}, {0.5, std::sqrt(3.0) / 2}, {0.5, 0.3}}),
              1.0 / std::sqrt(3.0), 1e-12);
  // Obtuse triangle: the longest side's midpoint circle, radius 2.
  EXPECT_NEAR(enclosing_circle_radius({{-2, 0}, {2, 0}, {0, 0.5}}), 2.0, 1e-12);
  EXPECT_NEAR(*bound_ratio(true, 30.0, 20.0), 1.5, 1e-15);
  EXPECT_FALSE(bound_ratio(false, 30.0, 20.0));
  EXPECT_FALSE(bound_ratio(true, std::nullopt, 20.0));
  EXPECT_FALSE(bound_ratio(true, 30.0, std::nullopt));
  EXPECT_FALSE(bound_ratio(true, 30.0, 0.0));
  EXPECT_THROW(formation_bounds({Vec2::Zero()}, {}, ReferenceProfile(paper_reference()),
                                lim(SaturationKind::kNorm)),
               std::invalid_argument);
}

}  // namespace
}  // namespace cefc::core
