// The fleet embedding (deploy/fleet): a manager driving FollowerControllers gives the
// Simulator's trajectory bit for bit, and the controller's fallback is the shared one.
#include <gtest/gtest.h>

#include <limits>
#include <vector>

#include "deploy/fleet/embed_example.hpp"
#include "deploy/fleet/follower_controller.hpp"
#include "sim/simulator.hpp"

namespace cefc::fleet {
namespace {

struct Recorder : sim::StepSink {
  std::vector<example::FleetStep> steps;
  void on_step(const sim::StepView& s) override {
    example::FleetStep f;
    f.k = s.k;
    f.t = s.t;
    for (int i = 0; i <= s.n; ++i) {
      f.p.push_back(s.poses[i].position());
      f.v.push_back(s.v_applied[i]);
    }
    steps.push_back(f);
  }
};

void expect_same_run(const core::Scenario& sc, std::int64_t steps) {
  core::Scenario short_sc = sc;
  short_sc.duration = static_cast<double>(steps) * sc.dt;
  ASSERT_EQ(short_sc.steps(), steps);
  Recorder sim_rec;
  sim::simulate(short_sc, &sim_rec);
  ASSERT_EQ(sim_rec.steps.size(), static_cast<size_t>(steps));
  std::int64_t k_seen = 0;
  example::run_fleet(short_sc, steps, [&](const example::FleetStep& f) {
    const auto& s = sim_rec.steps[static_cast<size_t>(f.k)];
    ASSERT_EQ(f.t, s.t);
    for (size_t i = 0; i < s.p.size(); ++i) {
      // Exact equality: the same operations in the same order (bit for bit).
      ASSERT_EQ(f.p[i].x(), s.p[i].x()) << "k " << f.k << " robot " << i;
      ASSERT_EQ(f.p[i].y(), s.p[i].y()) << "k " << f.k << " robot " << i;
      ASSERT_EQ(f.v[i].x(), s.v[i].x()) << "k " << f.k << " robot " << i;
      ASSERT_EQ(f.v[i].y(), s.v[i].y()) << "k " << f.k << " robot " << i;
    }
    ++k_seen;
  });
  EXPECT_EQ(k_seen, steps);
}

TEST(FleetExample, PaperScenarioEqualsSimulatorBitForBit) {
  // 2500 steps = 25 s: saturation at the start (|e| = 4 m, k = 1 -> v clipped at 1 m/s)
  // and the first turn of the reference at 20 s.
  expect_same_run(core::Scenario{}, 2500);
}

TEST(FleetExample, LongerChainsAndEveryLawEqualSimulator) {
  core::Scenario sc;
  sc.robots = {{0, 0, 0}, {-4, 2, 0}, {-8, 2, 0}, {-9, 0, 0}, {-12, 3, 0}};
  sc.formation = {{1.0, 1.5707963267948966}, {1.0, 3.14159}, {2.0, -1.0}};
  for (const auto kind : {core::LawKind::kBaseline, core::LawKind::kCoupled, core::LawKind::kAdaptive}) {
    sc.law.kind = kind;
    SCOPED_TRACE(core::to_string(kind));
    expect_same_run(sc, 600);
  }
}

TEST(FollowerController, SilentFollowerMakesTheRobotTheTailAndSilentPredecessorHolds) {
  FollowerConfig c;
  c.law.kind = core::LawKind::kCoupled;
  c.law.q = 1.0;
  c.law.k = 1.0;
  c.limits.v_max = std::numeric_limits<double>::infinity();
  c.fallback.silent_after = 3;
  c.offset = {0.0, 1.0};
  c.offset_follower = {0.0, 1.0};
  FollowerController r(c);
  // Predecessor at (0, 0), v (0.5, 0); follower at (0, 2) exactly in place, v (0, 0).
  r.on_predecessor({{0.0, 0.0}, {0.5, 0.0}, 10, 10});
  r.on_follower({{0.0, 2.0}, {0.0, 0.0}, 10, 10});
  // Self at (0, 0.5): e = (0,0) + (0,1) - (0,0.5) = (0, 0.5); e_f = (0, 0.5)+(0,1)-(0,2) = (0,-0.5)
  // E = e - q e_f = (0, 1); v = (v_pred + q v_f)/(1+q) + k E = (0.25, 0) + (0, 1) = (0.25, 1).
  auto cmd = r.update({0.0, 0.5}, 10);
  EXPECT_EQ(cmd.mode, core::ViewMode::kNormal);
  EXPECT_NEAR(cmd.v_world.x(), 0.25, 1e-12);
  EXPECT_NEAR(cmd.v_world.y(), 1.0, 1e-12);
  // Follower silent after 3 steps without a sample: the tail law, v = v_pred + k e = (0.5, 0.5).
  r.on_predecessor({{0.0, 0.0}, {0.5, 0.0}, 14, 14});
  cmd = r.update({0.0, 0.5}, 14);
  EXPECT_EQ(cmd.mode, core::ViewMode::kTail);
  EXPECT_NEAR(cmd.v_world.x(), 0.5, 1e-12);
  EXPECT_NEAR(cmd.v_world.y(), 0.5, 1e-12);
  // An out-of-order (older) predecessor sample is ignored; then the predecessor goes silent.
  r.on_predecessor({{9.0, 9.0}, {9.0, 9.0}, 12, 15});
  cmd = r.update({0.0, 0.5}, 18);
  EXPECT_EQ(cmd.mode, core::ViewMode::kHold);
  EXPECT_EQ(cmd.v_world, core::Vec2::Zero());
}

TEST(FollowerController, NonFiniteInputGivesStatusAndZeroCommand) {
  FollowerController r(FollowerConfig{});
  r.on_predecessor({{std::numeric_limits<double>::quiet_NaN(), 0.0}, {0.0, 0.0}, 0, 0});
  r.on_follower({{0.0, 0.0}, {0.0, 0.0}, 0, 0});
  const auto cmd = r.update({0.0, 0.0}, 0);
  EXPECT_EQ(cmd.status, core::LawStatus::kNonFiniteInput);
  EXPECT_EQ(cmd.v_world, core::Vec2::Zero());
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
  EXPECT_THROW(FollowerController{c}, std::invalid_argument);
}

}  // namespace
}  // namespace cefc::fleet
