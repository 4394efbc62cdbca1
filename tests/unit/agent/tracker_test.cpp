// NeighbourTracker: per-writer epochs (a neighbour restarted after its writer was lost), ordering, non-finite
// samples, foreign samples, liveliness loss and staleness -> silent, stale events.
#include <gtest/gtest.h>

#include <limits>

#include "agent/neighbour_tracker.hpp"
#include "agent_test_support.hpp"

namespace cefc::agent {
namespace {

using test::sample;
using test::three_robots;

TEST(NeighbourTracker, RestartedNeighbourWithTicksFromZeroIsAcceptedAtOnce) {
  const auto sc = three_robots();
  for (const TimeMode mode : {TimeMode::kRealtime, TimeMode::kLockstep}) {
    NeighbourTracker t(sc, 2, mode);
    for (std::int64_t k = 0; k <= 40; ++k) ASSERT_EQ(t.on_sample(sample(1, k, 7), k), Intake::kAccepted);
    // The same writer going back is out of order ...
    EXPECT_EQ(t.on_sample(sample(1, 0, 7), 41), Intake::kOutOfOrder);
    // ... once its liveliness is lost, a new writer (the restarted robot 1) starting at
    // tick 0 is accepted at once.
    t.on_writer_lost(1, "DDS liveliness lost", 7);
    EXPECT_EQ(t.on_sample(sample(1, 0, 8, 5.0), 41), Intake::kAccepted);
    EXPECT_EQ(t.on_sample(sample(1, 1, 8, 6.0), 42), Intake::kAccepted);
    EXPECT_EQ(t.counters(Role::kPredecessor).dropped_out_of_order, 1);
    EXPECT_EQ(t.counters(Role::kPredecessor).received, 44);
    EXPECT_EQ(t.counters(Role::kPredecessor).writer_restarts, 1);
    if (mode == TimeMode::kRealtime) {
      EXPECT_EQ(t.predecessor().tick, 1);
      EXPECT_EQ(t.predecessor().received, 42);
      EXPECT_EQ(t.predecessor().p.x(), 6.0);
      EXPECT_FALSE(t.silent(Role::kPredecessor, 42));
    }
  }
}

TEST(NeighbourTracker, OutOfOrderNonFiniteAndForeignSamplesAreDroppedAndCounted) {
  NeighbourTracker t(three_robots(), 2, TimeMode::kRealtime);
  EXPECT_EQ(t.on_sample(sample(3, 5, 1), 5), Intake::kAccepted);
  EXPECT_EQ(t.on_sample(sample(3, 4, 1), 5), Intake::kOutOfOrder);
  EXPECT_EQ(t.on_sample(sample(3, 5, 1), 5), Intake::kOutOfOrder);  // not increasing
  auto bad = sample(3, 6, 1);
  bad.v.x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(t.on_sample(bad, 6), Intake::kNonFinite);
  bad = sample(3, 7, 1);
  bad.pose.theta = std::numeric_limits<double>::infinity();
  EXPECT_EQ(t.on_sample(bad, 7), Intake::kNonFinite);
  EXPECT_EQ(t.on_sample(sample(0, 1, 1), 7), Intake::kForeign);  // robot 0 is not 2's neighbour
  const auto& c = t.counters(Role::kFollower);
  EXPECT_EQ(c.received, 5);
  EXPECT_EQ(c.dropped_out_of_order, 2);
  EXPECT_EQ(c.dropped_nonfinite, 2);
  EXPECT_EQ(t.foreign_samples(), 1);
  // The held sample is still the tick-5 one.
  ASSERT_NE(t.follower(), nullptr);
  EXPECT_EQ(t.follower()->tick, 5);
}

TEST(NeighbourTracker, StalenessMakesANeighbourSilentAfterSilentAfterPeriods) {
  NeighbourTracker t(three_robots(), 2, TimeMode::kRealtime);
  EXPECT_TRUE(t.silent(Role::kPredecessor, 0));  // never heard of
  t.on_sample(sample(1, 0, 1), 5);
  EXPECT_FALSE(t.silent(Role::kPredecessor, 5));
  EXPECT_FALSE(t.silent(Role::kPredecessor, 8));  // 8 - 5 = silent_after
  EXPECT_TRUE(t.silent(Role::kPredecessor, 9));
}

TEST(NeighbourTracker, LivelinessLossMakesTheNeighbourSilentAtOnceAndASampleBringsItBack) {
  MemorySink sink;
  NeighbourTracker t(three_robots(), 2, TimeMode::kRealtime, &sink);
  t.on_sample(sample(3, 10, 4), 10);
  EXPECT_FALSE(t.silent(Role::kFollower, 10));
  t.on_writer_lost(3, "DDS liveliness lost");
  EXPECT_TRUE(t.silent(Role::kFollower, 10));
  t.on_writer_lost(3, "again");  // once
  t.on_writer_lost(7, "not a neighbour");
  ASSERT_EQ(sink.events.size(), 1u);
  EXPECT_EQ(sink.events[0].kind, EventKind::kWriterLost);
  EXPECT_EQ(sink.events[0].robot, 3);
  // The same writer's next tick brings it back.
  EXPECT_EQ(t.on_sample(sample(3, 11, 4), 11), Intake::kAccepted);
  EXPECT_FALSE(t.silent(Role::kFollower, 11));
  ASSERT_EQ(sink.events.size(), 2u);
  EXPECT_EQ(sink.events[1].kind, EventKind::kWriterBack);
}

TEST(NeighbourTracker, StaleEventsCountEntriesIntoHoldAndTail) {
  NeighbourTracker t(three_robots(), 2, TimeMode::kRealtime);
  t.note_mode(core::ViewMode::kTail);
  t.note_mode(core::ViewMode::kTail);
  t.note_mode(core::ViewMode::kNormal);
  t.note_mode(core::ViewMode::kHold);
  t.note_mode(core::ViewMode::kTail);
  EXPECT_EQ(t.counters(Role::kFollower).stale_events, 2);
  EXPECT_EQ(t.counters(Role::kPredecessor).stale_events, 1);
}

TEST(NeighbourTracker, LockstepBuffersAheadAndTakesTickK) {
  NeighbourTracker t(three_robots(), 2, TimeMode::kLockstep);
  t.on_sample(sample(1, 0, 1, 1.0));
  t.on_sample(sample(1, 1, 1, 2.0));  // one step ahead
  EXPECT_FALSE(t.has_tick(0));        // the follower's s_3(0) is missing
  t.on_sample(sample(3, 0, 1, 3.0));
  ASSERT_TRUE(t.has_tick(0));
  t.take_lockstep(0);
  EXPECT_EQ(t.predecessor().p.x(), 1.0);
  EXPECT_EQ(t.predecessor().tick, 0);
  EXPECT_EQ(t.follower()->p.x(), 3.0);
  EXPECT_FALSE(t.has_tick(1));
  t.on_sample(sample(3, 1, 1, 4.0));
  ASSERT_TRUE(t.has_tick(1));
  t.take_lockstep(1);
  EXPECT_EQ(t.predecessor().p.x(), 2.0);
  EXPECT_EQ(t.predecessor().received, 1);
}

TEST(NeighbourTracker, RejectsARobotOutsideTheChain) {
  EXPECT_THROW(NeighbourTracker(three_robots(), 0, TimeMode::kLockstep), std::invalid_argument);
  EXPECT_THROW(NeighbourTracker(three_robots(), 4, TimeMode::kLockstep), std::invalid_argument);
}

}  // namespace
}  // namespace cefc::agent
