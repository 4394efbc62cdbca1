// Issue 9 on the agent side, DDS-free over the in-memory transport: writer pinning (a
// second live writer's samples unused and counted; the restart after the pinned writer's
// loss accepted), plausibility bounds from the scenario (implausible states dropped), the
// stop tick only from the plant's writer, and plant silence (zero command, RunEnd
// kPlantSilent, exit code 1) in lockstep and realtime.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <limits>
#include <memory>
#include <thread>

#include "agent/in_memory_transport.hpp"
#include "agent/lockstep_driver.hpp"
#include "agent/neighbour_tracker.hpp"
#include "agent/realtime_loop.hpp"
#include "agent_test_support.hpp"

namespace cefc::agent {
namespace {

using test::sample;

using std::chrono::milliseconds;

// Extent 9 m (robot 3 at x = -9), v_max 1 m/s, reference 0.5 m/s, 80 s:
// speed bound 10 x max(1, 0.5) = 10 m/s per axis, position bound 9 + 80 x 10 = 809 m.
core::Scenario three_robots() {
  core::Scenario sc = test::three_robots();
  sc.reference = {{std::numeric_limits<double>::infinity(), core::Vec2(0.5, 0.0)}};
  sc.duration = 80.0;
  return sc;
}

TEST(WriterPinning, ASecondLiveWritersSamplesAreUnusedAndCounted) {
  const auto sc = three_robots();
  for (const TimeMode mode : {TimeMode::kRealtime, TimeMode::kLockstep}) {
    MemorySink sink;
    NeighbourTracker t(sc, 2, mode, &sink);
    // The real robot 1 (writer 7) and a forger (writer 99) alternate; the forger's
    // samples at (100, 2) with ticks from 0 never reset the real writer's ordering.
    for (std::int64_t k = 0; k < 10; ++k) {
      ASSERT_EQ(t.on_sample(sample(1, k, 7, 1.0 + 0.1 * static_cast<double>(k)), k), Intake::kAccepted);
      ASSERT_EQ(t.on_sample(sample(1, k, 99, 100.0), k), Intake::kForeignWriter);
    }
    const auto& c = t.counters(Role::kPredecessor);
    EXPECT_EQ(c.received, 20);
    EXPECT_EQ(c.foreign_writer, 10);
    EXPECT_EQ(c.dropped_out_of_order, 0);
    if (mode == TimeMode::kRealtime) {
      EXPECT_EQ(t.predecessor().tick, 9);
      EXPECT_DOUBLE_EQ(t.predecessor().p.x(), 1.9);
    } else {
      for (std::int64_t k = 0; k < 10; ++k) ASSERT_EQ(t.on_sample(sample(3, k, 5)), Intake::kAccepted);
      ASSERT_TRUE(t.has_tick(9));
      t.take_lockstep(9);
      EXPECT_DOUBLE_EQ(t.predecessor().p.x(), 1.9);
    }
    // The forger leaving (its liveliness lost) does not make robot 1 silent.
    t.on_writer_lost(1, "DDS liveliness lost", 99);
    EXPECT_EQ(c.writer_losses, 0);
    EXPECT_EQ(t.on_sample(sample(1, 10, 7), 10), Intake::kAccepted);
    std::int64_t foreign_events = 0;
    for (const auto& e : sink.events) foreign_events += e.kind == EventKind::kForeignWriter ? 1 : 0;
    EXPECT_EQ(foreign_events, 10);
  }
}

TEST(WriterPinning, RestartAfterLivelinessLossIsAcceptedAndTheOldWriterIsForeign) {
  MemorySink sink;
  NeighbourTracker t(three_robots(), 2, TimeMode::kRealtime, &sink);
  for (std::int64_t k = 0; k < 5; ++k) ASSERT_EQ(t.on_sample(sample(3, k, 7), k), Intake::kAccepted);
  // A new writer while 7 is live: not used.
  EXPECT_EQ(t.on_sample(sample(3, 0, 8, 4.0), 5), Intake::kForeignWriter);
  t.on_writer_lost(3, "DDS liveliness lost", 7);
  ASSERT_NE(t.follower(), nullptr);
  EXPECT_TRUE(t.silent(Role::kFollower, 5));
  // The restart: writer 8 from tick 0 is pinned and used at once.
  EXPECT_EQ(t.on_sample(sample(3, 0, 8, 4.0), 6), Intake::kAccepted);
  EXPECT_EQ(t.follower()->tick, 0);
  EXPECT_DOUBLE_EQ(t.follower()->p.x(), 4.0);
  EXPECT_FALSE(t.silent(Role::kFollower, 6));
  // A late sample of the old writer is now the foreign one.
  EXPECT_EQ(t.on_sample(sample(3, 6, 7), 6), Intake::kForeignWriter);
  const auto& c = t.counters(Role::kFollower);
  EXPECT_EQ(c.writer_restarts, 1);
  EXPECT_EQ(c.writer_losses, 1);
  EXPECT_EQ(c.foreign_writer, 2);
  bool restart_event = false;
  for (const auto& e : sink.events) restart_event |= e.kind == EventKind::kWriterRestart && e.robot == 3;
  EXPECT_TRUE(restart_event);
}

// After the pinned writer's loss only a writer that announced readiness as the robot is
// pinned. A restarted agent's first states may come before its announcement: dropped, not
// counted, while it announces within the grace (100 periods); a writer that never does
// is counted as foreign once the grace is over, and again in the summary if the run ends
// first.
TEST(WriterPinning, AfterALossOnlyAnAnnouncedWriterIsPinnedAndAStrangerIsForeignAfterTheGrace) {
  MemorySink sink;
  NeighbourTracker t(three_robots(), 2, TimeMode::kRealtime, &sink);
  for (std::int64_t k = 0; k < 5; ++k) ASSERT_EQ(t.on_sample(sample(3, k, 7), k), Intake::kAccepted);
  t.on_writer_lost(3, "DDS liveliness lost", 7);
  const auto unannounced = [](std::int64_t k, std::uint64_t w) {
    StateSample s = sample(3, k, w, 4.0);
    s.announced = false;
    return s;
  };
  // Writer 8, not announced yet: 3 samples dropped, not (yet) counted.
  for (std::int64_t k = 0; k < 3; ++k) EXPECT_EQ(t.on_sample(unannounced(k, 8), 5 + k), Intake::kForeignWriter);
  t.release(8, 0.0);
  EXPECT_EQ(t.counters(Role::kFollower).foreign_writer, 0);
  // Its announcement arrived: the next sample pins it as the restart; nothing foreign.
  EXPECT_EQ(t.on_sample(sample(3, 3, 8, 4.0), 9), Intake::kAccepted);
  EXPECT_EQ(t.counters(Role::kFollower).writer_restarts, 1);
  t.release(200, 0.0);
  EXPECT_EQ(t.counters(Role::kFollower).foreign_writer, 0);

  // Writer 8 lost too; writer 9 never announces: counted once 100 periods have passed.
  t.on_writer_lost(3, "DDS liveliness lost", 8);
  for (std::int64_t k = 0; k < 4; ++k) EXPECT_EQ(t.on_sample(unannounced(k, 9), 300 + k), Intake::kForeignWriter);
  t.release(398, 0.0);
  EXPECT_EQ(t.counters(Role::kFollower).foreign_writer, 0);
  t.release(400, 0.0);
  EXPECT_EQ(t.counters(Role::kFollower).foreign_writer, 4);
  EXPECT_EQ(t.counters(Role::kFollower).writer_restarts, 1);
  // A stranger still within its grace when the run ends is foreign in the summary.
  EXPECT_EQ(t.on_sample(unannounced(4, 10), 401), Intake::kForeignWriter);
  Summary s;
  t.report(s);
  ASSERT_EQ(s.neighbours.size(), 2u);
  EXPECT_EQ(s.neighbours[1].counters.foreign_writer, 5);
  std::int64_t events = 0;
  for (const auto& e : sink.events) events += e.kind == EventKind::kForeignWriter ? 1 : 0;
  EXPECT_EQ(events, 1);
}

TEST(WriterPinning, TheWriterMatchedAtStartUpIsPinnedBeforeAnySample) {
  NeighbourTracker t(three_robots(), 2, TimeMode::kLockstep);
  t.pin_writer(1, 7);
  t.pin_writer(1, 99);  // one is pinned already: no change
  t.pin_writer(5, 99);  // not a neighbour
  // A forger's samples that were waiting before the run: never pinned, never used.
  EXPECT_EQ(t.on_sample(sample(1, 0, 99, 100.0)), Intake::kForeignWriter);
  EXPECT_EQ(t.on_sample(sample(1, 0, 7)), Intake::kAccepted);
  EXPECT_EQ(t.counters(Role::kPredecessor).foreign_writer, 1);
  EXPECT_EQ(t.counters(Role::kPredecessor).writer_restarts, 0);
}

// Robot 3's identity (its writer may publish in robot/3 only) publishing a state that
// claims robot 1: dropped before pinning, so it is not used even after robot 1's real
// writer is lost, when the next good sample of "robot 1" would be pinned as its restart.
TEST(Partition, AStateClaimingAnotherRobotThanItsPartitionsIsDroppedEvenAfterALoss) {
  for (const TimeMode mode : {TimeMode::kRealtime, TimeMode::kLockstep}) {
    MemorySink sink;
    NeighbourTracker t(three_robots(), 2, mode, &sink);
    auto in_partition = [](StateSample s, int partition) {
      s.partition = partition;
      return s;
    };
    t.pin_writer(1, 7);
    EXPECT_EQ(t.on_sample(in_partition(sample(1, 0, 7), 1), 0), Intake::kAccepted);
    EXPECT_EQ(t.on_sample(in_partition(sample(1, 0, 66, 100.0), 3), 0), Intake::kWrongPartition);
    t.on_writer_lost(1, "DDS liveliness lost", 7);
    // Without the partition check this would be pinned as robot 1's restart.
    EXPECT_EQ(t.on_sample(in_partition(sample(1, 0, 66, 100.0), 3), 1), Intake::kWrongPartition);
    EXPECT_EQ(t.on_sample(in_partition(sample(1, 1, 66, 100.0), StateSample::kNoRobotPartition), 1),
              Intake::kWrongPartition);
    const auto& c = t.counters(Role::kPredecessor);
    EXPECT_EQ(c.wrong_partition, 3);
    EXPECT_EQ(c.writer_restarts, 0);
    if (mode == TimeMode::kRealtime) {
      EXPECT_TRUE(t.silent(Role::kPredecessor, 1));
    }
    // Robot 1's real restart, in its own partition, is pinned; unset partitions
    // (a transport that routes by robot_id) are not checked.
    EXPECT_EQ(t.on_sample(in_partition(sample(1, 0, 8), 1), 2), Intake::kAccepted);
    EXPECT_EQ(t.on_sample(sample(3, 0, 5), 2), Intake::kAccepted);
    EXPECT_EQ(c.writer_restarts, 1);
    std::int64_t events = 0;
    for (const auto& e : sink.events) events += e.kind == EventKind::kWrongPartition && e.robot == 1 && e.a != 1;
    EXPECT_EQ(events, 3);
  }
}

TEST(Plausibility, BoundsFollowFromTheScenarioAndImplausibleStatesAreDropped) {
  const auto sc = three_robots();
  const StateBounds b = state_bounds(sc);
  EXPECT_DOUBLE_EQ(b.speed, 10.0);
  EXPECT_DOUBLE_EQ(b.position, 809.0);
  NeighbourTracker t(sc, 2, TimeMode::kRealtime);
  EXPECT_EQ(t.on_sample(sample(1, 0, 7, 809.0, 10.0), 0), Intake::kAccepted);
  EXPECT_EQ(t.on_sample(sample(1, 1, 7, 809.5), 1), Intake::kImplausible);
  EXPECT_EQ(t.on_sample(sample(1, 2, 7, 1e300), 2), Intake::kImplausible);
  EXPECT_EQ(t.on_sample(sample(1, 3, 7, -1e300), 3), Intake::kImplausible);
  EXPECT_EQ(t.on_sample(sample(1, 4, 7, 1.0, 10.5), 4), Intake::kImplausible);
  EXPECT_EQ(t.on_sample(sample(1, 5, 7, 1.0, -1e300), 5), Intake::kImplausible);
  EXPECT_EQ(t.counters(Role::kPredecessor).implausible, 5);
  EXPECT_EQ(t.predecessor().tick, 0);  // still the good one
  // An implausible first sample of a new writer does not pin it.
  NeighbourTracker u(sc, 2, TimeMode::kRealtime);
  EXPECT_EQ(u.on_sample(sample(1, 0, 99, 1e300), 0), Intake::kImplausible);
  EXPECT_EQ(u.on_sample(sample(1, 0, 7), 0), Intake::kAccepted);
  EXPECT_EQ(u.on_sample(sample(1, 1, 99), 1), Intake::kForeignWriter);
  // No limit: 1e3 m/s ceiling.
  auto nolimit = sc;
  nolimit.limits.v_max = std::numeric_limits<double>::infinity();
  EXPECT_DOUBLE_EQ(state_bounds(nolimit).speed, 1e3);
}

TEST(StopTick, ForeignStopIsIgnoredInLockstepAndRealtime) {
  const core::Scenario sc;  // 2 robots
  {
    InMemoryBus bus(sc.n());
    auto end = bus.connect(1);
    MemorySink sink;
    LockstepDriver d(sc, 1, *end, sink);
    std::atomic<bool> stop{false};
    bus.publish_stop(12345);  // forged
    EXPECT_EQ(d.run(stop, milliseconds(150)), RunEnd::kTimeout);
    EXPECT_EQ(d.summary().rejected_stop_ticks, 1);
    bus.publish_stop();  // the plant's
    EXPECT_EQ(d.run(stop, milliseconds(60000)), RunEnd::kDone);
    EXPECT_EQ(d.summary().rejected_stop_ticks, 1);
  }
  {
    InMemoryBus bus(sc.n());
    auto end = bus.connect(1);
    MonotonicClock clock;
    MemorySink sink;
    RealtimeLoop r(sc, 1, *end, clock, sink, RealtimeOptions{});
    r.start();
    bus.publish_stop(12345);
    EXPECT_TRUE(r.update(0));
    bus.publish_stop(777);
    EXPECT_TRUE(r.update(1));
    EXPECT_EQ(r.summary().rejected_stop_ticks, 2);
    bus.publish_stop();
    EXPECT_FALSE(r.update(2));
  }
}

// Two lockstep robots of the paper's scenario on the in-memory bus, and an ideal plant's
// part of steps 0..steps-1 (robot 0's state, each robot's pose; robot 2's pose only up
// to step last_pose2), each driver advancing until it used what came; the commands are
// integrated by eq. (5) (so each agent's model of its plant holds) and kept in `cmds`.
struct TwoRobotLockstep {
  const core::Scenario sc;  // 2 robots
  InMemoryBus bus{sc.n()};
  std::unique_ptr<InMemoryTransport> e1 = bus.connect(1), e2 = bus.connect(2);
  MemorySink s1, s2;
  LockstepDriver d1{sc, 1, *e1, s1};
  LockstepDriver d2{sc, 2, *e2, s2};
  std::vector<core::Pose2> pose = sc.robots;
  std::vector<CommandSample> cmds;

