// Unit tests of the meet law (core/laws.hpp, docs/long_chains.md) and its exact reading
// (core/chain_solver.hpp): hand-checked numbers on the paper's spacing, and the
// Lyapunov property of the exact, unsaturated reading.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "core/chain_solver.hpp"
#include "core/laws.hpp"

namespace cefc::core {
namespace {

constexpr double kTol = 1e-12;

LawParams meet(double beta = 1.0, double vtrack = 0.8) {
  LawParams l;
  l.kind = LawKind::kMeet;
  l.k = 1.0;
  l.beta = beta;
  l.vtrack = vtrack;
  return l;
}
void expect_vec(const Vec2& a, double x, double y) {
  EXPECT_NEAR(a.x(), x, kTol);
  EXPECT_NEAR(a.y(), y, kTol);
}

TEST(MeetLaw, LeaderByHand) {
  // Leader at (-4, 2), robot 0 at the origin moving (0.3, 0): e_1 = (4, -2);
  // c = (0.3, 0) + 1 * 1 * (4, -2) = (4.3, -2), relayed as is, applied capped:
  // clamp(c, 0.8) = (0.8, -0.8). Follower at (-8, 2) with
  // offset (0, 1): e_2 = (4, 1); its relayed B_2 = (4, 1), so B_1 = (8, 2), F_1 = 0,
  // E_1 = (0 - (8, 2)) / 2 = (-4, -1), v_1 = c + E_1 = (-3.2, -1.8).
  RobotView in;
  in.p_self = Vec2(-4, 2);
  in.v_pred = Vec2(0.3, 0);
  in.is_leader = true;
  in.has_follower = true;
  in.p_follower = Vec2(-8, 2);
  in.offset_follower = Vec2(0, 1);
  in.follower_relay.B = Vec2(4, 1);
  LawOutput out;
  ASSERT_EQ(compute_law(meet(), in, out), LawStatus::kOk);
  expect_vec(out.e, 4, -2);
  expect_vec(out.relay.c, 4.3, -2.0);
  expect_vec(out.relay.F, 0, 0);
  expect_vec(out.relay.B, 8, 2);
  expect_vec(out.E, -4, -1);
  expect_vec(out.v, -3.2, -1.8);
  EXPECT_NEAR(out.V, 0.5 * 20.0, kTol);
  // With v_track = 10 the cap is inactive: c = (4.3, -2), v = (0.3, -3).
  ASSERT_EQ(compute_law(meet(1.0, 10.0), in, out), LawStatus::kOk);
  expect_vec(out.v, 0.3, -3.0);
  // beta = 0.5 halves the leader's own pull: c = (2.3, -1), v = (-1.7, -2).
  ASSERT_EQ(compute_law(meet(0.5, 10.0), in, out), LawStatus::kOk);
  expect_vec(out.v, -1.7, -2.0);
}

TEST(MeetLaw, TailAndMiddleByHand) {
  // The tail (no follower) with the predecessor's c = (4.3, -2), F = (4, 1), e = (4, 1):
  // F = (8, 2), B = 0, E = (4, 1), v = clamp(c, 0.8) + E = (4.8, 0.2). It passes c on
  // unclamped and ignores the velocity it is given.
  RobotView in;
  in.p_self = Vec2(-12, 2);
  in.p_pred = Vec2(-8, 2);
  in.v_pred = Vec2(123, 456);
  in.offset = Vec2(0, 1);
  in.pred_relay.c = Vec2(4.3, -2.0);
  in.pred_relay.F = Vec2(4, 1);
  LawOutput out;
  ASSERT_EQ(compute_law(meet(), in, out), LawStatus::kOk);
  expect_vec(out.relay.c, 4.3, -2.0);
  expect_vec(out.relay.F, 8, 2);
  expect_vec(out.relay.B, 0, 0);
  expect_vec(out.v, 4.8, 0.2);
  // A middle robot whose ahead and behind sums are equal does not move relative to c.
  in.has_follower = true;
  in.p_follower = Vec2(-16, 2);
  in.offset_follower = Vec2(0, 1);
  in.follower_relay.B = Vec2(4, 1);  // B = (4, 1) + (4, 1) = F
  ASSERT_EQ(compute_law(meet(), in, out), LawStatus::kOk);
  expect_vec(out.E, 0, 0);
  expect_vec(out.v, 0.8, -0.8);
}

TEST(MeetLaw, ExactReadingByHandAndEqualToTheRelayedLaw) {
  // Robots 0..3 at (0, 0), (-4, 2), (-8, 2), (-12, 2); offsets (0, 1); v_0 = (0.3, 0).
  // e = (4, -2), (4, 1), (4, 1); F = 0, (4, 1), (8, 2); B = (8, 2), (4, 1), 0;
  // E = (-4, -1), 0, (4, 1); v = clamp(c, 0.8) + E with c = (4.3, -2), relayed as is.
  const std::vector<Vec2> p{{0, 0}, {-4, 2}, {-8, 2}, {-12, 2}};
  const std::vector<Vec2> off{{0, 0}, {0, 0}, {0, 1}, {0, 1}};
  std::vector<LawOutput> out(4);
  ChainSolver solver(3);
  ASSERT_EQ(solver.solve(meet(), p.data(), off.data(), Vec2(0.3, 0), out.data()), LawStatus::kOk);
  expect_vec(out[1].v, -3.2, -1.8);
  expect_vec(out[2].v, 0.8, -0.8);
  expect_vec(out[3].v, 4.8, 0.2);
  for (int i = 1; i <= 3; ++i) expect_vec(out[i].relay.c, 4.3, -2.0);
  // Each robot's own law fed with the exact relays gives the same numbers.
  for (int i = 1; i <= 3; ++i) {
    RobotView in;
    in.p_self = p[i];
    in.p_pred = p[i - 1];
    in.v_pred = Vec2(0.3, 0);
    in.offset = off[i];
    in.is_leader = i == 1;
    if (i > 1) in.pred_relay = out[i - 1].relay;
    in.has_follower = i < 3;
    if (i < 3) {
      in.p_follower = p[i + 1];
      in.offset_follower = off[i + 1];
      in.follower_relay = out[i + 1].relay;
    }
    LawOutput o;
    ASSERT_EQ(compute_law(meet(), in, o), LawStatus::kOk);
    EXPECT_EQ(o.v, out[i].v) << "robot " << i;
  }
  // Non-finite input: zeroed outputs and kNonFiniteInput.
  std::vector<Vec2> bad = p;
  bad[2].x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(solver.solve(meet(), bad.data(), off.data(), Vec2(0.3, 0), out.data()),
            LawStatus::kNonFiniteInput);
  EXPECT_EQ(out[1].v, Vec2::Zero());
}

TEST(MeetLaw, ExactUnsaturatedReadingDecaysEveryFollowerErrorAndTheCompositeV) {
  // Exact reading, no saturation, common cap inactive: v_i - v_{i-1} = k e_i for i >= 2,
  // so e_i(k+1) = (1 - k dt) e_i(k) exactly; V = 1/2 |e_1|^2 + gamma/2 sum_{i>=2} |e_i|^2
  // with gamma = (n - 1) / (4 beta) is non-increasing (docs/long_chains.md).
  const int n = 10;
  const double dt = 0.01, beta = 0.7;
  const LawParams law = meet(beta, 1e9);
  std::vector<Vec2> p{{0, 0}}, off(n + 1, Vec2::Zero());
  for (int i = 1; i <= n; ++i) p.emplace_back(-4.0 * i, 2.0 + 0.3 * i * i);
  for (int i = 2; i <= n; ++i) off[i] = Vec2(0, 1);
  const Vec2 v0(0.3, 0.1);
  ChainSolver solver(n);
  std::vector<LawOutput> out(n + 1);
  const double gamma = (n - 1) / (4.0 * beta);
  double V_prev = std::numeric_limits<double>::infinity();
  std::vector<Vec2> e_prev;
  for (int k = 0; k < 3000; ++k) {
    ASSERT_EQ(solver.solve(law, p.data(), off.data(), v0, out.data()), LawStatus::kOk);
    double V = 0.5 * out[1].e.squaredNorm();
    for (int i = 2; i <= n; ++i) V += 0.5 * gamma * out[i].e.squaredNorm();
    EXPECT_LE(V, V_prev * (1.0 + 1e-12)) << "step " << k;
    if (!e_prev.empty()) {
      for (int i = 2; i <= n; ++i) {
        EXPECT_NEAR((out[i].e - (1.0 - dt) * e_prev[i]).norm(), 0.0, 1e-9) << k << " " << i;
      }
    }
    e_prev.assign(n + 1, Vec2::Zero());
    for (int i = 1; i <= n; ++i) e_prev[i] = out[i].e;
    V_prev = V;
    p[0] += dt * v0;
    for (int i = 1; i <= n; ++i) p[i] += dt * out[i].v;
  }
  EXPECT_LT(V_prev, 1e-6);  // and it converges, the leader included
}

TEST(MeetLaw, ValidateAndNames) {
  LawParams l = meet();
  EXPECT_NO_THROW(l.validate());
  l.beta = 0.0;
  EXPECT_THROW(l.validate(), std::invalid_argument);
  l = meet();
  l.vtrack = -1.0;
  EXPECT_THROW(l.validate(), std::invalid_argument);
  EXPECT_EQ(law_kind_from_string("meet"), LawKind::kMeet);
  EXPECT_STREQ(to_string(LawKind::kMeet), "meet");
}

}  // namespace
}  // namespace cefc::core
