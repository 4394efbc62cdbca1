// core -> wire -> core must be exact to the bit, including values arithmetic would
// disturb: -0.0, subnormals, extremes, infinities and NaN payloads.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

#include "idl/adapter.hpp"
#include "idl/wire.hpp"
#include "test_support.hpp"

namespace cefc::idl {
namespace {

using agent::CommandSample;
using agent::PoseSample;
using agent::StateSample;
using agent::TickSample;
using dds::TopicTraits;
using dds::test::bits;

// Awkward doubles, each distinct in its bits.
double awkward(int i) {
  const double vals[] = {-0.0,
                         std::numeric_limits<double>::denorm_min(),
                         std::numeric_limits<double>::max(),
                         -std::numeric_limits<double>::infinity(),
                         std::bit_cast<double>(0x7ff8000000000abcULL),  // quiet NaN, payload
                         0.1,
                         -1.0 / 3.0,
                         1e-300,
                         6.02214076e23,
                         -2.5,
                         3.141592653589793,
                         1.0 + std::numeric_limits<double>::epsilon()};
  return vals[i % 12];
}

void expect_same(const core::Vec2& a, const core::Vec2& b) {
  EXPECT_EQ(bits(a.x()), bits(b.x()));
  EXPECT_EQ(bits(a.y()), bits(b.y()));
}

TEST(Adapter, RobotStateRoundTripIsBitExact) {
  for (int s = 0; s < 12; ++s) {
    StateSample in;
    in.robot_id = 7;
    in.tick = std::numeric_limits<std::int64_t>::max() - s;
    in.stamp_ns = -123456789012345LL;
    in.pose = {awkward(s), awkward(s + 1), awkward(s + 2)};
    in.v = {awkward(s + 3), awkward(s + 4)};
    core::LawOutput law;
    law.v = {1.0, 2.0};
    law.e = {awkward(s + 5), awkward(s + 6)};
    law.E = {awkward(s + 7), awkward(s + 8)};
    law.relay = core::Relay{{awkward(s + 10), awkward(s + 11)}, {awkward(s + 12), awkward(s + 13)},
                            {awkward(s + 14), awkward(s + 15)}};
    law.q = awkward(s + 9);
    in.set_law(law);

    const RobotStateMsg m = to_msg(in);
    EXPECT_EQ(bits(m.coupled_ex), bits(law.E.x()));
    const StateSample out = from_msg(m);
    EXPECT_EQ(out.robot_id, 7);
    EXPECT_EQ(out.tick, in.tick);
    EXPECT_EQ(out.stamp_ns, in.stamp_ns);
    EXPECT_EQ(bits(out.pose.x), bits(in.pose.x));
    EXPECT_EQ(bits(out.pose.y), bits(in.pose.y));
    EXPECT_EQ(bits(out.pose.theta), bits(in.pose.theta));
    expect_same(out.v, in.v);
    expect_same(out.e, law.e);
    expect_same(out.E, law.E);
    expect_same(out.relay.c, law.relay.c);  // the meet law's relay (set_law copies it)
    expect_same(out.relay.F, law.relay.F);
    expect_same(out.relay.B, law.relay.B);
    EXPECT_EQ(bits(out.q), bits(law.q));
  }
}

TEST(Adapter, PoseRoundTripIsBitExact) {
  PoseSample in;
  in.robot_id = -1;
  in.tick = 42;
  in.stamp_ns = 99;
  in.pose = {awkward(0), awkward(1), awkward(4)};
  in.v = {awkward(2), awkward(3)};
  const PoseSample out = from_msg(to_msg(in));
  EXPECT_EQ(out.robot_id, -1);
  EXPECT_EQ(out.tick, 42);
  EXPECT_EQ(out.stamp_ns, 99);
  EXPECT_EQ(bits(out.pose.x), bits(in.pose.x));
  EXPECT_EQ(bits(out.pose.y), bits(in.pose.y));
  EXPECT_EQ(bits(out.pose.theta), bits(in.pose.theta));
  expect_same(out.v, in.v);
}

TEST(Adapter, CommandRoundTripIsBitExact) {
  CommandSample in;
  in.robot_id = 3;
  in.tick = 1000;
  in.stamp_ns = 5;
  in.v_world = {awkward(5), awkward(6)};
  in.omega = awkward(7);
  const CommandMsg m = to_msg(in);
  EXPECT_EQ(bits(m.vy), bits(in.v_world.y()));
  const CommandSample out = from_msg(m);
  EXPECT_EQ(out.robot_id, 3);
  EXPECT_EQ(out.tick, 1000);
  EXPECT_EQ(out.stamp_ns, 5);
  expect_same(out.v_world, in.v_world);
  EXPECT_EQ(bits(out.omega), bits(in.omega));
}

TEST(Adapter, TickRoundTripIsBitExact) {
  TickSample in{123, core::step_time(123, 0.02), 77, true};
  const TickSample out = from_msg(to_msg(in));
  EXPECT_EQ(out.tick, 123);
  EXPECT_EQ(bits(out.t), bits(in.t));
  EXPECT_EQ(out.stamp_ns, 77);
  EXPECT_TRUE(out.stop);
}

TEST(Adapter, PartitionNames) {
  EXPECT_EQ(robot_partition(0), "robot/0");
  EXPECT_EQ(robot_partition(12), "robot/12");
}

TEST(Adapter, PlainAndWireTypesShareTopicAndDescriptor) {
  EXPECT_STREQ(TopicTraits<StateSample>::kTopicName, TopicTraits<RobotStateMsg>::kTopicName);
  EXPECT_EQ(TopicTraits<StateSample>::descriptor().get(), TopicTraits<RobotStateMsg>::descriptor().get());
  EXPECT_EQ(TopicTraits<TickSample>::descriptor().get(), &cefc_msgs_LockstepTick_desc);
  // Fixed-size wire types: no pointers to free (the descriptor's flag says so).
  EXPECT_NE(cefc_msgs_RobotState_desc.m_flagset & DDS_TOPIC_FIXED_SIZE, 0u);
  EXPECT_NE(cefc_msgs_VelocityCommand_desc.m_flagset & DDS_TOPIC_FIXED_SIZE, 0u);
}

}  // namespace
}  // namespace cefc::idl
