// Unit tests of core/neighbours.hpp: when a neighbour counts as silent, the view each
// mode builds, and the hold fallback.
#include "core/neighbours.hpp"

#include <gtest/gtest.h>

#include <limits>

namespace cefc::core {
namespace {

HeldSample sample(Vec2 p, Vec2 v, std::int64_t tick, std::int64_t received) {
  return HeldSample{p, v, tick, received};
}

TEST(Neighbours, SilentAfterMoreThanSilentAfterPeriods) {
  const FallbackPolicy pol{3};
  EXPECT_TRUE(is_silent(HeldSample{}, 0, pol));  // nothing ever held
  const HeldSample s = sample(Vec2::Zero(), Vec2::Zero(), 10, 10);
  // Received at 10: 13 - 10 = 3 periods is still fresh, 14 - 10 = 4 > 3 is silent.
  EXPECT_FALSE(is_silent(s, 13, pol));
  EXPECT_TRUE(is_silent(s, 14, pol));
}

TEST(Neighbours, ModesAndTheViewTheyBuild) {
  const FallbackPolicy pol{3, 0};  // no prediction: the held samples as they are
  const HeldSample pred = sample(Vec2(1, 2), Vec2(0.3, 0), 5, 5);
  const HeldSample foll = sample(Vec2(-1, 0), Vec2(0, 0.2), 5, 5);
  RobotView view;
  // Both fresh: normal, follower data copied.
  EXPECT_EQ(build_view(Vec2(0, 0), Vec2(0, 1), Vec2(1, 0), pred, &foll, 6, pol, ViewContext{1, 0.01, nullptr}, view),
            ViewMode::kNormal);
  EXPECT_TRUE(view.has_follower);
  EXPECT_EQ(view.p_pred, Vec2(1, 2));
  EXPECT_EQ(view.v_pred, Vec2(0.3, 0));
  EXPECT_EQ(view.p_follower, Vec2(-1, 0));
  EXPECT_EQ(view.v_follower, Vec2(0, 0.2));
  EXPECT_EQ(view.offset, Vec2(0, 1));
  EXPECT_EQ(view.offset_follower, Vec2(1, 0));
  // The chain's last robot has no follower: normal mode, the tail law.
  EXPECT_EQ(build_view(Vec2(0, 0), Vec2(0, 1), Vec2(1, 0), pred, nullptr, 6, pol, ViewContext{1, 0.01, nullptr}, view),
            ViewMode::kNormal);
  EXPECT_FALSE(view.has_follower);
  // Follower silent (9 - 5 = 4 > 3): act as the tail.
  const HeldSample pred_fresh = sample(Vec2(1, 2), Vec2(0.3, 0), 9, 9);
  EXPECT_EQ(build_view(Vec2(0, 0), Vec2(0, 1), Vec2(1, 0), pred_fresh, &foll, 9, pol, ViewContext{1, 0.01, nullptr}, view),
            ViewMode::kTail);
  EXPECT_FALSE(view.has_follower);
  // Predecessor silent: hold.
  EXPECT_EQ(build_view(Vec2(0, 0), Vec2(0, 1), Vec2(1, 0), pred, &foll, 9, pol, ViewContext{1, 0.01, nullptr}, view),
            ViewMode::kHold);
}

TEST(Neighbours, HoldCommandsZeroAndNormalRunsTheLaw) {
  LawParams law;
  law.kind = LawKind::kBaseline;
  law.k = 2.0;
  RobotView view;
  view.p_pred = Vec2(1.0, 0.0);
  view.v_pred = Vec2(0.5, 0.0);
  LawOutput out;
  out.v = Vec2(9, 9);
  EXPECT_EQ(control_step(law, ViewMode::kHold, view, out), LawStatus::kOk);
  EXPECT_EQ(out.v, Vec2::Zero());
  // Normal: eq. (19), v = (0.5, 0) + 2 (1, 0) = (2.5, 0).
  EXPECT_EQ(control_step(law, ViewMode::kNormal, view, out), LawStatus::kOk);
  EXPECT_NEAR(out.v.x(), 2.5, 1e-12);
  EXPECT_NEAR(out.v.y(), 0.0, 1e-12);
}

TEST(Neighbours, PredictionCountsTheAgeFromArrivalOrFromPublication) {
  // A sample published at step 10 (p = (1, 2), v = (0.5, -0.25)) that arrived at 13,
  // seen at 14, constant-velocity model, dt = 0.1: from arrival the age is 1 step,
  // p = (1.05, 1.975); from publication 4 steps, p = (1.2, 1.9). In realtime the origin
  // (the stamp's period, 9 here) counts instead of the tick: 5 steps, p = (1.25, 1.875).
  FallbackPolicy pol;
  pol.predict = PredictModel::kConstant;
  HeldSample s = sample(Vec2(1, 2), Vec2(0.5, -0.25), 10, 13);
  EXPECT_EQ(predict_age(s, 14, pol), 1);
  Predicted p = predict(s, 2, 14, pol, 0.1, nullptr);
  EXPECT_NEAR(p.p.x(), 1.05, 1e-12);
  EXPECT_NEAR(p.p.y(), 1.975, 1e-12);
  pol.age = PredictAge::kPublication;
  EXPECT_EQ(predict_age(s, 14, pol), 4);
  p = predict(s, 2, 14, pol, 0.1, nullptr);
  EXPECT_NEAR(p.p.x(), 1.2, 1e-12);
  EXPECT_NEAR(p.p.y(), 1.9, 1e-12);
  s.origin = 9;
  EXPECT_EQ(predict_age(s, 14, pol), 5);
  EXPECT_NEAR(predicted_position(s, 14, pol, 0.1).x(), 1.25, 1e-12);
  // Capped by the horizon, never negative (a stamp ahead of the receiver's clock).
  pol.predict_horizon = 3;
  EXPECT_EQ(predict_age(s, 14, pol), 3);
  s.origin = 20;
  EXPECT_EQ(predict_age(s, 14, pol), 0);
  // The reference model from publication: reference (0.3, 0) throughout, robot j = 2,
  // held v = (0.5, -0.25): dev = (0.2, -0.25), v(m) = (0.5, -0.25) for every step, so
  // 4 steps from tick 10 give (1.2, 1.9) as above.
  const ReferenceProfile r03({ReferenceSegment{std::numeric_limits<double>::infinity(), Vec2(0.3, 0)}});
  s.origin = -1;
  pol.predict = PredictModel::kReference;
  pol.predict_horizon = 50;
  p = predict(s, 2, 14, pol, 0.1, &r03);
  EXPECT_NEAR(p.p.x(), 1.2, 1e-12);
  EXPECT_NEAR(p.p.y(), 1.9, 1e-12);
}

}  // namespace
}  // namespace cefc::core
