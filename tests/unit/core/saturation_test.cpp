// Unit tests of core/saturation.hpp: the paper's per-axis clamp and the norm variant
// that keeps the direction.
#include "core/saturation.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

namespace cefc::core {
namespace {

constexpr double kTol = 1e-12;

TEST(Saturation, PerAxisClampsEachComponent) {
  // (1.5, -0.3) with v_max = 1: x clamps to 1, y is inside.
  EXPECT_EQ(saturate_per_axis(Vec2(1.5, -0.3), 1.0), Vec2(1.0, -0.3));
  // (-2, 3): both clamp, to (-1, 1); the direction changes (the paper's choice).
  EXPECT_EQ(saturate_per_axis(Vec2(-2.0, 3.0), 1.0), Vec2(-1.0, 1.0));
  // Inside and on the boundary: unchanged.
  EXPECT_EQ(saturate_per_axis(Vec2(0.9, -1.0), 1.0), Vec2(0.9, -1.0));
}

TEST(Saturation, NormScalesAndKeepsTheDirection) {
  // |(3, 4)| = 5 > 1: scaled by 1/5 to (0.6, 0.8).
  const Vec2 s = saturate_norm(Vec2(3.0, 4.0), 1.0);
  EXPECT_NEAR(s.x(), 0.6, kTol);
  EXPECT_NEAR(s.y(), 0.8, kTol);
  // (0.3, 0.4) has norm 0.5 <= 1: unchanged; exactly on the limit: unchanged.
  EXPECT_EQ(saturate_norm(Vec2(0.3, 0.4), 1.0), Vec2(0.3, 0.4));
  EXPECT_EQ(saturate_norm(Vec2(0.0, -2.0), 2.0), Vec2(0.0, -2.0));

  std::mt19937_64 rng(6);
  std::uniform_real_distribution<double> u(-10.0, 10.0);
  for (int trial = 0; trial < 200; ++trial) {
    const Vec2 v(u(rng), u(rng));
    const Vec2 w = saturate_norm(v, 1.5);
    // |w| = min(|v|, 1.5); w parallel to v (zero cross product) and same sense.
    EXPECT_NEAR(w.norm(), std::min(v.norm(), 1.5), kTol);
    EXPECT_NEAR(v.x() * w.y() - v.y() * w.x(), 0.0, kTol * (1.0 + v.squaredNorm()));
    EXPECT_GE(v.dot(w), 0.0);
  }
}

TEST(Saturation, DispatchAndNoLimit) {
  Limits lim;
  lim.v_max = 1.0;
  lim.saturation = SaturationKind::kPerAxis;
  EXPECT_EQ(saturate(Vec2(3.0, 4.0), lim), Vec2(1.0, 1.0));
  lim.saturation = SaturationKind::kNorm;
  EXPECT_NEAR((saturate(Vec2(3.0, 4.0), lim) - Vec2(0.6, 0.8)).norm(), 0.0, kTol);
  // v_max = infinity: no limit for either kind.
  lim.v_max = std::numeric_limits<double>::infinity();
  EXPECT_EQ(saturate(Vec2(3e6, -4e6), lim), Vec2(3e6, -4e6));
  lim.saturation = SaturationKind::kPerAxis;
  EXPECT_EQ(saturate(Vec2(3e6, -4e6), lim), Vec2(3e6, -4e6));
}

}  // namespace
}  // namespace cefc::core
