// ChainFollower: the one robot step with hand-checked numbers, and the fallback through
// the tracker: a lost follower makes the robot the tail, a lost predecessor makes it hold.
#include <gtest/gtest.h>

#include <limits>

#include "agent/chain_follower.hpp"
#include "agent/neighbour_tracker.hpp"

namespace cefc::agent {
namespace {

// Robot 2 of 3, coupled law k = 1, q = 1, no saturation; offsets (0, 1).
core::Scenario scenario() {
  core::Scenario sc;
  sc.robots = {{0, 0, 0}, {0, 0, 0}, {0, 0.5, 0}, {0, 2, 0}};
  sc.formation = {{1.0, 1.5707963267948966}, {1.0, 1.5707963267948966}};
  sc.law.kind = core::LawKind::kCoupled;
  sc.law.q = 1.0;
  sc.law.k = 1.0;
  sc.limits.v_max = std::numeric_limits<double>::infinity();
  sc.fallback.silent_after = 3;
  return sc;
}

StateSample sample(int robot, std::int64_t tick, core::Vec2 p, core::Vec2 v) {
  StateSample s;
  s.robot_id = robot;
  s.tick = tick;
  s.writer = 1;
  s.pose = {p.x(), p.y(), 0.0};
  s.v = v;
  return s;
}

TEST(ChainFollower, NormalStepHandChecked) {
  const auto sc = scenario();
  NeighbourTracker t(sc, 2, TimeMode::kRealtime);
  ChainFollower f(FollowerConfig::from_scenario(sc, 2));
  // Predecessor at (0, 0), v (0.5, 0); follower at (0, 2), v (0, 0); self at (0, 0.5):
  // e = (0,0) + (0,1) - (0,0.5) = (0, 0.5); e_f = (0,0.5) + (0,1) - (0,2) = (0,-0.5);
  // E = e - q e_f = (0, 1); v = (v_pred + q v_f)/(1+q) + k E = (0.25, 0) + (0, 1).
  t.on_sample(sample(1, 10, {0, 0}, {0.5, 0}), 10);
  t.on_sample(sample(3, 10, {0, 2}, {0, 0}), 10);
  const auto& r = f.step({0.0, 0.5}, t, 10);
  EXPECT_EQ(r.mode, core::ViewMode::kNormal);
  EXPECT_EQ(r.status, core::LawStatus::kOk);
  EXPECT_NEAR(r.v_world.x(), 0.25, 1e-12);
  EXPECT_NEAR(r.v_world.y(), 1.0, 1e-12);
  EXPECT_NEAR(r.law.E.y(), 1.0, 1e-12);
}

TEST(ChainFollower, LostFollowerMakesTheRobotTheTail) {
  const auto sc = scenario();
  NeighbourTracker t(sc, 2, TimeMode::kRealtime);
  ChainFollower f(FollowerConfig::from_scenario(sc, 2));
  t.on_sample(sample(1, 10, {0, 0}, {0.5, 0}), 10);
  t.on_sample(sample(3, 10, {0, 2}, {0, 0}), 10);
  t.on_writer_lost(3, "DDS liveliness lost");
  // The tail law: v = v_pred + k e = (0.5, 0) + (0, 0.5).
  const auto& r = f.step({0.0, 0.5}, t, 10);
  EXPECT_EQ(r.mode, core::ViewMode::kTail);
  EXPECT_NEAR(r.v_world.x(), 0.5, 1e-12);
  EXPECT_NEAR(r.v_world.y(), 0.5, 1e-12);
  EXPECT_EQ(f.tail_steps(), 1);
  EXPECT_EQ(t.counters(Role::kFollower).stale_events, 1);
  // Staleness does the same: the follower back at 11, then silent from 15 on.
  t.on_sample(sample(1, 11, {0, 0}, {0.5, 0}), 11);
  t.on_sample(sample(3, 11, {0, 2}, {0, 0}), 11);
  EXPECT_EQ(f.step({0.0, 0.5}, t, 14).mode, core::ViewMode::kNormal);  // 14 - 11 = silent_after
  t.on_sample(sample(1, 15, {0, 0}, {0.5, 0}), 15);
  EXPECT_EQ(f.step({0.0, 0.5}, t, 15).mode, core::ViewMode::kTail);
  EXPECT_EQ(t.counters(Role::kFollower).stale_events, 2);
}

TEST(ChainFollower, LostPredecessorMakesTheRobotHold) {
  const auto sc = scenario();
  NeighbourTracker t(sc, 2, TimeMode::kRealtime);
  ChainFollower f(FollowerConfig::from_scenario(sc, 2));
  t.on_sample(sample(1, 10, {0, 0}, {0.5, 0}), 10);
  t.on_sample(sample(3, 10, {0, 2}, {0, 0}), 10);
  t.on_writer_lost(1, "its writer is gone");
  const auto& r = f.step({0.0, 0.5}, t, 10);
  EXPECT_EQ(r.mode, core::ViewMode::kHold);
  EXPECT_EQ(r.v_world, core::Vec2::Zero());
  EXPECT_EQ(f.hold_steps(), 1);
  EXPECT_EQ(t.counters(Role::kPredecessor).stale_events, 1);
}

TEST(ChainFollower, NonFiniteInputGivesStatusAndZeroCommand) {
  ChainFollower f(FollowerConfig{});
  const core::HeldSample pred{{std::numeric_limits<double>::quiet_NaN(), 0.0}, {0, 0}, 0, 0};
  const core::HeldSample foll{{0, 0}, {0, 0}, 0, 0};
  const auto& r = f.step({0.0, 0.0}, pred, &foll, 0);
  EXPECT_EQ(r.status, core::LawStatus::kNonFiniteInput);
  EXPECT_EQ(r.v_world, core::Vec2::Zero());
  EXPECT_EQ(f.law_nonfinite(), 1);
}

TEST(FollowerConfig, InvalidValuesThrowNamingTheField) {
  FollowerConfig c;
  c.limits.v_max = 0.0;
  try {
    c.validate();
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("limits.v_max"), std::string::npos) << e.what();
  }
  c = FollowerConfig{};
  c.law.k = -1.0;
  EXPECT_THROW(ChainFollower{c}, std::invalid_argument);
  EXPECT_THROW(FollowerConfig::from_scenario(core::Scenario{}, 3), std::invalid_argument);
}

}  // namespace
}  // namespace cefc::agent
