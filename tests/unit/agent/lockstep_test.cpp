// LockstepDriver over the in-memory transport, with an in-memory ideal plant: 2-3 robots
// reproduce sim::Simulator's rows bit for bit (memcmp), with and without an impaired
// sample-level network; and run() stepping on a transport's data callback (DdsTransport's
// listeners) without stepping on its own thread.
#include <gtest/gtest.h>

#include <atomic>
#include <cstring>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "agent/in_memory_transport.hpp"
#include "agent/lockstep_driver.hpp"
#include "core/reference.hpp"
#include "sim/netem_network.hpp"
#include "sim/simulator.hpp"

namespace cefc::agent {
namespace {

struct SimRows : sim::StepSink {
  std::vector<Row> rows;  // by step, then robot 1..n
  void on_step(const sim::StepView& s) override {
    for (int i = 1; i <= s.n; ++i) rows.push_back({s.t, i, s.poses[i], s.v_applied[i], s.law[i]});
  }
};

// The ideal plant and robot 0 of sim::Simulator, driving one LockstepDriver per robot
// from this thread (advance() never blocks). Rows by step, then robot.
std::vector<Row> run_lockstep(const core::Scenario& sc, std::vector<Summary>* summaries = nullptr) {
  const int n = sc.n();
  InMemoryBus bus(n);
  std::vector<std::unique_ptr<InMemoryTransport>> ends;
  std::vector<MemorySink> sinks(static_cast<size_t>(n));
  std::vector<std::unique_ptr<LockstepDriver>> drivers;
  for (int i = 1; i <= n; ++i) {
    ends.push_back(bus.connect(i));
    drivers.push_back(std::make_unique<LockstepDriver>(sc, i, *ends.back(), sinks[static_cast<size_t>(i - 1)]));
  }
  const core::ReferenceProfile ref(sc.reference);
  std::vector<core::Pose2> pose = sc.robots;
  core::Vec2 v0_prev = core::Vec2::Zero();
  std::vector<CommandSample> cmds;
  for (std::int64_t k = 0; k < sc.steps(); ++k) {
    StateSample s0;
    s0.robot_id = 0;
    s0.tick = k;
    s0.pose = pose[0];
    s0.v = v0_prev;
    bus.publish_state(s0);
    for (int i = 1; i <= n; ++i) bus.publish_pose({i, k, 0, pose[static_cast<size_t>(i)]});
    for (int round = 0; round < 4; ++round) {
      for (auto& d : drivers) {
        if (d->step() == k && d->advance() == LockstepDriver::Progress::kFailed) ADD_FAILURE();
      }
    }
    cmds.clear();
    bus.take_commands(cmds);
    EXPECT_EQ(cmds.size(), static_cast<size_t>(n)) << "step " << k;
    for (const auto& c : cmds) {
      EXPECT_EQ(c.tick, k);
      auto& p = pose[static_cast<size_t>(c.robot_id)];
      p.x += sc.dt * c.v_world.x();  // eq. (5), as Simulator::integrate
      p.y += sc.dt * c.v_world.y();
    }
    const core::Vec2 v0 = ref.velocity(core::step_time(k, sc.dt));
    pose[0].x += sc.dt * v0.x();
    pose[0].y += sc.dt * v0.y();
    v0_prev = v0;
  }
  std::vector<Row> rows;
  for (std::size_t j = 0; j < sinks[0].rows.size(); ++j) {
    for (auto& s : sinks) {
      if (j < s.rows.size()) rows.push_back(s.rows[j]);
    }
  }
  if (summaries) {
    for (auto& d : drivers) summaries->push_back(d->summary());
  }
  return rows;
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

void expect_same_rows(const std::vector<Row>& a, const std::vector<Row>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t j = 0; j < a.size(); ++j) {
    const Row& x = a[j];
    const Row& y = b[j];
    const double xs[] = {x.t, x.pose.x, x.pose.y, x.pose.theta, x.v.x(), x.v.y(), x.law.e.x(),
                         x.law.e.y(), x.law.E.x(), x.law.E.y(), x.law.q, x.law.v.x(), x.law.v.y()};
    const double ys[] = {y.t, y.pose.x, y.pose.y, y.pose.theta, y.v.x(), y.v.y(), y.law.e.x(),
                         y.law.e.y(), y.law.E.x(), y.law.E.y(), y.law.q, y.law.v.x(), y.law.v.y()};
    ASSERT_EQ(x.robot, y.robot) << "row " << j;
    for (std::size_t c = 0; c < std::size(xs); ++c) {
      ASSERT_TRUE(same_bits(xs[c], ys[c])) << "row " << j << " robot " << x.robot << " column "
                                           << c << ": " << xs[c] << " vs " << ys[c];
    }
  }
}

TEST(LockstepDriver, PaperScenarioEqualsSimulatorBitForBit) {
  core::Scenario sc;  // the paper's: 2 robots; 25 s cover the saturation and the first turn
  sc.duration = 25.0;
  SimRows sim_rows;
  sim::simulate(sc, &sim_rows);
  std::vector<Summary> sums;
  const auto rows = run_lockstep(sc, &sums);
  ASSERT_EQ(rows.size(), static_cast<size_t>(2 * sc.steps()));
  expect_same_rows(rows, sim_rows.rows);
  // Every state after s_i(0) went out one step early, with the pose the plant then gave
  // (none after the last step).
  for (const auto& s : sums) {
    EXPECT_EQ(s.predicted_states, sc.steps() - 1) << "robot " << s.robot;
    EXPECT_EQ(s.prediction_misses, 0) << "robot " << s.robot;
  }
}

// Plays robot 2 and the plant around one LockstepDriver (robot 1) and records what
// robot 1 sends to its follower.
struct StateSpy final : Inbox {
  std::vector<StateSample> states;
  void on_pose(const PoseSample&) override {}
  void on_state(const StateSample& s) override { states.push_back(s); }
  void on_writer_lost(int, const char*, std::uint64_t) override {}
  void on_stop(std::uint64_t) override {}
};

// Robot 1's step k on the bus: robot 0's and robot 2's states (at rest) and robot 1's
// pose p1.
void serve_robot1(InMemoryBus& bus, const core::Scenario& sc, std::int64_t k, const core::Pose2& p1) {
  for (int j : {0, 2}) {
    StateSample s;
    s.robot_id = j;
    s.tick = k;
    s.pose = sc.robots[static_cast<std::size_t>(j)];
    bus.publish_state(s);
  }
  bus.publish_pose({1, k, 0, p1});
}

// s_1(k+1) goes out at the end of step k with p_1(k) + dt v_1(k), before the plant's
// pose k+1. The plant then applies robot 1's command of step 3 as zero (as a plant that
// clamped or replaced it): pose 4 is not the model's, which is counted (one
// kPredictionMiss), and from then on robot 1's states carry the measured poses, sent
// after them.
TEST(LockstepDriver, StatesGoOutOneStepEarlyUntilThePlantIsNotTheModel) {
  const core::Scenario sc;  // the paper's: robots 1 and 2
  InMemoryBus bus(sc.n());
  auto e1 = bus.connect(1);
  auto e2 = bus.connect(2);
  MemorySink sink;
  LockstepDriver d(sc, 1, *e1, sink);
  StateSpy spy;
  core::Pose2 p1 = sc.robots[1];
  std::vector<CommandSample> cmds;
  for (std::int64_t k = 0; k < 8; ++k) {
    serve_robot1(bus, sc, k, p1);
    spy.states.clear();
    EXPECT_EQ(d.advance(), LockstepDriver::Progress::kStepped) << "step " << k;
    e2->poll(spy, kStates);
    cmds.clear();
    bus.take_commands(cmds);
    ASSERT_EQ(cmds.size(), 1u);
    const core::Vec2 v = k == 3 ? core::Vec2::Zero() : cmds[0].v_world;  // the plant's
    const core::Pose2 model{p1.x + sc.dt * cmds[0].v_world.x(), p1.y + sc.dt * cmds[0].v_world.y(), p1.theta};
    const core::Pose2 measured = p1;
    p1.x += sc.dt * v.x();
    p1.y += sc.dt * v.y();
    // What robot 2 got during step k: s_1(k) on pose k (step 0; and step 5, after the
    // miss at 4), then s_1(k+1) early (steps 0-3).
    std::vector<std::int64_t> ticks;
    for (const auto& s : spy.states) ticks.push_back(s.tick);
    if (k <= 3) {
      const std::vector<std::int64_t> want = k == 0 ? std::vector<std::int64_t>{0, 1} : std::vector<std::int64_t>{k + 1};
      ASSERT_EQ(ticks, want) << "step " << k;
      const StateSample& early = spy.states.back();
      EXPECT_EQ(early.pose.x, model.x);
      EXPECT_EQ(early.pose.y, model.y);
      EXPECT_EQ(early.v, cmds[0].v_world);
    } else if (k == 4) {
      EXPECT_TRUE(ticks.empty()) << "a state after the miss went out early";
    } else {
      ASSERT_EQ(ticks, std::vector<std::int64_t>{k}) << "step " << k;
      EXPECT_EQ(spy.states[0].pose.x, measured.x);  // the plant's pose k
      EXPECT_EQ(spy.states[0].pose.y, measured.y);
    }
  }
  const Summary s = d.summary();
  EXPECT_EQ(s.predicted_states, 4);  // ticks 1-4
  EXPECT_EQ(s.prediction_misses, 1);
  int misses = 0;
  for (const auto& e : sink.events) {
    if (e.kind == EventKind::kPredictionMiss) {
      ++misses;
      EXPECT_EQ(e.a, 4);
    }
  }
  EXPECT_EQ(misses, 1);
}

// A plant that starts its robot elsewhere than the scenario: no state goes out early.
TEST(LockstepDriver, APlantThatStartsElsewhereGetsNoEarlyStates) {
  const core::Scenario sc;
  InMemoryBus bus(sc.n());
  auto e1 = bus.connect(1);
  MemorySink sink;
  LockstepDriver d(sc, 1, *e1, sink);
  core::Pose2 p1 = sc.robots[1];
  p1.x += 0.5;
  for (std::int64_t k = 0; k < 3; ++k) {
    serve_robot1(bus, sc, k, p1);
    EXPECT_EQ(d.advance(), LockstepDriver::Progress::kStepped);
    std::vector<CommandSample> cmds;
    bus.take_commands(cmds);
    ASSERT_EQ(cmds.size(), 1u);
    p1.x += sc.dt * cmds[0].v_world.x();
    p1.y += sc.dt * cmds[0].v_world.y();
  }
  EXPECT_EQ(d.summary().predicted_states, 0);
  EXPECT_EQ(d.summary().prediction_misses, 0);
}

TEST(LockstepDriver, ThreeRobotsWithAnImpairedNetworkEqualSimulatorBitForBit) {
  core::Scenario sc;
  sc.robots = {{0, 0, 0}, {-4, 2, 0}, {-8, 2, 0}, {-9, 0, 0}};
  sc.formation = {{1.0, 1.5707963267948966}, {1.0, 3.14159}};
  sc.law.kind = core::LawKind::kAdaptive;
  sc.duration = 12.0;
  sc.record_every = 3;
  sc.network.default_spec = "delay 30ms 20ms loss 10%";
  sc.network.links["3->2"] = "loss 100%";  // robot 2's follower is silent: the tail
  sc.network.windows.push_back({4.0, 5.0, {"1->2"}, "loss 100%"});  // predecessor lost: hold
  sc.seed = 7;
  SimRows sim_rows;
  auto net = sim::make_sample_network(sc);
  const auto res = sim::Simulator(sc).run(&sim_rows, net.get());
  std::vector<Summary> sums;
  const auto rows = run_lockstep(sc, &sums);
  expect_same_rows(rows, sim_rows.rows);
  std::int64_t hold = 0, tail = 0;
  for (const auto& s : sums) {
    hold += s.hold_periods;
    tail += s.tail_periods;
  }
  EXPECT_EQ(hold, res.hold_steps);
  EXPECT_EQ(tail, res.tail_steps);
  EXPECT_GT(hold, 0);
  EXPECT_GT(tail, 0);
  // The links' counters equal the simulator's.
  const auto counters = net->counters();
  for (const auto& s : sums) {
    for (const auto& l : s.links) {
      const auto& c = counters.at(netem::link_key(l.from, l.to));
      EXPECT_EQ(l.counters.sent, c.sent);
      EXPECT_EQ(l.counters.dropped, c.dropped);
    }
  }
}

TEST(LockstepDriver, StopsOnTheStopSignalAndTimesOutWithoutAPlant) {
  const core::Scenario sc;
  InMemoryBus bus(sc.n());
  auto end = bus.connect(1);
  MemorySink sink;
  LockstepDriver d(sc, 1, *end, sink);
  std::atomic<bool> stop{false};
  EXPECT_EQ(d.run(stop, std::chrono::milliseconds(120)), RunEnd::kTimeout);
  ASSERT_FALSE(sink.events.empty());
  EXPECT_EQ(sink.events.back().kind, EventKind::kTimeout);
  bus.publish_stop();
  EXPECT_EQ(d.run(stop, std::chrono::milliseconds(60000)), RunEnd::kDone);
}

// A transport that calls back like DdsTransport's listeners: fire(channel) plays Cyclone's
// receive thread (the thread that made it: the test's); set_data_callback waits for a
// callback in progress, as dds_set_listener does. Messages are handed over only to polls
// on that thread (everything arrives by callback), so which thread stepped is certain;
// records which thread sent each command.
class CallbackTransport final : public Transport {
 public:
  explicit CallbackTransport(std::unique_ptr<InMemoryTransport> t) : t_(std::move(t)) {}
  void poll(Inbox& in, unsigned channels) override {
    if (std::this_thread::get_id() == receiver_) t_->poll(in, channels);
  }
  void wait(std::chrono::nanoseconds timeout, unsigned channels) override { t_->wait(timeout, channels); }
  bool send_state(const StateSample& s) override { return t_->send_state(s); }
  bool send_command(const CommandSample& c) override {
    {
      const std::lock_guard<std::mutex> l(ids_mu_);
      senders_.push_back(std::this_thread::get_id());
    }
    return t_->send_command(c);
  }
  std::uint64_t plant_tick_writer() const override { return t_->plant_tick_writer(); }
  bool set_data_callback(std::function<void(unsigned)> on_data, unsigned) override {
    const std::lock_guard<std::mutex> l(cb_mu_);
    (on_data ? set_ : removed_) = true;
    fn_ = std::move(on_data);
    return true;
  }
  void fire(unsigned channel) {
    const std::lock_guard<std::mutex> l(cb_mu_);
    if (fn_) fn_(channel);
  }
  bool set() {
    const std::lock_guard<std::mutex> l(cb_mu_);
    return set_;
  }
  bool removed() {
    const std::lock_guard<std::mutex> l(cb_mu_);
    return removed_ && !fn_;
  }
  std::vector<std::thread::id> senders() {
    const std::lock_guard<std::mutex> l(ids_mu_);
    return senders_;
  }

