// The plant process's state and steps (internal to plant/; plant.hpp is the interface).
// One Plant serves the robots of PlantOptions::robots for one run:
//   plant/node.cpp    construction (DDS entities, initial state), readiness, command
//                     intake, publication, run() (dispatch and exit code);
//   plant/loops.cpp   the lockstep loop and the realtime loop (watchdog included);
//   plant/report.cpp  plant.json (safety counters, latencies, timing).
// Inputs: the validated scenario and options. Outputs: DDS samples, robot_0.csv (when it
// serves robot 0), plant.json. Errors: DDS entity creation throws std::runtime_error;
// run() returns the exit code (runtime/options.hpp). Units: SI, times in ns or ms as named.
#pragma once

#include "plant/command_guard.hpp"
#include "plant/plant.hpp"
#include "runtime/latency_histogram.hpp"
#include "daemon/options.hpp"
#include "runtime/files.hpp"
#include "runtime/json_blocks.hpp"
#include "runtime/log.hpp"
#include "runtime/options.hpp"
#include "runtime/percentiles.hpp"
#include "runtime/rate_limit.hpp"
#include "runtime/scheduling.hpp"
#include "runtime/stop_signal.hpp"
#include "runtime/time_grid.hpp"

#include <spdlog/spdlog.h>
#include <time.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <mutex>
#include <fstream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "core/plant_step.hpp"
#include "core/reference.hpp"
#include "core/swerve.hpp"
#include "idl/adapter.hpp"
#include "idl/ready.hpp"
#include "dds/config.hpp"
#include "dds/listener.hpp"
#include "runtime/log.hpp"
#include "io/trajectory_csv.hpp"


namespace cefc::plant::detail {

using Clock = std::chrono::steady_clock;
using core::Vec2;

using runtime::write_file_atomic;

/// "1,2,3".
std::string join(const std::vector<int>& v);



class Plant {
 public:
  Plant(const core::Scenario& sc, const PlantOptions& opt);

  int run();

 private:
  static std::vector<std::string> follower_partitions(const std::vector<int>& robots) {
    std::vector<std::string> p;
    for (int r : robots) {
      if (r > 0) p.push_back(idl::robot_partition(r));
    }
    // A subscriber with no partition would sit in the default one: give it a private name.
    if (p.empty()) p.push_back("cefc/plant-without-followers");
    return p;
  }
  dds::Qos state_qos() const {
    return daemon::state_qos(opt_.mode, runtime::period_from_hz(opt_.control_hz));
  }
  dds::Qos stream_qos() const { return daemon::stream_qos(opt_.mode); }

  static CommandGuardConfig guard_config(const core::Scenario& sc, const PlantOptions& opt) {
    CommandGuardConfig c;
    c.limits = sc.limits;
    c.realtime = opt.mode == Mode::kRealtime;
    c.watchdog_ns = std::llround(opt.watchdog_periods *
                                 static_cast<double>(runtime::period_from_hz(opt.control_hz).count()));
    return c;
  }

  // At most one warning a second; the counters keep every event.
  void warn_limited(const std::string& msg) {
    if (warn_limit_.allow()) log_->warn("{}", msg);
  }

  // The served agents that have not announced readiness over DDS (idl/ready.hpp).
  std::vector<int> missing_agents() {
    ready_watch_.poll();
    return ready_watch_.missing_agents(followers_);
  }

  bool writers_matched() const {
    const auto m = static_cast<std::uint32_t>(followers_.size());
    if (cmd_reader_.subscription_matched().current_count < m) return false;
    for (const auto& w : pose_writers_) {
      if (w.publication_matched().current_count < 1) return false;
    }
    if (state0_writer_ && state0_writer_->publication_matched().current_count < 1) return false;
    return tick_writer_.publication_matched().current_count >= m;
  }

  int wait_start();

  // Takes the commands; lockstep: into pending_[robot] by tick; realtime: the newest.
  void drain_commands();
  // One valid command: checked by the guard, then kept (drain_commands).
  void take_command(const agent::CommandSample& c);

  // Realtime control-loop latency of the first command computed from pose tick c.tick:
  // pose published -> command taken here (drained on arrival; both on the plant's clock,
  // right across hosts), and the command's own one-way trip (its stamp_ns -> taken here:
  // the agent's CLOCK_MONOTONIC against the plant's, one host only; a trip negative or
  // above 10 s compares two clocks and is counted in cmd_clock_mismatch_ instead).
  void note_latency(const agent::CommandSample& c) {
    const std::int64_t now = dds::monotonic_ns();
    const auto& [tick, pub_ns] = pose_pub_ns_[static_cast<std::size_t>(c.tick) % pose_pub_ns_.size()];
    if (tick == c.tick) {
      loop_latency_.add(now - pub_ns);
      loop_tail_.add(now, now - pub_ns);
    }
    if (c.stamp_ns <= 0) return;
    if (now - c.stamp_ns >= 0 && now - c.stamp_ns <= 10'000'000'000) {
      cmd_latency_.add(now - c.stamp_ns);
    } else {
      ++cmd_clock_mismatch_;
    }
  }

