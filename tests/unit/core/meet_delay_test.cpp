// Unit tests of the meet_delay law (core/laws.hpp, docs/stability.md): hand-checked
// numbers for a middle robot and a leader with old samples, the gain schedule, the
// sample ages of core/neighbours.hpp, and the telescoping property (a formed chain
// that moves with its common velocity reads zero error whatever the samples' ages).
#include <gtest/gtest.h>

#include <limits>
#include <vector>

#include "core/chain_solver.hpp"
#include "core/laws.hpp"
#include "core/neighbours.hpp"

namespace cefc::core {
namespace {

constexpr double kTol = 1e-12;

LawParams meet_delay() {
  LawParams l;
  l.kind = LawKind::kMeetDelay;
  l.k = 1.0;
  l.vtrack = 0.8;
  return l;
}
void expect_vec(const Vec2& a, double x, double y) {
  EXPECT_NEAR(a.x(), x, kTol);
  EXPECT_NEAR(a.y(), y, kTol);
}

TEST(MeetDelayLaw, MiddleRobotByHand) {
  // n = 3, robot 2 at step 10, dt = 0.1, reference (0.3, 0) throughout, u = (0.1, -0.2)
  // from the leader: w = clamp((0.3, 0) + u) = (0.4, -0.2).
  // Predecessor's sample of step 8 (age 2): p = (1, 2), v = (0.5, 0); at the step of its
  // relay p - dt v = (0.95, 2), advanced 3 steps: + 0.3 (0.4, -0.2) = (1.07, 1.94).
  // e_2 = (1.07, 1.94) + (0, 1) - (0.2, 2.5) = (0.87, 0.44); F_2 = F_1 + e_2 = (0.87, 0.44).
  // Follower's sample of step 9 (age 1): p = (-1, 0.5), v = (0.2, 0.1) -> (-1.02, 0.49),
  // advanced 2 steps: (-0.94, 0.45); its error seen by robot 2:
  // (0.2, 2.5) + (-1, 0) - (-0.94, 0.45) = (0.14, 2.05) = B_2 (B_3 = 0, the tail).
  // E_2 = ((0.87, 0.44) - (0.14, 2.05)) / 2 = (0.365, -0.805); v = w + E = (0.765, -1.005).
  const ReferenceProfile zero({ReferenceSegment{}});
  const ReferenceProfile r03({ReferenceSegment{std::numeric_limits<double>::infinity(), Vec2(0.3, 0)}});
  RobotView in;
  in.p_self = Vec2(0.2, 2.5);
  in.offset = Vec2(0, 1);
  in.p_pred = Vec2(1, 2);
  in.v_pred = Vec2(0.5, 0);
  in.pred_relay.c = Vec2(0.1, -0.2);
  in.has_follower = true;
  in.p_follower = Vec2(-1, 0.5);
  in.v_follower = Vec2(0.2, 0.1);
  in.offset_follower = Vec2(-1, 0);
  in.now = 10;
  in.pred_age = 2;
  in.follower_age = 1;
  in.chain_n = 3;
  in.period_s = 0.1;
  in.reference = &r03;
  LawOutput out;
  ASSERT_EQ(compute_law(meet_delay(), in, out), LawStatus::kOk);
  expect_vec(out.e, 0.87, 0.44);
  expect_vec(out.relay.c, 0.1, -0.2);
  expect_vec(out.relay.F, 0.87, 0.44);
  expect_vec(out.relay.B, 0.14, 2.05);
  expect_vec(out.E, 0.365, -0.805);
  expect_vec(out.v, 0.765, -1.005);
  EXPECT_NEAR(out.V, 0.5 * (0.87 * 0.87 + 0.44 * 0.44), kTol);
  EXPECT_EQ(out.q, 0.0);
  // A reference at rest: the common velocity is u alone, w = (0.1, -0.2), so the
  // predecessor is at (0.95, 2) + 0.3 w = (0.98, 1.94): e_2 = (0.78, 0.44).
  in.reference = &zero;
  ASSERT_EQ(compute_law(meet_delay(), in, out), LawStatus::kOk);
  expect_vec(out.e, 0.78, 0.44);
}

TEST(MeetDelayLaw, LeaderByHandWithTheScheduleAndTheCap) {
  // n = 50, dt = 0.01, the follower's sample 4 steps old: T = 49 * 5 * 0.01 = 2.45 s,
  // beta = 1 / (2 + 2.45) = 1 / 4.45. Robot 0 (already advanced to now by build_view)
  // at (0.089, 4.45) from the leader at the origin: e_1 = (0.089, 4.45), u = e_1 / 4.45 =
  // (0.02, 1). Reference (0.3, 0.5): w = clamp((0.32, 1.5), 0.8) = (0.32, 0.8).
  // Follower's sample: p = (-1, 0), v = (0.5, 0.5) -> (-1.005, -0.005), advanced 5 steps
  // by w: (-0.989, 0.035); its error (0, 0) + (-1, 0) - (-0.989, 0.035) = (-0.011, -0.035);
  // B_1 = (0.3, -0.1) + that = (0.289, -0.135), E_1 = -B_1 / 2, v = w + E_1.
  ReferenceProfile ref({ReferenceSegment{std::numeric_limits<double>::infinity(), Vec2(0.3, 0.5)}});
  RobotView in;
  in.is_leader = true;
  in.p_pred = Vec2(0.089, 4.45);
  in.v_pred = Vec2(0.3, 0.5);
  in.has_follower = true;
  in.p_follower = Vec2(-1, 0);
  in.v_follower = Vec2(0.5, 0.5);
  in.offset_follower = Vec2(-1, 0);
  in.follower_relay.B = Vec2(0.3, -0.1);
  in.now = 100;
  in.follower_age = 4;
  in.chain_n = 50;
  in.period_s = 0.01;
  in.reference = &ref;
  EXPECT_NEAR(meet_delay_beta(meet_delay(), 50, 4, 0.01), 1.0 / 4.45, kTol);
  LawOutput out;
  ASSERT_EQ(compute_law(meet_delay(), in, out), LawStatus::kOk);
  expect_vec(out.e, 0.089, 4.45);
  expect_vec(out.relay.c, 0.02, 1.0);
  expect_vec(out.relay.F, 0, 0);
  expect_vec(out.relay.B, 0.289, -0.135);
  expect_vec(out.E, -0.1445, 0.0675);
  expect_vec(out.v, 0.1755, 0.8675);
  // schedule: none keeps law.beta: u = 0.5 e_1 = (0.0445, 2.225).
  LawParams fixed = meet_delay();
  fixed.schedule = false;
  fixed.beta = 0.5;
  EXPECT_EQ(meet_delay_beta(fixed, 50, 4, 0.01), 0.5);
  ASSERT_EQ(compute_law(fixed, in, out), LawStatus::kOk);
  expect_vec(out.relay.c, 0.0445, 2.225);
}

TEST(MeetDelayLaw, TheScheduleGivesOneHalfWithoutAge) {
  // One robot (no relay): beta = 1 / 2. Two robots without a network: T = dt.
  EXPECT_NEAR(meet_delay_beta(meet_delay(), 1, 7, 0.01), 0.5, kTol);
  EXPECT_NEAR(meet_delay_beta(meet_delay(), 2, 0, 0.01), 1.0 / 2.01, kTol);
  LawParams k2 = meet_delay();
  k2.k = 2.0;  // beta = 1 / (2 + k T): T = 9 * 3 * 0.02 = 0.54
  EXPECT_NEAR(meet_delay_beta(k2, 10, 2, 0.02), 1.0 / 3.08, kTol);
}

// A formed chain (every p_i = p_{i-1} + offset_i) that has moved with the common
// velocity w for the last steps reads e = 0 and E = 0 at every robot, whatever the ages
// of the samples it holds: the prediction telescopes (file comment of laws.hpp).
TEST(MeetDelayLaw, AFormedChainMovingWithTheCommonVelocityReadsNoErrorAtAnyAge) {
  const double dt = 0.01;
  const Vec2 r(0.3, -0.2);
  ReferenceProfile ref({ReferenceSegment{std::numeric_limits<double>::infinity(), r}});
  const Vec2 u(0.05, 0.01);
  const Vec2 w = r + u;  // below the cap
  const std::vector<Vec2> offsets = {Vec2::Zero(), Vec2::Zero(), Vec2(0, 1), Vec2(-1.5, 0), Vec2(0.5, -1)};
  const int n = 4;
  const std::int64_t now = 40;
  // Position of robot i at step m: base_i + m dt w, base_1 = (2, 3), base_i = base_{i-1} + offset_i.
  std::vector<Vec2> base(n + 1, Vec2(2, 3));
  for (int i = 2; i <= n; ++i) base[i] = base[i - 1] + offsets[i];
  const auto pos = [&](int i, std::int64_t m) { return Vec2(base[i] + static_cast<double>(m) * dt * w); };
  const std::int64_t age_pred[] = {0, 0, 3, 0, 5};
  const std::int64_t age_foll[] = {0, 2, 6, 1, 0};
  LawOutput out;
  for (int i = 2; i <= n; ++i) {
    RobotView in;
    in.p_self = pos(i, now);
    in.offset = offsets[i];
    in.p_pred = pos(i - 1, now - age_pred[i]);
    in.v_pred = w;
    in.pred_relay.c = u;
    in.has_follower = i < n;
    if (in.has_follower) {
      in.p_follower = pos(i + 1, now - age_foll[i]);
      in.v_follower = w;
      in.offset_follower = offsets[i + 1];
    }
    in.now = now;
    in.pred_age = age_pred[i];
    in.follower_age = age_foll[i];
    in.chain_n = n;
    in.period_s = dt;
    in.reference = &ref;
    ASSERT_EQ(compute_law(meet_delay(), in, out), LawStatus::kOk);
    expect_vec(out.e, 0, 0);
    expect_vec(out.relay.B, 0, 0);
    expect_vec(out.E, 0, 0);
    expect_vec(out.v, w.x(), w.y());
  }
}

TEST(MeetDelayLaw, ExactReadingIsTheMeetLawsWithBetaOneHalf) {
  LawParams md = meet_delay();
  LawParams m = md;
  m.kind = LawKind::kMeet;
  m.beta = 0.5;
  const std::vector<Vec2> p = {Vec2(0, 0), Vec2(-4, 2), Vec2(-8, 2), Vec2(-12, 2)};
  const std::vector<Vec2> off = {Vec2::Zero(), Vec2::Zero(), Vec2(0, 1), Vec2(0, 1)};
  std::vector<LawOutput> a(4), b(4);
  ChainSolver s(3);
  ASSERT_EQ(s.solve(md, p.data(), off.data(), Vec2(0.3, 0), a.data()), LawStatus::kOk);
  ASSERT_EQ(s.solve(m, p.data(), off.data(), Vec2(0.3, 0), b.data()), LawStatus::kOk);
  for (int i = 1; i <= 3; ++i) {
    EXPECT_EQ(a[i].v, b[i].v);
    EXPECT_EQ(a[i].E, b[i].E);
  }
  // Robot 1: e_1 = (4, -2), c = (0.3, 0) + 0.5 (4, -2) = (2.3, -1) capped (0.8, -0.8);
  // e_2 = e_3 = (4, 1), B_1 = (8, 2), E_1 = (-4, -1): v_1 = (-3.2, -1.8).
  expect_vec(a[1].v, -3.2, -1.8);
}

TEST(MeetDelayLaw, SampleAgesComeFromTheOriginOrTheTick) {
  HeldSample s;
  s.tick = 7;
  EXPECT_EQ(sample_age(s, 10, 50), 3);    // lockstep: now - tick
  s.origin = 4;
  EXPECT_EQ(sample_age(s, 10, 50), 6);    // realtime: now - origin
  EXPECT_EQ(sample_age(s, 100, 50), 50);  // at most the cap
  EXPECT_EQ(sample_age(s, 2, 50), 0);     // a stamp ahead of this robot's clock: 0
}

TEST(MeetDelayLaw, BuildViewHandsTheHeldSamplesWithTheirAgesAndRobotZeroExactly) {
  // Robot 1 at step 10; robot 0's sample of step 7 (p = (1, 1)); reference (0.3, 0).
  // Robot 0 at 10: (1, 1) + 3 * 0.01 * (0.3, 0) = (1.009, 1), velocity r(9) = (0.3, 0).
  ReferenceProfile ref({ReferenceSegment{std::numeric_limits<double>::infinity(), Vec2(0.3, 0)}});
  FallbackPolicy pol;
  HeldSample pred{Vec2(1, 1), Vec2(0.3, 0), 7, 10};
  HeldSample foll{Vec2(-3, 1), Vec2(0.7, 0.1), 8, 10};
  foll.relay.B = Vec2(0.4, 0.2);
  RobotView view;
  const ViewContext ctx{1, 0.01, &ref, LawKind::kMeetDelay, 5};
  ASSERT_EQ(build_view(Vec2(0, 0), Vec2::Zero(), Vec2(-4, 0), pred, &foll, 10, pol, ctx, view), ViewMode::kNormal);
  expect_vec(view.p_pred, 1.009, 1.0);
  expect_vec(view.v_pred, 0.3, 0.0);
  EXPECT_EQ(view.pred_age, 3);
  EXPECT_EQ(view.follower_age, 2);
  expect_vec(view.p_follower, -3, 1);  // as held: the law advances it
  expect_vec(view.v_follower, 0.7, 0.1);
  expect_vec(view.follower_relay.B, 0.4, 0.2);
  EXPECT_EQ(view.chain_n, 5);
  EXPECT_EQ(view.now, 10);
  // A robot further down keeps its predecessor's sample as held.
  const ViewContext ctx3{3, 0.01, &ref, LawKind::kMeetDelay, 5};
  ASSERT_EQ(build_view(Vec2(0, 0), Vec2(0, 1), Vec2(-4, 0), pred, nullptr, 10, pol, ctx3, view), ViewMode::kNormal);
  expect_vec(view.p_pred, 1, 1);
  EXPECT_EQ(view.pred_age, 3);
  EXPECT_FALSE(view.has_follower);
  EXPECT_EQ(view.follower_age, 0);
}

}  // namespace
}  // namespace cefc::core