 private:
  std::unique_ptr<InMemoryTransport> t_;
  const std::thread::id receiver_ = std::this_thread::get_id();
  std::mutex cb_mu_, ids_mu_;
  std::function<void(unsigned)> fn_;
  bool set_ = false, removed_ = false;
  std::vector<std::thread::id> senders_;
};

// run() with a transport that calls back: every step is taken on the callback's thread
// (no wake-up of run()'s thread), the rows equal the polled drivers' (advance()) bit for
// bit, the stop signal by callback ends run(), and the callback is removed before run()
// returns.
TEST(LockstepDriver, RunStepsOnTheTransportCallbackAndRemovesIt) {
  core::Scenario sc;  // 2 robots
  sc.duration = 0.3;
  const std::int64_t steps = sc.steps();
  ASSERT_GE(steps, 20);
  const std::vector<Row> want = run_lockstep(sc);
  InMemoryBus bus(sc.n());
  std::vector<std::unique_ptr<CallbackTransport>> ends;
  std::vector<MemorySink> sinks(2);
  std::vector<std::unique_ptr<LockstepDriver>> drivers;
  for (int i = 1; i <= 2; ++i) {
    ends.push_back(std::make_unique<CallbackTransport>(bus.connect(i)));
    drivers.push_back(std::make_unique<LockstepDriver>(sc, i, *ends.back(), sinks[static_cast<size_t>(i - 1)]));
  }
  std::atomic<bool> stop{false};
  std::vector<RunEnd> ends_of(2, RunEnd::kTimeout);
  std::vector<std::thread> runs;
  for (size_t j = 0; j < 2; ++j) {
    runs.emplace_back([&, j] { ends_of[j] = drivers[j]->run(stop, std::chrono::milliseconds(60000)); });
  }
  const auto t0 = std::chrono::steady_clock::now();
  for (auto& e : ends) {
    while (!e->set() && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(5)) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    if (!e->set()) {
      ADD_FAILURE() << "run() did not set the transport's data callback";
      stop = true;
    }
  }
  const core::ReferenceProfile ref(sc.reference);
  std::vector<core::Pose2> pose = sc.robots;
  core::Vec2 v0_prev = core::Vec2::Zero();
  for (std::int64_t k = 0; k < steps && !stop; ++k) {
    StateSample s0;
    s0.robot_id = 0;
    s0.tick = k;
    s0.pose = pose[0];
    s0.v = v0_prev;
    bus.publish_state(s0);
    for (int i = 1; i <= 2; ++i) bus.publish_pose({i, k, 0, pose[static_cast<size_t>(i)]});
    std::vector<CommandSample> cmds;
    for (int round = 0; round < 4 && cmds.size() < 2; ++round) {
      for (auto& e : ends) {
        e->fire(kPoses);
        e->fire(kStates);
      }
      bus.take_commands(cmds);
    }
    if (cmds.size() != 2u) {
      ADD_FAILURE() << "step " << k << ": the callbacks did not step";
      stop = true;  // run() ends within 50 ms
      break;
    }
    for (const auto& c : cmds) {
      auto& p = pose[static_cast<size_t>(c.robot_id)];
      p.x += sc.dt * c.v_world.x();
      p.y += sc.dt * c.v_world.y();
    }
    const core::Vec2 v0 = ref.velocity(core::step_time(k, sc.dt));
    pose[0].x += sc.dt * v0.x();
    pose[0].y += sc.dt * v0.y();
    v0_prev = v0;
  }
  bus.publish_stop();
  for (auto& e : ends) e->fire(kControl);
  for (auto& r : runs) r.join();
  if (stop) return;
  for (size_t j = 0; j < 2; ++j) {
    EXPECT_EQ(ends_of[j], RunEnd::kDone);
    EXPECT_EQ(drivers[j]->step(), steps);
    EXPECT_TRUE(ends[j]->removed()) << "robot " << j + 1 << ": callback still set after run()";
    EXPECT_EQ(ends[j]->senders().size(), static_cast<size_t>(steps));
    for (const auto id : ends[j]->senders()) EXPECT_EQ(id, std::this_thread::get_id());
  }
  std::vector<Row> got;  // by step, then robot, as run_lockstep's
  for (std::size_t j = 0; j < sinks[0].rows.size(); ++j) {
    for (auto& s : sinks) {
      if (j < s.rows.size()) got.push_back(s.rows[j]);
    }
  }
  expect_same_rows(got, want);
}

}  // namespace
}  // namespace cefc::agent