  // The served robots' poses of plant step k.
  void publish(std::int64_t k);
  // s_0(tick) = (p_0(tick), v_0(tick-1)), when this plant serves robot 0; sent at once
  // when `flush`, else with the next flushed one (its writer batches).
  void publish_state0(std::int64_t tick, const core::Pose2& pose, const Vec2& v_prev, bool flush = true);
  // Lockstep: robot 0 is the reference, so its states are known in advance: at step k
  // (k a multiple of kState0Ahead) s_0(k+1) .. s_0(k+kState0Ahead) (up to the last step)
  // go out in one datagram, integrated as integrate() will; s_0(0) at step 0. 6 states
  // make a datagram of about 1.2 kB, within a 1500-byte MTU (8 made 1588 B: IP fragments
  // on a multi-host run).
  static constexpr std::int64_t kState0Ahead = 6;
  void publish_state0_ahead();

  core::Pose2 pose_of(std::size_t r) const { return bodies_[r].pose(); }

  // core::RobotBody::step (core/plant_step.hpp), as sim::Simulator: robot 0 by eq. (5).
  void integrate(double dt) {
    bodies_[0].step(sc_.swerve, v_[0], dt);
    for (int r : followers_) {
      const auto i = static_cast<std::size_t>(r);
      guard_.note_applied(r, v_[i]);
      bodies_[i].step(sc_.swerve, v_[i], dt);
    }
  }

  void record0(double t, const core::Pose2& pose, const Vec2& v) {
    csv_->write_row(t, 0, pose, v, core::LawOutput{});
    if (Clock::now() - last_flush_ >= std::chrono::milliseconds(100)) {
      csv_->flush();
      last_flush_ = Clock::now();
    }
  }

  int run_lockstep();
  void begin_step();
  void advance_lockstep();

  int run_realtime();

  // Realtime: a robot whose newest command is older than the bound is brought to zero
  // velocity until a fresh command arrives (command_guard.hpp).
  void apply_watchdog();

  nlohmann::json safety_json() const;

  void write_json(int rc, double wall_s, double run_s);

  core::Scenario sc_;
  PlantOptions opt_;
  int n_;
  std::shared_ptr<spdlog::logger> log_;
  core::ReferenceProfile ref_;
  runtime::FifoScheduling sched_;  // before participant_: Cyclone's threads inherit it
  dds::Participant participant_;
  idl::Topics topics_;
  dds::Subscriber cmd_sub_;
  idl::CommandReader cmd_reader_;
  idl::TickWriter tick_writer_;
  idl::ReadyWatch ready_watch_;  // the agents' announcements (idl/ready.hpp)
  std::unique_ptr<idl::ReadyAnnouncement> ready_announcement_;  // ours, once started
  std::vector<dds::Publisher> pose_pubs_;
  std::vector<idl::PoseWriter> pose_writers_;
  std::optional<dds::Publisher> state0_pub_;
  std::optional<idl::StateWriter> state0_writer_;
  std::optional<dds::ReadCondition> cmd_cond_;
  std::optional<dds::WaitSet> waitset_;
  std::unique_ptr<io::TrajectoryCsvWriter> csv_;
  CommandGuard guard_;
  std::int64_t expected_tick_ = -1;  // lockstep: the step waited for; realtime: newest pose tick

  bool serves0_ = false;
  std::vector<int> followers_;
  std::vector<core::RobotBody> bodies_;  // [robot]: what integrate() moves
  std::vector<Vec2> v_;  // robot 0: reference of the current step; others: last command
  std::map<std::int64_t, std::map<int, Vec2>> pending_;
  std::vector<std::int64_t> command_counts_;
  Clock::time_point last_flush_ = Clock::now();
  runtime::RateLimiter warn_limit_;

  std::int64_t steps_ = 0;
  std::int64_t command_timeouts_ = 0;
  std::int64_t foreign_commands_ = 0;
  std::int64_t late_periods_ = 0;
  // Realtime latency instrumentation: publication time of the recent pose ticks.
  std::array<std::pair<std::int64_t, std::int64_t>, 1024> pose_pub_ns_{};
  // In bounded space (the plant may run for hours).
  runtime::LatencyHistogram loop_latency_;
  runtime::PerSecondTailHistogram loop_tail_;
  runtime::LatencyHistogram cmd_latency_;
  std::int64_t cmd_clock_mismatch_ = 0;  // one-way trips that compared two clocks
  // Lockstep profile of one step (plant.json lockstep_profile): t0 = the step's first
  // write; the newest agent stamp and the plant's take time of step k's commands.
  struct StepProfile {
    runtime::LatencyHistogram publish;     // t0 -> poses (and robot 0's states ahead) written
    runtime::LatencyHistogram agents;      // t0 -> the last command's agent stamp
    runtime::LatencyHistogram command;     // that stamp -> taken by the plant
    runtime::LatencyHistogram step;        // t0 -> integrated, next step may start
    std::int64_t waits = 0;                // run_lockstep's thread: wake-ups (50 ms or done)
    std::int64_t last_stamp = 0, last_take = 0;
  } prof_;
  // Lockstep (loops.cpp): the step being worked on; step_mu_ guards it and every member
  // above between run_lockstep's thread and the command listener.
  struct LockstepState {
    std::int64_t k = 0, steps = 0;
    std::int64_t t0 = 0;          // step k began [ns]
    Clock::time_point deadline;   // step k's command timeout
    bool driven = false, done = false;
  } ls_;
  std::mutex step_mu_;
  std::condition_variable step_cv_;
};

}  // namespace cefc::plant::detail
