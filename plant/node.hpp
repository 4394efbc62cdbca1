// The plant process's state and steps (internal to plant/; plant.hpp is the interface).
// One Plant serves the robots of PlantOptions::robots for one run:
//   plant/node.cpp    construction (DDS entities, initial state), readiness, publication,
//                     run() (dispatch and exit code);
//   plant/command_intake.cpp  who may command which robot (the command pins, the
//                     announcements' checks) and the command intake;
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
#include <limits>
#include <map>
#include <memory>
#include <set>
#include <tuple>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "core/plant_step.hpp"
#include "core/reference.hpp"
#include "core/swerve.hpp"
#include "dds/admission.hpp"
#include "idl/adapter.hpp"
#include "idl/keys.hpp"
#include "idl/ready.hpp"
#include "io/method_hash.hpp"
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



// Who sent a command, as the plant judges it (command_intake.cpp).
enum class Source : std::uint8_t { kPinned, kForeignPartition, kForeignWriter, kUnjudged };

class Plant {
 public:
  Plant(const core::Scenario& sc, const PlantOptions& opt);

  int run();

 private:
  static std::vector<int> followers_of(const std::vector<int>& robots) {
    std::vector<int> f;
    for (int r : robots) {
      if (r > 0) f.push_back(r);
    }
    return f;
  }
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
  // The command reader: at most one instance per served follower, of the mode's depth.
  dds::Qos command_reader_qos(std::size_t followers) const {
    return daemon::bounded(stream_qos(), static_cast<int>(std::max<std::size_t>(followers, 1)),
                           daemon::history_depth(opt_.mode));
  }

  static CommandGuardConfig guard_config(const core::Scenario& sc, const PlantOptions& opt) {
    CommandGuardConfig c;
    c.limits = sc.limits;
    c.realtime = opt.mode == runtime::Mode::kRealtime;
    c.control_hz = opt.control_hz;
    c.watchdog_ns = std::llround(opt.watchdog_periods *
                                 static_cast<double>(runtime::period_from_hz(opt.control_hz).count()));
    return c;
  }

  // At most one warning a second; the counters keep every event.
  void warn_limited(const std::string& msg) {
    if (warn_limit_.allow()) log_->warn("{}", msg);
  }

  // The served agents that have not announced readiness over DDS (idl/ready.hpp; the
  // watch is polled by check_announcements).
  std::vector<int> missing_agents() const { return ready_watch_.missing_agents(followers_); }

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
  // After a refusal: present while a refused process is (at most kRefusalLinger).
  static constexpr std::chrono::seconds kRefusalLinger{3};
  void linger_refused();
  bool refused_still_present();

  // Takes the commands; lockstep: into pending_[robot] by tick; realtime: the newest.
  // Only the robot's pinned writer's commands reach the guard (command_intake.cpp).
  void drain_commands();
  // One valid command of `writer`: its source checked (classify), then the guard, then
  // kept (drain_commands).
  void take_command(const agent::CommandSample& c, dds::InstanceHandle writer);

  // --- who may command which robot (command_intake.cpp) ---
  // Per served robot: the command writer accepted, its participant (the one that
  // announced readiness as that robot), when it was last heard.
  struct CommandPin {
    dds::InstanceHandle writer = 0;
    dds::Guid participant{};
    std::int64_t last_ns = 0;
  };
  // Whose command this is for `robot`; re-pins a replacement (may_replace).
  Source classify(int robot, dds::InstanceHandle writer, std::int64_t now_ns);
  // The robot's pinned writer is gone: silent for pin_lease_ns_.
  bool pinned_gone(int robot, std::int64_t now_ns) const;
  // `info` may replace the robot's gone writer: its participant announced readiness as
  // that robot with this plant's method hash.
  bool may_replace(int robot, const idl::WriterInfo& info, std::int64_t now_ns);
  // Classifies and counts what the command reader's admission dropped.
  void count_gate_drops(std::int64_t now_ns);
  // Counts `count` dropped commands of `writer` for `robot`; kUnjudged ones wait in
  // unjudged_ until judge_unjudged decides.
  void count_dropped(int robot, dds::InstanceHandle writer, Source src, std::int64_t count, std::int64_t now_ns);
  // Forgets the unjudged drops of a writer pinned since; counts the others older than
  // kAnnouncementGraceNs as foreign (INT64_MAX: all of them, at the end of the run).
  void judge_unjudged(std::int64_t now_ns);
  struct Unjudged {
    int robot = 0;
    dds::InstanceHandle writer = 0;
    std::int64_t count = 0, since_ns = 0;
  };
  static constexpr std::size_t kMaxUnjudged = 16;
  static constexpr std::int64_t kAnnouncementGraceNs = 2000000000;
  std::vector<Unjudged> unjudged_;
  // Polls the announcements; counts second agents or plants and other scenarios (each
  // participant once). Before the start returns why the plant must not start ("": it may).
  std::string check_announcements(bool before_start);
  // What the announcements may show: an agent or a plant of another scenario (method
  // hash), a second plant for a served robot, a second agent for a served robot (before
  // the start: any; after it: beside its pinned, live agent).
  enum class Conflict { kAgentScenario = 0, kPlantScenario = 1, kSecondPlant = 2, kSecondAgent = 3 };
  template <class F>
  void for_each_conflict(bool before_start, F&& fn) const;
  // At the start: pins, per served robot, the one command writer of the participant that
  // announced it. False while that is not yet possible.
  bool pin_agents();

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
  dds::Admission cmd_gate_;      // the served followers' ids, their pinned writers
  idl::CommandTopic cmd_topic_;  // the command reader's own (gated) topic
  idl::CommandReader cmd_reader_;
  idl::WriterDirectory cmd_writers_{cmd_reader_};  // each command writer's partitions, participant
  idl::TickWriter tick_writer_;
  std::uint64_t method_hash_;    // io::method_hash of the scenario
  idl::ReadyWatch ready_watch_;  // the agents' and other plants' announcements (idl/ready.hpp)
  std::unique_ptr<idl::ReadyAnnouncement> ready_announcement_;  // ours: present, then started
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
  std::int64_t foreign_commands_ = 0;  // for a robot this plant does not serve
  std::vector<CommandPin> pins_;         // [robot]
  std::int64_t pin_lease_ns_ = 0;        // silence that makes a pinned writer gone
  std::int64_t foreign_agent_announcements_ = 0, foreign_plant_announcements_ = 0;
  std::int64_t scenario_mismatches_ = 0;
  std::set<std::tuple<int, int, dds::Guid>> reported_;  // (Conflict, robot, participant) counted once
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
