// agent::Follower (agent/follower.hpp): the lifecycle, time on the host's clock, robot 0
// from the reference, and bad input, against hand-checked numbers.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "agent/follower.hpp"

namespace cefc::agent {
namespace {

// Robot 1 behind robot 0 by L = (-1, 0), baseline law v_1 = v_0 + k e_1 (eq. 19), k = 1,
// robot 0 from the reference v_0 = (0.5, 0), starting at the origin.
FollowerSetup one_robot() {
  FollowerSetup s;
  s.follower.law.kind = core::LawKind::kBaseline;
  s.follower.law.k = 1.0;
  s.follower.limits.v_max = 10.0;
  s.follower.period_s = 0.02;
  s.follower.robot = 1;
  s.follower.has_follower = false;
  s.follower.offset = {-1.0, 0.0};
  s.follower.reference = {core::ReferenceSegment{}};
  s.follower.reference[0].v = {0.5, 0.0};
  s.robot0_from_reference = true;
  return s;
}

TEST(HostFollower, FirstCommandIsTheBaselineLawByHand) {
  Follower f;
  f.configure(one_robot());
  f.activate(100.0);                 // any host clock: period 0 starts here
  f.on_pose(100.0, {-2.0, 0.0});
  const FollowerCommand c = f.update(100.0, 0.02);
  ASSERT_TRUE(c.ok()) << c.error;
  // e_1 = p_0 + L - p_1 = (0,0) + (-1,0) - (-2,0) = (1, 0); v = (0.5,0) + 1 (1,0).
  EXPECT_DOUBLE_EQ(c.v.x(), 1.5);
  EXPECT_DOUBLE_EQ(c.v.y(), 0.0);
  EXPECT_DOUBLE_EQ(c.law.e.x(), 1.0);
  EXPECT_DOUBLE_EQ(f.published().v.x(), 1.5);
}

// The loops' path (LoopShell, the simulator): step() by period index on held samples
// gives the host path's numbers bit for bit: robot 0 at (0, 0) moving (0.5, 0), robot 1
// at (-2, 0) -> e_1 = (1, 0), v = (1.5, 0), as above.
TEST(HostFollower, LoopPathIsTheSameStepAsTheHostPath) {
  FollowerSetup s = one_robot();
  s.robot0_from_reference = false;
  Follower f;
  f.configure(s);
  core::HeldSample r0;
  r0.p = {0.0, 0.0};
  r0.v = {0.5, 0.0};
  r0.tick = 0;
  r0.received = 0;
  // Not active yet: zero command, held.
  EXPECT_EQ(f.step({-2.0, 0.0}, r0, nullptr, 0).mode, core::ViewMode::kHold);
  EXPECT_EQ(f.step({-2.0, 0.0}, r0, nullptr, 0).v_world, core::Vec2::Zero());
  f.activate(0.0);
  const FollowerOutput& o = f.step({-2.0, 0.0}, r0, nullptr, 0);
  EXPECT_DOUBLE_EQ(o.v_world.x(), 1.5);
  EXPECT_DOUBLE_EQ(o.v_world.y(), 0.0);
  EXPECT_DOUBLE_EQ(o.law.e.x(), 1.0);
  EXPECT_EQ(f.last().v_world, o.v_world);

  Follower h;  // the host path on the same inputs
  h.configure(s);
  h.activate(0.0);
  h.on_pose(0.0, {-2.0, 0.0});
  h.on_predecessor(0.0, NeighbourState{r0.p, r0.v, {}});
  const FollowerCommand c = h.update(0.0, 0.02);
  ASSERT_TRUE(c.ok()) << c.error;
  EXPECT_EQ(c.v, o.v_world);
  EXPECT_EQ(h.hold_steps(), 0);
}

TEST(HostFollower, RobotZeroFromTheReferenceConvergesInAHostLoop) {
  Follower f;
  f.configure(one_robot());
  core::Vec2 p{-3.0, 2.0};
  double t = 7.0;
  f.activate(t);
  FollowerCommand c;
  for (int k = 0; k < 2000; ++k, t += 0.02) {  // 40 s of the host's 50 Hz loop
    f.on_pose(t, p);
    c = f.update(t, 0.02);
    ASSERT_TRUE(c.ok()) << c.error;
    p += 0.02 * c.v;                            // the host's own drive
  }
  // Robot 0 has moved 0.5 m/s for 40 s: at (20, 0); robot 1 1 m behind it.
  EXPECT_NEAR(c.law.e.norm(), 0.0, 0.01);
  EXPECT_NEAR(p.x(), 20.0 - 1.0, 0.02);
  EXPECT_NEAR(p.y(), 0.0, 0.01);
}

TEST(HostFollower, InactiveOrBadTimeCommandsZeroWithAReason) {
  Follower f;
  FollowerCommand c = f.update(0.0, 0.02);
  EXPECT_FALSE(c.ok());
  EXPECT_NE(c.error.find("not active"), std::string::npos) << c.error;
  EXPECT_EQ(c.v, core::Vec2::Zero());
  f.configure(one_robot());
  EXPECT_NE(f.update(0.0, 0.02).error.find("not active"), std::string::npos);
  f.activate(0.0);
  EXPECT_NE(f.update(0.0, 0.02).error.find("no pose"), std::string::npos);
  f.on_pose(0.0, {0.0, 0.0});
  ASSERT_TRUE(f.update(0.0, 0.02).ok());
  c = f.update(0.0, 0.02);  // the same time again
  EXPECT_NE(c.error.find("time must increase"), std::string::npos) << c.error;
  EXPECT_EQ(c.v, core::Vec2::Zero());
  EXPECT_EQ(f.published().v, core::Vec2::Zero());
  EXPECT_NE(f.update(0.1, -1.0).error.find("period > 0"), std::string::npos);
  f.deactivate();
  EXPECT_EQ(f.state(), Follower::State::kInactive);
  EXPECT_FALSE(f.update(1.0, 0.02).ok());
  f.reset();
  EXPECT_EQ(f.state(), Follower::State::kUnconfigured);
  EXPECT_THROW(f.activate(0.0), std::logic_error);
}

TEST(HostFollower, BadSetupNamesTheFieldValueAndRange) {
  Follower f;
  FollowerSetup s = one_robot();
  s.follower.law.k = -2.0;
  try {
    f.configure(s);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("law.k"), std::string::npos) << m;
    EXPECT_NE(m.find("-2"), std::string::npos) << m;
  }
  EXPECT_EQ(f.state(), Follower::State::kUnconfigured);
  s = one_robot();
  s.follower.robot = 2;
  s.follower.has_follower = false;
  EXPECT_THROW(f.configure(s), std::invalid_argument);  // robot 0 is only robot 1's predecessor
  s = one_robot();
  s.follower.reference.clear();
  EXPECT_THROW(f.configure(s), std::invalid_argument);
}

TEST(HostFollower, SilentPredecessorHoldsAndCommandsZero) {
  FollowerSetup s = one_robot();
  s.robot0_from_reference = false;  // robot 0's states come from the host's messaging
  Follower f;
  f.configure(s);
  f.activate(0.0);
  f.on_pose(0.0, {-2.0, 0.0});
  f.on_predecessor(0.0, NeighbourState{{0.0, 0.0}, {0.5, 0.0}, {}});
  ASSERT_TRUE(f.update(0.0, 0.02).ok());
  EXPECT_DOUBLE_EQ(f.update(0.02, 0.02).v.x() > 0.0, true);
  // No new predecessor state for more than fallback.silent_after (50) periods: hold.
  const FollowerCommand c = f.update(0.02 * 52, 0.02);
  EXPECT_EQ(c.mode, core::ViewMode::kHold);
  EXPECT_EQ(c.v, core::Vec2::Zero());
}

}  // namespace
}  // namespace cefc::agent
