// RealtimeLoop over the in-memory transport with a manual clock: a lost follower makes
// robot 1 the tail, its restart (a new writer whose ticks start at 0) is accepted at
// once; a state taken before start() does not stall the sample-level network's link;
// run() ends on the stop signal and counts missed periods of a late clock.
#include <gtest/gtest.h>

#include <memory>
#include <thread>

#include "agent/in_memory_transport.hpp"
#include "agent/realtime_loop.hpp"

namespace cefc::agent {
namespace {

struct ManualClock final : Clock {
  mutable std::int64_t t = 1'000'000'000;
  std::int64_t per_read_ns = 0;   // time passing per reading (run() makes progress)
  std::int64_t jump_once_ns = 0;  // added on the next sleep (a late wake-up)
  std::int64_t now_ns() const override { return t += per_read_ns; }
  void sleep_until(std::int64_t t_ns) override {
    t = std::max(t, t_ns) + std::exchange(jump_once_ns, 0);
  }
};

// Period p of the plant: robot 0's state and robot 1's pose, stamped now.
void publish_plant_period(InMemoryBus& bus, const ManualClock& clock, const core::Scenario& sc, std::int64_t p) {
  StateSample s0;
  s0.robot_id = 0;
  s0.tick = p;
  s0.stamp_ns = clock.t;
  bus.publish_state(s0);
  bus.publish_pose({1, p, clock.t, sc.robots[1]});
}

TEST(RealtimeLoop, LostFollowerMakesTheTailAndItsRestartIsAcceptedAtOnce) {
  const core::Scenario sc;  // 2 robots
  InMemoryBus bus(2);
  ManualClock clock;
  MemorySink sink1, sink2;
  auto end1 = bus.connect(1);
  auto end2 = bus.connect(2);
  const RealtimeOptions opt;
  RealtimeLoop r1(sc, 1, *end1, clock, sink1, opt);
  auto r2 = std::make_unique<RealtimeLoop>(sc, 2, *end2, clock, sink2, opt);
  r1.start();
  r2->start();
  std::int64_t p2 = 0;
  const auto period = [&](std::int64_t p, bool robot2) {
    publish_plant_period(bus, clock, sc, p);
    bus.publish_pose({2, p, clock.t, sc.robots[2]});
    EXPECT_TRUE(r1.update(p));
    if (robot2) {
      EXPECT_TRUE(r2->update(p2++));
    }
    clock.t += r1.period_ns();
    return r1.follower().last().mode;
  };
  // Period 0: robot 2's first state goes out after robot 1's step, so robot 1 starts as
  // the tail (a neighbour never heard of is silent).
  EXPECT_EQ(period(0, true), core::ViewMode::kTail);
  for (std::int64_t p = 1; p < 5; ++p) EXPECT_EQ(period(p, true), core::ViewMode::kNormal);
  EXPECT_EQ(period(5, true), core::ViewMode::kNormal);
  // Robot 2's writer is lost: robot 1 acts as the tail at once.
  bus.lose_writer(2);
  EXPECT_EQ(period(6, false), core::ViewMode::kTail);
  EXPECT_EQ(period(7, false), core::ViewMode::kTail);
  // Robot 2 restarts: a new endpoint (a new writer) and a new loop from period 0.
  end2 = bus.connect(2);
  r2 = std::make_unique<RealtimeLoop>(sc, 2, *end2, clock, sink2, opt);
  r2->start();
  p2 = 0;
  EXPECT_EQ(period(8, true), core::ViewMode::kTail);  // robot 2's period-0 state comes after
  EXPECT_EQ(period(9, true), core::ViewMode::kNormal);
  const Summary s = r1.summary();
  EXPECT_EQ(s.tail_periods, 4);  // periods 0, 6, 7, 8
  ASSERT_EQ(s.neighbours.size(), 2u);
  EXPECT_EQ(s.neighbours[1].robot, 2);
  EXPECT_EQ(s.neighbours[1].counters.stale_events, 2);  // entries into tail: 0 and 6
  EXPECT_EQ(s.neighbours[1].counters.dropped_out_of_order, 0);
  EXPECT_EQ(s.steps, 10);
  EXPECT_EQ(sink1.rows.size(), 10u);
}

// The sample-level network's clock starts with the loop (start(): the plant's first
// pose), and its model never lets time run backwards. A neighbour's state taken before
// start() (robot 0's states can arrive before the first pose) must be decided at the
// model's t = 0, not at the host clock's uptime: once a link model has seen that late a
// time, it queues every later sample behind it, and the predecessor stays silent for the
// whole run (seen: robot 1 held 1250 of 1250 periods, 1000 of robot 0's samples queued at
// exit, the rest dropped at the queue limit).
TEST(RealtimeLoop, AStateTakenBeforeTheStartDoesNotStallTheLinkIntoThisRobot) {
  core::Scenario sc;  // 2 robots
  sc.network.default_spec = "delay 20ms";
  InMemoryBus bus(2);
  ManualClock clock;
  clock.t = 1'000'000'000'000;  // a host up for 1000 s
  MemorySink sink;
  auto end = bus.connect(1);
  RealtimeLoop loop(sc, 1, *end, clock, sink, RealtimeOptions{});
  publish_plant_period(bus, clock, sc, 0);
  EXPECT_TRUE(loop.update(0));  // robot 0's state taken before the start
  loop.start();
  for (std::int64_t p = 1; p <= 50; ++p) {
    clock.t += loop.period_ns();
    publish_plant_period(bus, clock, sc, p);
    EXPECT_TRUE(loop.update(p));
  }
  EXPECT_EQ(loop.follower().last().mode, core::ViewMode::kTail);  // robot 0 heard (no robot 2)
  const Summary s = loop.summary();
  ASSERT_FALSE(s.links.empty());
  for (const auto& l : s.links) {
    if (l.from != 0) continue;
    EXPECT_GE(l.counters.delivered, 50u);
    ASSERT_TRUE(l.queued_at_exit.has_value());
    EXPECT_LE(*l.queued_at_exit, 2u);  // 20 ms: at most the last sample still in flight
  }
  EXPECT_LE(s.hold_periods, 3);  // until robot 0's first sample is through the 20 ms
}

TEST(RealtimeLoop, RunCountsMissedPeriodsAndEndsOnTheStopSignal) {
  const core::Scenario sc;
  InMemoryBus bus(2);
  ManualClock clock;
  MemorySink sink;
  auto end = bus.connect(1);
  RealtimeOptions opt;
  opt.control_hz = 50.0;
  opt.plant_hz = 200.0;
  // One pose only, on a clock that runs ahead: the plant-silence rule must not end the
  // run before the stop signal (safety_test.cpp checks that rule).
  opt.plant_silence = std::chrono::hours(1);
  RealtimeLoop loop(sc, 1, *end, clock, sink, opt);
  bus.publish_pose({1, 0, clock.t, sc.robots[1]});
  clock.per_read_ns = 1'000'000;
  clock.jump_once_ns = 45'000'000;  // the first sleep wakes 45 ms late: >= 2 periods skipped
  std::atomic<bool> stop{false};
  std::thread stopper([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    bus.publish_stop();
  });
  EXPECT_EQ(loop.run(stop), RunEnd::kDone);
  stopper.join();
  const Summary s = loop.summary();
  // Late by more than 45 ms - 20 ms = 25 ms: late / 20 ms + 1 >= 2 periods skipped.
  ASSERT_FALSE(s.late_events.empty());
  EXPECT_GE(s.late_events[0].skipped, 2);
  EXPECT_GE(s.late_events[0].late_us, 25000);
  std::int64_t skipped = 0;
  for (const auto& e : s.late_events) skipped += e.skipped;
  EXPECT_EQ(s.missed_periods, skipped);
  EXPECT_GT(s.pose_wait_timeouts, 0);  // no fresh pose after the first
  EXPECT_EQ(s.pose_triggered, 0);
}

}  // namespace
}  // namespace cefc::agent
