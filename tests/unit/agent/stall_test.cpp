// A stalled agent is not a silent plant (RealtimeLoop's plant-silence rule, counted in
// the loop's own running time), on simulated time: a plant that sends robot 1's pose
// every 5 ms (200 Hz) of a fake clock, a transport whose wait() lets that time pass
// instead of sleeping, and stalls of the agent (its clock jumps by seconds in one sleep,
// as under SIGSTOP) after which the plant's poses are still in the receive path for a
// while. The loop carries on; a plant that really went silent is still found, after
// the whole bound counted from the wake-up; a loop that stalls on every period still
// finds a dead plant. Clocks: with the plant's and the neighbours' stamps from another
// clock (another host's CLOCK_MONOTONIC, an hour off either way) the rows' times, the
// neighbours' ages (from their arrival, counted in state_clock_mismatch) and the
// fallback are those of one clock, and the one-way pose age counts the mismatch instead
// of a latency.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <vector>

#include "agent/in_memory_transport.hpp"
#include "agent/realtime_loop.hpp"

namespace cefc::agent {
namespace {

constexpr std::int64_t kMs = 1'000'000;

// The plant and the passing of time. Poses of robot 1 every 5 ms (tick = time / 5 ms),
// and with `states` the states of robots 0 and 2 every 20 ms, stamped on the senders'
// clock (this one + stamp_offset_ns).
struct World final : Clock {
  World(InMemoryBus& b, const core::Scenario& s, std::atomic<bool>& st) : bus(b), sc(s), stop(st) {}
  InMemoryBus& bus;
  const core::Scenario& sc;
  std::atomic<bool>& stop;
  std::int64_t t = 1000 * kMs;
  std::int64_t next_pose = t, next_state = t;
  std::vector<int> stall_at;            // sleeps (1-based) during which the agent is frozen
  std::int64_t stall_ns = 2000 * kMs;
  std::int64_t backlog_ns = 30 * kMs;   // after a stall: the poses still in the receive path
  std::int64_t every_sleep_extra_ns = 0;  // every sleep wakes this late (a loop that always stalls)
  std::int64_t plant_dies_at = INT64_MAX;  // no pose after this time
  std::int64_t stamp_offset_ns = 0;
  bool states = false;
  int sleeps = 0, stop_after = 200;
  std::int64_t quiet_until = 0, woke_last = 0;

  std::int64_t now_ns() const override { return t; }
  void sleep_until(std::int64_t t_ns) override {
    ++sleeps;
    for (int s : stall_at) {
      if (s != sleeps) continue;
      // Frozen: the plant goes on, its poses queue up behind the frozen receive path
      // and come only backlog_ns after the wake-up.
      t += stall_ns;
      next_pose = t + backlog_ns;
      next_state = t + backlog_ns;
      woke_last = t;
    }
    advance(std::max(t, t_ns) + every_sleep_extra_ns);
    if (sleeps >= stop_after) stop.store(true);
  }
  // Time passes to t2: what the plant and the neighbours send meanwhile is delivered.
  void advance(std::int64_t t2) {
    for (; next_pose <= t2; next_pose += 5 * kMs) {
      if (next_pose <= plant_dies_at) bus.publish_pose({1, next_pose / (5 * kMs), next_pose + stamp_offset_ns, sc.robots[1]});
    }
    for (; states && next_state <= t2; next_state += 20 * kMs) publish_states(next_state);
    t = std::max(t, t2);
  }
  void publish_states(std::int64_t at) {
    for (int r : {0, 2}) {
      StateSample st;
      st.robot_id = r;
      st.tick = at / (20 * kMs);
      st.stamp_ns = at + stamp_offset_ns;
      st.pose = sc.robots[static_cast<std::size_t>(r)];
      bus.publish_state(st);
    }
  }
};

// The in-memory transport whose wait lets the world's time pass instead of sleeping.
class SimTransport final : public Transport {
 public:
  SimTransport(Transport& inner, World& w) : in_(inner), w_(w) {}
  void poll(Inbox& in, unsigned channels) override { in_.poll(in, channels); }
  void wait(std::chrono::nanoseconds timeout, unsigned) override { w_.advance(w_.t + std::max<std::int64_t>(timeout.count(), 1000)); }
  bool send_command(const CommandSample& c) override { return in_.send_command(c); }
  bool send_state(const StateSample& s) override { return in_.send_state(s); }
  std::uint64_t plant_tick_writer() const override { return in_.plant_tick_writer(); }

 private:
  Transport& in_;
  World& w_;
};

struct Fixture {
  core::Scenario sc;  // the paper's: robot 1 between robot 0 and robot 2
  InMemoryBus bus{2};
  std::atomic<bool> stop{false};
  World world{bus, sc, stop};
  std::unique_ptr<InMemoryTransport> end = bus.connect(1);
  SimTransport tr{*end, world};
  MemorySink sink;
  RealtimeOptions opt;  // 50 Hz, 200 Hz, plant_silence 1 s
  std::vector<CommandSample> commands;
  Summary summary;

