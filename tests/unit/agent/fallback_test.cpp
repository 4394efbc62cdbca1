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
  return HeldSample{p, v, tick, received, alive};
}

TEST(FallbackRule, DefaultsAreDocumented) {
  const FallbackPolicy pol;
  EXPECT_EQ(pol.silent_after, 50);
  EXPECT_EQ(pol.predict_horizon, 50);
  EXPECT_EQ(pol.alive_lease, 10);
  EXPECT_EQ(pol.predict, core::PredictModel::kReference);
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

TEST(FallbackRule, ReferencePredictionFollowsTheTurnAndIsExactForRobotZero) {
  // Robot 0 moves with (0.3, 0) until 20 s, then (0, 0.3); dt = 0.01. Its sample of
  // tick 1998 (p_0(1998), v_0(1997)) arrived at 1998 and nothing since: at step 2003 the
  // prediction (age 5) must be what robot 0's own integration gives, bit for bit.
  const core::ReferenceProfile ref({{20.0, Vec2(0.3, 0.0)}, {40.0, Vec2(0.0, 0.3)}});
  const FallbackPolicy pol;  // kReference, horizon 50
  EXPECT_EQ(pol.predict, core::PredictModel::kReference);
  Vec2 p0(5.0, 2.0);
  HeldSample s;
  for (std::int64_t k = 0; k <= 2002; ++k) {  // the simulator's integration of robot 0
    if (k == 1998) s = held(p0, ref.velocity(core::step_time(k - 1, 0.01)), k, k, k);
    p0 += 0.01 * ref.velocity(core::step_time(k, 0.01));  // p0 = p_0(k + 1)
  }
  const core::Predicted r = core::predict(s, 0, 2003, pol, 0.01, &ref);
  EXPECT_EQ(r.p, p0);                // p_0(2003), exactly
  EXPECT_EQ(r.v, Vec2(0.0, 0.3));    // v_0(2002), after the turn at step 2000
  // The constant model (and no reference) keeps going east: 5 * 0.01 * 0.3 = 0.015 m.
  const core::Predicted c = core::predict(s, 0, 2003, pol, 0.01, nullptr);
  EXPECT_EQ(c.v, Vec2(0.3, 0.0));
  FallbackPolicy cpol;
  cpol.predict = core::PredictModel::kConstant;
  EXPECT_EQ(core::predict(s, 0, 2003, cpol, 0.01, &ref).p, c.p);
  EXPECT_NEAR((c.p - r.p).x(), 0.009, 1e-12);  // 3 of the 5 steps went north
  // Robot j = 2 keeps its velocity relative to the reference, the turn 2 steps late:
  // held v_2(1997) = (0.35, 0.05) = r(1995) + (0.05, 0.05); v_2(2002) = r(2000) + dev.
  const HeldSample s2 = held(Vec2(1.0, 1.0), Vec2(0.35, 0.05), 1998, 1998, 1998);
  const core::Predicted r2 = core::predict(s2, 2, 2003, pol, 0.01, &ref);
  EXPECT_NEAR(r2.v.x(), 0.05, 1e-12);
  EXPECT_NEAR(r2.v.y(), 0.35, 1e-12);
  // p: steps 1998, 1999, 2000, 2001 use r(1996..1999) = (0.3, 0) + dev, 2002 uses r(2000).
  EXPECT_NEAR(r2.p.x(), 1.0 + 0.01 * (4 * 0.35 + 0.05), 1e-12);
  EXPECT_NEAR(r2.p.y(), 1.0 + 0.01 * (4 * 0.05 + 0.35), 1e-12);
  // The meet law's common velocity c moves with the reference the same way.
  HeldSample s3 = s2;
  s3.relay.c = Vec2(0.8, 0.1);
  s3.relay.F = Vec2(1.0, 2.0);
  const core::Predicted r3 = core::predict(s3, 2, 2003, pol, 0.01, &ref);
  EXPECT_NEAR(r3.relay.c.x(), 0.5, 1e-12);
  EXPECT_NEAR(r3.relay.c.y(), 0.4, 1e-12);
  EXPECT_EQ(r3.relay.F, Vec2(1.0, 2.0));  // chain sums as held
  // Age 0: the held sample as is, no arithmetic.
  EXPECT_EQ(core::predict(s2, 2, 1998, pol, 0.01, &ref).p, Vec2(1.0, 1.0));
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
  ASSERT_EQ(core::build_view(Vec2::Zero(), Vec2(0, 1), Vec2(1, 0), pred, &foll, 8, pol, core::ViewContext{1, 0.01, nullptr}, view),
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