  void serve_steps(std::int64_t steps, std::int64_t last_pose2) {
    for (std::int64_t k = 0; k < steps; ++k) {
      StateSample s0;
      s0.robot_id = 0;
      s0.tick = k;
      s0.pose = sc.robots[0];
      bus.publish_state(s0);
      bus.publish_pose({1, k, 0, pose[1]});
      if (k <= last_pose2) bus.publish_pose({2, k, 0, pose[2]});
      for (int j = 0; j < 4; ++j) {
        d1.advance();
        d2.advance();
      }
      const std::size_t first = cmds.size();
      bus.take_commands(cmds);
      for (std::size_t c = first; c < cmds.size(); ++c) {
        auto& p = pose[static_cast<std::size_t>(cmds[c].robot_id)];
        p.x += sc.dt * cmds[c].v_world.x();
        p.y += sc.dt * cmds[c].v_world.y();
      }
    }
  }
};

// The plant serves robot 1 for a few steps, then falls silent.
TEST(PlantSilence, LockstepAgentStopsItsRobotAndEndsNonZero) {
  TwoRobotLockstep f;
  InMemoryBus& bus = f.bus;
  LockstepDriver& d1 = f.d1;
  MemorySink& s1 = f.s1;
  f.serve_steps(3, /*last_pose2=*/2);
  ASSERT_EQ(d1.step(), 3);
  std::vector<CommandSample> cmds = f.cmds;
  ASSERT_EQ(cmds.size(), 6u);
  double moving = 0.0;  // robot 1 moves at first
  for (const auto& c : cmds) moving = std::max(moving, c.robot_id == 1 ? c.v_world.norm() : 0.0);
  EXPECT_GT(moving, 0.1);
  std::atomic<bool> stop{false};
  const auto t0 = std::chrono::steady_clock::now();
  const RunEnd end = d1.run(stop, milliseconds(60000), milliseconds(200));
  const auto took = std::chrono::steady_clock::now() - t0;
  EXPECT_EQ(end, RunEnd::kPlantSilent);
  EXPECT_EQ(exit_code(end), 1);
  EXPECT_GE(took, milliseconds(200));
  cmds.clear();
  bus.take_commands(cmds);
  ASSERT_EQ(cmds.size(), 1u);
  EXPECT_EQ(cmds[0].robot_id, 1);
  EXPECT_EQ(cmds[0].tick, 3);
  EXPECT_EQ(cmds[0].v_world, core::Vec2::Zero());
  const Summary s = d1.summary();
  EXPECT_TRUE(s.plant_silent);
  EXPECT_EQ(s.plant_silent_ms, 200);
  ASSERT_FALSE(s1.events.empty());
  EXPECT_EQ(s1.events.back().kind, EventKind::kPlantSilent);
  EXPECT_EQ(s1.events.back().b, 200);
}

// The plant stops in the middle of step 0: robot 1's pose and robot 0's state are out,
// robot 2's pose is not, so robot 2's state of step 0 (sent on its pose; later states go
// out one step early, LockstepDriver) never comes. Robot 1 is stopped at the
// plant-silence bound (not only at the step timeout or the plant's lease).
TEST(PlantSilence, LockstepAgentStopsWhenThePlantStopsMidStep) {
  TwoRobotLockstep f;
  InMemoryBus& bus = f.bus;
  LockstepDriver& d1 = f.d1;
  f.serve_steps(1, /*last_pose2=*/-1);  // step 0: the plant dies after robot 1's pose
  ASSERT_EQ(d1.step(), 0);
  ASSERT_TRUE(d1.waiting_for_neighbours());
  ASSERT_TRUE(f.cmds.empty());
  std::atomic<bool> stop{false};
  const RunEnd end = d1.run(stop, milliseconds(3000), milliseconds(200));
  EXPECT_EQ(end, RunEnd::kPlantSilent) << "robot 1 waited for its neighbour until the step timeout";
  std::vector<CommandSample> cmds;
  bus.take_commands(cmds);
  ASSERT_EQ(cmds.size(), 1u);
  EXPECT_EQ(cmds[0].tick, 0);
  EXPECT_EQ(cmds[0].v_world, core::Vec2::Zero());
  EXPECT_TRUE(d1.summary().plant_silent);
  EXPECT_EQ(d1.summary().plant_silent_ms, 200);
}

// After step 0 a robot's state of step k goes out with its command of step k-1, before
// the plant's pose k: a plant that dies after robot 1's pose of step 1 still lets robot
// 1 finish step 1 (robot 2's state of step 1 is in); robot 1 is then stopped waiting for
// pose 2, with a zero command of tick 2.
TEST(PlantSilence, LockstepNeighbourStateIsOutBeforeThePlantsPose) {
  TwoRobotLockstep f;
  LockstepDriver& d1 = f.d1;
  f.serve_steps(2, /*last_pose2=*/0);
  EXPECT_EQ(d1.step(), 2);
  EXPECT_FALSE(d1.waiting_for_neighbours());
  EXPECT_EQ(f.d2.step(), 1);
  EXPECT_EQ(d1.summary().prediction_misses, 0);
  EXPECT_EQ(d1.summary().predicted_states, 2);
  std::atomic<bool> stop{false};
  EXPECT_EQ(d1.run(stop, milliseconds(3000), milliseconds(200)), RunEnd::kPlantSilent);
  std::vector<CommandSample> cmds;
  f.bus.take_commands(cmds);
  ASSERT_EQ(cmds.size(), 1u);
  EXPECT_EQ(cmds[0].tick, 2);
  EXPECT_EQ(cmds[0].v_world, core::Vec2::Zero());
}

struct SteppingClock final : Clock {
  mutable std::int64_t t = 1'000'000'000;
  std::int64_t now_ns() const override { return t += 1'000'000; }  // 1 ms per reading
  void sleep_until(std::int64_t t_ns) override { t = std::max(t, t_ns); }
};

TEST(PlantSilence, RealtimeAgentStopsItsRobotAndEndsNonZero) {
  const core::Scenario sc;
  InMemoryBus bus(sc.n());
  auto end = bus.connect(1);
  SteppingClock clock;
  MemorySink sink;
  RealtimeOptions opt;
  opt.plant_silence = milliseconds(100);  // 5 control periods of 20 ms
  RealtimeLoop loop(sc, 1, *end, clock, sink, opt);
  bus.publish_pose({1, 0, clock.t, sc.robots[1]});  // one pose, then nothing
  std::atomic<bool> stop{false};
  std::atomic<bool> done{false};
  std::thread guard([&] {  // bounds the test if the rule fails
    for (int j = 0; j < 200 && !done.load(); ++j) std::this_thread::sleep_for(milliseconds(50));
    stop.store(true);
  });
  const RunEnd e = loop.run(stop);
  done.store(true);
  guard.join();
  EXPECT_EQ(e, RunEnd::kPlantSilent);
  EXPECT_EQ(exit_code(e), 1);
  std::vector<CommandSample> cmds;
  bus.take_commands(cmds);
  const Summary s = loop.summary();
  // One command per period stepped, then the stop command.
  ASSERT_EQ(cmds.size(), static_cast<std::size_t>(s.steps) + 1);
  EXPECT_EQ(cmds.back().v_world, core::Vec2::Zero());
  EXPECT_EQ(cmds.back().tick, 0);
  EXPECT_TRUE(s.plant_silent);
  // Stopped after 100 ms of silence, within one more period: 5 or 6 periods stepped.
  EXPECT_GE(s.steps, 5);
  EXPECT_LE(s.steps, 7);
  ASSERT_FALSE(sink.events.empty());
  EXPECT_EQ(sink.events.back().kind, EventKind::kPlantSilent);
  EXPECT_GT(sink.events.back().a, 100);
}

// The plant, played by the clock: a fresh pose at every sleep of the loop, except over a
// 0.5 s stall of the agent itself (one sleep that wakes 0.5 s late, as after SIGSTOP) and the
// sleep after it: the poses the plant sent during the stall reach the reader only after
// the loop's first look at the plant (the agent's DDS receive threads were stalled too
// and run later on a busy host). The agent must not read its own stall as the plant's
// silence (bound 0.2 s); a plant that really stays silent after the resume still stops it.
struct StallingPlantClock final : Clock {
  InMemoryBus* bus = nullptr;
  mutable std::int64_t t = 1'000'000'000;
  int sleeps = 0, stall_at = 10, silent_from = -1, stop_at = 40;
  std::int64_t now_ns() const override { return t += 1'000'000; }  // 1 ms per reading
  void sleep_until(std::int64_t t_ns) override {
    t = std::max(t, t_ns);
    ++sleeps;
    if (sleeps == stall_at) t += 500'000'000;
    const bool quiet = sleeps == stall_at || sleeps == stall_at + 1 || (silent_from >= 0 && sleeps >= silent_from);
    if (!quiet) bus->publish_pose({1, sleeps, t, core::Scenario{}.robots[1]});
    if (sleeps == stop_at) bus->publish_stop();
  }
};

// Runs robot 1's realtime loop (plant silence 200 ms) on `bus` against a clock that plays
// the plant, after one first pose; its end and summary.
std::pair<RunEnd, Summary> run_robot1(InMemoryBus& bus, Clock& clock, MemorySink& sink) {
  const core::Scenario sc;
  auto end = bus.connect(1);
  RealtimeOptions opt;
  opt.plant_silence = milliseconds(200);
  RealtimeLoop loop(sc, 1, *end, clock, sink, opt);
  bus.publish_pose({1, 0, clock.now_ns(), sc.robots[1]});
  std::atomic<bool> stop{false};
  const RunEnd e = loop.run(stop);
  return {e, loop.summary()};
}

// Runs robot 1's realtime loop against StallingPlantClock; its end and summary.
std::pair<RunEnd, Summary> run_with_own_stall(int silent_from) {
  InMemoryBus bus(core::Scenario{}.n());
  StallingPlantClock clock;
  clock.bus = &bus;
  clock.silent_from = silent_from;
  clock.stop_at = silent_from >= 0 ? 1000 : 40;
  MemorySink sink;
  return run_robot1(bus, clock, sink);
}

TEST(PlantSilence, RealtimeAgentsOwnStallIsNotThePlantsSilence) {
  const auto [end, s] = run_with_own_stall(-1);
  EXPECT_EQ(end, RunEnd::kDone) << "the agent read its own 0.5 s stall as a silent plant";
  EXPECT_FALSE(s.plant_silent);
  EXPECT_GE(s.missed_periods, 24);  // 0.5 s of 20 ms periods
}

TEST(PlantSilence, RealtimePlantSilentAfterTheAgentsOwnStallStillStopsIt) {
  // No pose after the stall at all: silent 0.2 s after the resume.
  const auto [end, s] = run_with_own_stall(10);
  EXPECT_EQ(end, RunEnd::kPlantSilent);
  EXPECT_TRUE(s.plant_silent);
}

// The plant, played by the clock: a pose at every sleep of the loop (tick = the sleep's
// number); from sleep `forge_from` on, a forged pose of tick 10^12 follows each real one
// (a transport that cannot tell writers apart: the tick is the only test left).
struct ForgingPlantClock final : Clock {
  InMemoryBus* bus = nullptr;
  mutable std::int64_t t = 1'000'000'000;
  int sleeps = 0, forge_from = 5, stop_at = 40;
  std::int64_t now_ns() const override { return t += 1'000'000; }  // 1 ms per reading
  void sleep_until(std::int64_t t_ns) override {
    t = std::max(t, t_ns);
    ++sleeps;
    bus->publish_pose({1, sleeps, t, core::Scenario{}.robots[1]});
    if (sleeps >= forge_from) bus->publish_pose({1, 1'000'000'000'000, t, core::Pose2{50.0, 50.0, 0.0}});
    if (sleeps == stop_at) bus->publish_stop();
  }
};

// A pose far beyond the plant's clock (its first pose's tick + the plant periods since +
// 1 s of them) is dropped and counted (implausible_poses, an attack): it never becomes
// the newest pose that would hide every real one, so the loop neither calls the plant
// silent nor answers the forged tick. Without the rule the loop stops its robot as
// "plant silent" 200 ms after the first forged pose.
TEST(PoseGuard, APoseFarAheadOfThePlantsClockIsDroppedAndTheRealOnesStayInUse) {
  InMemoryBus bus(core::Scenario{}.n());
  ForgingPlantClock clock;
  clock.bus = &bus;
  MemorySink sink;
  const auto [e, s] = run_robot1(bus, clock, sink);
  EXPECT_EQ(e, RunEnd::kDone);
  EXPECT_FALSE(s.plant_silent);
  EXPECT_EQ(s.implausible_poses, clock.stop_at - clock.forge_from + 1);
  std::vector<CommandSample> cmds;
  bus.take_commands(cmds);
  ASSERT_FALSE(cmds.empty());
  for (const auto& c : cmds) ASSERT_LE(c.tick, clock.stop_at) << "a command answered the forged pose";
  EXPECT_GE(cmds.back().tick, clock.stop_at - 2);  // the real poses were used to the end
  int events = 0;
  for (const auto& ev : sink.events) events += ev.kind == EventKind::kImplausiblePose ? 1 : 0;
  EXPECT_EQ(events, 1);  // the first one logged, every one counted
}

}  // namespace
}  // namespace cefc::agent