  RunEnd run() {
    RealtimeLoop loop(sc, 1, tr, world, sink, opt);
    world.advance(world.t);  // the first pose (and states)
    const RunEnd e = loop.run(stop);
    summary = loop.summary();
    bus.take_commands(commands);
    return e;
  }
};

TEST(Stall, AStallOfTheAgentIsNotAPlantSilence) {
  for (const std::int64_t stall_ms : {500, 1200, 2000, 5000}) {
    Fixture f;
    f.world.stall_ns = stall_ms * kMs;
    f.world.stall_at = {20, 60, 100};
    EXPECT_EQ(f.run(), RunEnd::kDone) << "stall of " << stall_ms << " ms read as a silent plant";
    EXPECT_FALSE(f.summary.plant_silent);
    // The loop went on on its grid: each stall a late wake-up of about its length.
    ASSERT_GE(f.summary.late_events.size(), 3u);
    EXPECT_GE(f.summary.late_events.back().late_us, stall_ms * 1000 - 40'000);  // less its period
    EXPECT_GE(f.summary.missed_periods, 3 * (stall_ms / 20 - 1));
    // And commanded on fresh poses after the last stall.
    ASSERT_FALSE(f.commands.empty());
    EXPECT_GT(f.commands.back().tick, f.world.woke_last / (5 * kMs)) << "no command after the last stall";
    EXPECT_GT(f.summary.steps, 150);
  }
}

TEST(Stall, APlantSilentAfterTheStallIsStillFoundAfterTheWholeBound) {
  Fixture f;
  f.world.stall_at = {20};
  f.world.plant_dies_at = f.world.t + 19 * 20 * kMs;  // its last pose before the stall
  EXPECT_EQ(f.run(), RunEnd::kPlantSilent);
  EXPECT_TRUE(f.summary.plant_silent);
  ASSERT_FALSE(f.sink.events.empty());
  EXPECT_EQ(f.sink.events.back().kind, EventKind::kPlantSilent);
  // Counted from the wake-up (of the stall only kStallPeriods periods count): found
  // between 1 s - 100 ms and 1 s + a period after it, with a zero command.
  EXPECT_GE(f.world.t - f.world.woke_last, 900 * kMs);
  EXPECT_LE(f.world.t - f.world.woke_last, 1040 * kMs);
  ASSERT_FALSE(f.commands.empty());
  EXPECT_EQ(f.commands.back().v_world, core::Vec2::Zero());
}

TEST(Stall, ALoopThatStallsEveryPeriodStillFindsADeadPlant) {
  Fixture f;
  f.world.every_sleep_extra_ns = 300 * kMs;  // each period wakes 300 ms late
  f.world.plant_dies_at = f.world.t + 50 * kMs;
  EXPECT_EQ(f.run(), RunEnd::kPlantSilent) << "a dead plant hidden by a stalling loop";
  // 100 ms (kStallPeriods periods) count per check: 1 s after about 10 checks, not 200.
  EXPECT_LE(f.world.sleeps, 14);
}

TEST(Clocks, AgesRowTimesAndFallbackAreOnTheLoopsOwnClock) {
  for (const std::int64_t offset_s : {0, 3600, -3600}) {
    Fixture f;
    f.world.states = true;
    f.world.stamp_offset_ns = offset_s * 1000 * kMs;
    f.world.stop_after = 100;
    EXPECT_EQ(f.run(), RunEnd::kDone) << "offset " << offset_s << " s";
    const Summary& s = f.summary;
    EXPECT_EQ(s.hold_periods, 0) << "offset " << offset_s << " s";
    EXPECT_EQ(s.tail_periods, 0) << "offset " << offset_s << " s";
    ASSERT_EQ(s.neighbours.size(), 2u);
    for (const auto& nb : s.neighbours) {
      EXPECT_EQ(nb.counters.stale_events, 0);
      // A state every period: held at most a period and the pose wait since it arrived.
      EXPECT_LE(nb.counters.max_age_ns, 45 * kMs) << "robot " << nb.robot << ", offset " << offset_s << " s";
    }
    // t = the pose's plant time + its time since it arrived: within a period of its tick.
    ASSERT_GT(f.sink.rows.size(), 90u);
    for (const Row& r : f.sink.rows) {
      const double plant_time = 1e-9 * static_cast<double>(f.world.t);
      EXPECT_GE(r.t, 1.0) << "offset " << offset_s << " s";  // the world starts at 1 s
      EXPECT_LE(r.t, plant_time) << "offset " << offset_s << " s";
    }
    if (offset_s == 0) {
      EXPECT_EQ(s.pose_age_clock_mismatch, 0);
      EXPECT_EQ(s.state_clock_mismatch, 0) << "one clock: the senders' stamps kept";
      EXPECT_GT(s.pose_age_ns.percentiles().samples, 90u);
    } else {
      EXPECT_GT(s.pose_age_clock_mismatch, 90) << "an hour's offset counted as a latency";
      // Two neighbours' states every 20 ms for 100 periods, each aged from its arrival.
      EXPECT_GT(s.state_clock_mismatch, 180) << "offset " << offset_s << " s";
      EXPECT_EQ(s.pose_age_ns.percentiles().samples, 0u);
    }
  }
}

}  // namespace
}  // namespace cefc::agent
