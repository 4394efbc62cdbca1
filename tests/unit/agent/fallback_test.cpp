// The held -> view side of the neighbour fallback (core/neighbours.hpp, docs/fallback.md):
// the prediction that bridges missing samples, the alive/silent rule, the tracker's
// liveness bookkeeping (realtime: lost writers and cut links) and the lockstep
// heartbeat model (netem::LinkReceiver, netem::is_cut). Numbers worked by hand.
#include <gtest/gtest.h>

#include <stdexcept>

#include "agent/chain_follower.hpp"
#include "agent/neighbour_tracker.hpp"
#include "core/neighbours.hpp"
#include "netem/link_receiver.hpp"

namespace cefc::agent {
namespace {

using core::FallbackPolicy;
using core::HeldSample;
using core::Vec2;

HeldSample held(Vec2 p, Vec2 v, std::int64_t tick, std::int64_t received, std::int64_t alive = -1) {
  HeldSample s;
  s.p = p;
  s.v = v;
  s.tick = tick;
  s.received = received;
  s.alive = alive;
  return s;
}

TEST(FallbackRule, DefaultsAreDocumented) {
  const FallbackPolicy pol;
  EXPECT_EQ(pol.silent_after, 50);
  EXPECT_EQ(pol.predict_horizon, 50);
  EXPECT_EQ(pol.alive_lease, 10);
}

TEST(FallbackRule, PredictionAdvancesTheHeldPositionByItsVelocity) {
  const FallbackPolicy pol{80, 50, 100};
  const HeldSample s = held(Vec2(1.0, 2.0), Vec2(0.3, -0.1), 7, 10);
  // A sample of this period: exactly the held position.
  EXPECT_EQ(core::predicted_position(s, 10, pol, 0.01), Vec2(1.0, 2.0));
  // 4 periods without a sample: (1 + 0.3 * 0.04, 2 - 0.1 * 0.04) = (1.012, 1.996).
  const Vec2 p4 = core::predicted_position(s, 14, pol, 0.01);
  EXPECT_NEAR(p4.x(), 1.012, 1e-12);
  EXPECT_NEAR(p4.y(), 1.996, 1e-12);
  // 60 periods: capped at the horizon, 50 * 0.01 s = 0.5 s: (1.15, 1.95).
  const Vec2 p60 = core::predicted_position(s, 70, pol, 0.01);
  EXPECT_NEAR(p60.x(), 1.15, 1e-12);
  EXPECT_NEAR(p60.y(), 1.95, 1e-12);
  // The tick (publication step 7) does not matter, only the periods since arrival.
  EXPECT_EQ(core::predicted_position(held(Vec2(1.0, 2.0), Vec2(0.3, -0.1), 3, 10), 14, pol, 0.01), p4);
  // predict_horizon 0: no prediction.
  EXPECT_EQ(core::predicted_position(s, 14, FallbackPolicy{80, 0, 100}, 0.01), Vec2(1.0, 2.0));
  // The realtime period (20 ms at 50 Hz) is the unit there: 4 * 0.02 * 0.3 = 0.024.
  EXPECT_NEAR(core::predicted_position(s, 14, pol, 0.02).x(), 1.024, 1e-12);
}

TEST(FallbackRule, AliveAndSilent) {
  const FallbackPolicy pol{50, 50, 10};
  // No liveliness information: the arrival counts (received 10: alive until 20).
  const HeldSample data_only = held(Vec2::Zero(), Vec2::Zero(), 10, 10);
  EXPECT_TRUE(core::is_alive(data_only, 20, pol));
  EXPECT_FALSE(core::is_alive(data_only, 21, pol));
  EXPECT_TRUE(core::is_silent(data_only, 21, pol));
  // A heartbeat at 40 keeps it alive to 50, samples missing since 10; at 51 it is gone
  // although 51 - 10 = 41 <= silent_after.
  const HeldSample beating = held(Vec2::Zero(), Vec2::Zero(), 10, 10, 40);
  EXPECT_FALSE(core::is_silent(beating, 50, pol));
  EXPECT_TRUE(core::is_silent(beating, 51, pol));
  // Alive every period, but no sample for more than silent_after: silent (60 - 10 = 50
  // is not, 61 - 10 = 51 is).
  EXPECT_FALSE(core::is_silent(held(Vec2::Zero(), Vec2::Zero(), 10, 10, 60), 60, pol));
  EXPECT_TRUE(core::is_silent(held(Vec2::Zero(), Vec2::Zero(), 10, 10, 61), 61, pol));
  // Nothing ever held: silent whatever the heartbeat says.
  EXPECT_TRUE(core::is_silent(held(Vec2::Zero(), Vec2::Zero(), -1, -1, 5), 5, pol));
}

TEST(FallbackRule, TheViewUsesThePredictionOfBothNeighbours) {
  const FallbackPolicy pol{50, 50, 10};
  const HeldSample pred = held(Vec2(1.0, 2.0), Vec2(0.3, 0.0), 5, 5, 8);
  const HeldSample foll = held(Vec2(-1.0, 0.0), Vec2(0.0, 0.2), 6, 6, 8);
  core::RobotView view;
  ASSERT_EQ(core::build_view(Vec2::Zero(), Vec2(0, 1), Vec2(1, 0), pred, &foll, 8, pol, 0.01, view),
            core::ViewMode::kNormal);
  EXPECT_NEAR(view.p_pred.x(), 1.009, 1e-12);  // 3 periods: 1 + 0.3 * 0.03
  EXPECT_EQ(view.v_pred, Vec2(0.3, 0.0));
  EXPECT_NEAR(view.p_follower.y(), 0.004, 1e-12);  // 2 periods: 0.2 * 0.02
  EXPECT_EQ(view.v_follower, Vec2(0.0, 0.2));
}

TEST(FallbackRule, FollowerConfigChecksTheNewFields) {
  core::Scenario sc;
  FollowerConfig c = FollowerConfig::from_scenario(sc, 1);
  EXPECT_EQ(c.period_s, sc.dt);
  c.fallback.predict_horizon = -1;
  EXPECT_THROW(c.validate(), std::invalid_argument);
  c.fallback.predict_horizon = 0;
  c.fallback.alive_lease = -1;
  EXPECT_THROW(c.validate(), std::invalid_argument);
  c.fallback.alive_lease = 0;
  c.period_s = 0.0;
  EXPECT_THROW(c.validate(), std::invalid_argument);
}

core::Scenario three_robots() {
  core::Scenario sc;
  sc.robots = {{0, 0, 0}, {-4, 2, 0}, {-8, 2, 0}, {-9, 0, 0}};
  sc.formation = {{1.0, 1.5707963267948966}, {1.0, 1.5707963267948966}};
  return sc;
}

StateSample sample(int robot, std::int64_t tick) {
  StateSample s;
  s.robot_id = robot;
  s.tick = tick;
  s.writer = 7;
  s.pose = {1.0, 2.0, 0.0};
  s.v = {0.5, 0.0};
  return s;
}

TEST(TrackerLiveness, RealtimeAliveWhileTheWriterIsThereSilentAtOnceWhenLost) {
  NeighbourTracker t(three_robots(), 2, TimeMode::kRealtime);
  t.on_sample(sample(1, 0), 0);
  for (std::int64_t p = 0; p <= 30; ++p) t.release(p, 0.0);
  // No sample since period 0, alive every period: bridged (30 <= silent_after 50) ...
  EXPECT_EQ(t.predecessor().alive, 30);
  EXPECT_FALSE(t.silent(Role::kPredecessor, 30));
  // ... and the view predicts 30 control periods ahead.
  EXPECT_NEAR(core::predicted_position(t.predecessor(), 30, t.fallback(), 0.02).x(), 1.3, 1e-12);
  // DDS liveliness lost: silent at once.
  t.on_writer_lost(1, "test");
  t.release(31, 0.0);
  EXPECT_TRUE(t.silent(Role::kPredecessor, 31));
}

TEST(TrackerLiveness, RealtimeCutLinkStopsTheHeartbeat) {
  core::Scenario sc = three_robots();
  sc.network.windows.push_back({1.0, 1e9, {"1->2"}, "loss 100%"});
  NeighbourTracker t(sc, 2, TimeMode::kRealtime);
  // Periods of 20 ms; the link is cut from t = 1 s (period 50).
  for (std::int64_t p = 0; p < 80; ++p) {
    const double now = 0.02 * static_cast<double>(p);
    t.on_sample(sample(1, p), p, now);
    t.release(p, now);
  }
  // Last heartbeat: period 49. The last sample (tick 49, pushed at 0.98 s) is released
  // by the queue in period 50, and an arrival is a sign of life too: silent from
  // 50 + 10 + 1 = 61 on.
  EXPECT_EQ(t.predecessor().alive, 49);
  EXPECT_EQ(t.predecessor().tick, 49);
  EXPECT_EQ(t.predecessor().received, 50);
  EXPECT_FALSE(t.silent(Role::kPredecessor, 60));
  EXPECT_TRUE(t.silent(Role::kPredecessor, 61));
}

TEST(LinkReceiverHeartbeat, OnlyACutStopsIt) {
  EXPECT_TRUE(netem::is_cut(netem::parse_spec("loss 100%")));
  EXPECT_TRUE(netem::is_cut(netem::parse_spec("delay 50ms loss 100%")));
  EXPECT_FALSE(netem::is_cut(netem::parse_spec("loss 99%")));
  EXPECT_FALSE(netem::is_cut(netem::parse_spec("loss gemodel 5% 20%")));
  EXPECT_FALSE(netem::is_cut(netem::parse_spec("")));
  // 50 % loss: samples go missing, the heartbeat is there every step.
  core::Scenario sc = three_robots();
  sc.network.default_spec = "loss 50%";
  sc.network.windows.push_back({0.5, 1e9, {"1->2"}, "loss 100%"});
  netem::Network net(netem::network_config(sc), sc.n());
  netem::LinkReceiver rx(net, 1, 2, sc.dt);
  std::int64_t missing = 0;
  for (std::int64_t k = 0; k < 50; ++k) {
    const HeldSample& h = rx.on_step(k, held(Vec2(double(k), 0.0), Vec2::Zero(), k, k));
    EXPECT_EQ(h.alive, k);
    if (h.received != k) ++missing;
  }
  EXPECT_GT(missing, 10);  // about 25 of 50 lost
  // Cut from t = 0.5 s (step 50): the heartbeat stays at 49.
  for (std::int64_t k = 50; k < 60; ++k) {
    EXPECT_EQ(rx.on_step(k, held(Vec2(double(k), 0.0), Vec2::Zero(), k, k)).alive, 49);
  }
}

}  // namespace
}  // namespace cefc::agent
