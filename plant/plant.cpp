#include "plant/plant.hpp"
#include "plant/command_guard.hpp"
#include "runtime/latency_histogram.hpp"
#include "dds/daemon_cli.hpp"
#include "dds/daemon_options.hpp"
#include "runtime/files.hpp"
#include "runtime/json_blocks.hpp"
#include "runtime/log.hpp"
#include "runtime/options.hpp"
#include "runtime/percentiles.hpp"
#include "runtime/scheduling.hpp"
#include "runtime/time_grid.hpp"

#include <spdlog/spdlog.h>
#include <time.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <fstream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "core/reference.hpp"
#include "core/swerve.hpp"
#include "idl/adapter.hpp"
#include "idl/ready.hpp"
#include "dds/config.hpp"
#include "runtime/log.hpp"
#include "io/trajectory_csv.hpp"

namespace cefc::plant {
namespace {

std::atomic<bool> g_stop{false};
using Clock = std::chrono::steady_clock;
using core::Vec2;

using runtime::write_file_atomic;

std::string join(const std::vector<int>& v) {
  std::string s;
  for (int x : v) {
    if (!s.empty()) s += ',';
    s += std::to_string(x);
  }
  return s;
}


class Plant {
 public:
  Plant(const core::Scenario& sc, const PlantOptions& opt)
      : sc_(sc),
        opt_(opt),
        n_(sc.n()),
        log_(runtime::named_logger("plant")),
        ref_(sc.reference),
        // One above the agents: the plant does n agents' worth of writes per period.
        sched_(opt.mode == Mode::kRealtime && sc.realtime.priority > 0 ? sc.realtime.priority + 1 : 0),
        participant_(opt.domain, opt.config_xml),
        topics_(participant_),
        cmd_sub_(participant_, follower_partitions(opt.robots)),
        cmd_reader_(cmd_sub_, topics_.cmd, stream_qos()),
        tick_writer_(participant_, topics_.tick, dds::Qos::lockstep()),
        ready_watch_(participant_),
        guard_(guard_config(sc, opt), sc.n() + 1) {
    if (!sched_.error.empty()) log_->warn("realtime.priority: {}; running time-shared", sched_.error);
    for (int r : opt.robots) {
      if (r == 0) {
        serves0_ = true;
        continue;
      }
      followers_.push_back(r);
    }
    const std::size_t m = static_cast<std::size_t>(n_) + 1;
    p_.resize(m);
    theta_.resize(m);
    for (std::size_t i = 0; i < m; ++i) {
      p_[i] = sc.robots[i].position();
      theta_[i] = sc.robots[i].theta;
    }
    v_.assign(m, Vec2::Zero());
    swerve_.assign(m, core::SwerveState{});
    for (std::size_t i = 0; i < m; ++i) swerve_[i].pose = sc.robots[i];
    command_counts_.assign(m, 0);
    pose_pubs_.reserve(followers_.size());
    pose_writers_.reserve(followers_.size());
    for (int r : followers_) {
      pose_pubs_.emplace_back(participant_, std::vector<std::string>{dds::robot_partition(r)});
      pose_writers_.emplace_back(pose_pubs_.back(), topics_.pose, stream_qos());
    }
    if (serves0_) {
      state0_pub_.emplace(participant_, std::vector<std::string>{dds::robot_partition(0)});
      state0_writer_.emplace(*state0_pub_, topics_.state, state_qos());
    }
    cmd_cond_.emplace(cmd_reader_);
    waitset_.emplace(participant_);
    waitset_->attach(*cmd_cond_, 1);
    std::filesystem::create_directories(opt.out_dir);
    if (serves0_) csv_ = std::make_unique<io::TrajectoryCsvWriter>(opt.out_dir / "robot_0.csv");
  }

  int run() {
    const auto t0 = Clock::now();
    int rc = wait_start();
    const auto t_start = Clock::now();
    if (rc == kExitOk && !g_stop.load()) {
      rc = opt_.mode == Mode::kLockstep ? run_lockstep() : run_realtime();
    }
    const double run_s = std::chrono::duration<double>(Clock::now() - t_start).count();
    // The stop tick also on errors, so agents exit rather than wait for their timeout.
    dds::TickData stop;
    stop.tick = steps_;
    stop.t = core::step_time(steps_, sc_.dt);
    stop.stamp_ns = dds::monotonic_ns();
    stop.stop = true;
    tick_writer_.write(stop);
    if (csv_) csv_->flush();
    write_json(rc, std::chrono::duration<double>(Clock::now() - t0).count(), run_s);
    log_->info("exit {} after {} steps in {:.3f} s ({:.0f} steps/s)", rc, steps_, run_s,
               run_s > 0 ? static_cast<double>(steps_) / run_s : 0.0);
    return rc;
  }

 private:
  static std::vector<std::string> follower_partitions(const std::vector<int>& robots) {
    std::vector<std::string> p;
    for (int r : robots) {
      if (r > 0) p.push_back(dds::robot_partition(r));
    }
    // A subscriber with no partition would sit in the default one: give it a private name.
    if (p.empty()) p.push_back("cefc/plant-without-followers");
    return p;
  }
  dds::Qos state_qos() const {
    return dds::state_qos(opt_.mode, runtime::period_from_hz(opt_.control_hz));
  }
  dds::Qos stream_qos() const { return dds::stream_qos(opt_.mode); }

  static CommandGuardConfig guard_config(const core::Scenario& sc, const PlantOptions& opt) {
    CommandGuardConfig c;
    c.limits = sc.limits;
    c.realtime = opt.mode == Mode::kRealtime;
    c.watchdog_ns = std::llround(opt.watchdog_periods *
                                 static_cast<double>(runtime::period_from_hz(opt.control_hz).count()));
    return c;
  }

  // At most one warning a second per kind; the counters keep every event.
  void warn_limited(const std::string& msg) {
    if (warn_next_ < Clock::now()) {
      log_->warn("{}", msg);
      warn_next_ = Clock::now() + std::chrono::seconds(1);
    }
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

  int wait_start() {
    const auto deadline = Clock::now() + std::chrono::milliseconds(opt_.start_timeout_ms);
    auto next_log = Clock::now() + std::chrono::seconds(5);
    while (!g_stop.load(std::memory_order_relaxed)) {
      const auto missing = missing_agents();
      const bool matched = writers_matched();
      if (missing.empty() && matched) {
        if (!opt_.ready_dir.empty()) {
          std::filesystem::create_directories(opt_.ready_dir);
          write_file_atomic(opt_.ready_dir / "plant", "ready\n");
        }
        ready_announcement_ = dds::announce_ready(participant_, dds::ReadyRole::kPlant, 0);
        log_->info("ready: robots {} ({} agents matched), starting", join(opt_.robots),
                   followers_.size());
        return kExitOk;
      }
      const auto now = Clock::now();
      if (now > deadline || now > next_log) {
        const auto lvl = now > deadline ? spdlog::level::err : spdlog::level::info;
        log_->log(lvl, "{}: agents not ready: [{}]; command writers matched {}/{}",
                  now > deadline ? "start timeout" : "waiting", join(missing),
                  cmd_reader_.subscription_matched().current_count, followers_.size());
        if (now > deadline) return kExitStartTimeout;
        next_log = now + std::chrono::seconds(5);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    return kExitOk;
  }

  // Takes the commands; lockstep: into pending_[robot] by tick; realtime: the newest.
  void drain_commands() {
    std::array<dds::CommandData, dds::kMaxBatch> buf;
    std::array<dds::SampleInfo, dds::kMaxBatch> infos;
    for (;;) {
      const dds::ReturnCode m = cmd_reader_.take(buf, infos);
      if (m <= 0) return;
      for (int j = 0; j < m; ++j) {
        const auto& c = buf[static_cast<std::size_t>(j)];
        if (!infos[static_cast<std::size_t>(j)].valid_data) continue;
        if (c.robot_id < 1 || c.robot_id > n_ ||
            std::find(followers_.begin(), followers_.end(), c.robot_id) == followers_.end()) {
          ++foreign_commands_;
          continue;
        }
        const auto r = static_cast<std::size_t>(c.robot_id);
        // Realtime: tick = the pose tick the command was computed from; an agent that saw
        // no new pose sends a newer command for the same tick (command_guard.hpp).
        const std::int64_t previous = guard_.last_tick(c.robot_id);
        Vec2 v = c.v_world;
        const CommandVerdict verdict =
            guard_.check(c.robot_id, c.tick, v, expected_tick_, dds::monotonic_ns());
        if (!applied(verdict)) {
          warn_limited(fmt::format("dropped a command of robot {} (tick {}): {}", c.robot_id,
                                   c.tick, to_string(verdict)));
          continue;
        }
        if (verdict == CommandVerdict::kClamped) {
          warn_limited(fmt::format("clamped a command of robot {} to the limits", c.robot_id));
        }
        if (opt_.mode == Mode::kRealtime && c.tick > previous) note_latency(c);
        ++command_counts_[r];
        if (opt_.mode == Mode::kLockstep) {
          pending_[c.tick][c.robot_id] = v;
        } else {
          v_[r] = v;
        }
      }
    }
  }

  // Realtime control-loop latency of the first command computed from pose tick c.tick:
  // pose published -> command taken here (drained on arrival), and the command's own
  // one-way trip (its stamp_ns -> taken here).
  void note_latency(const dds::CommandData& c) {
    const std::int64_t now = dds::monotonic_ns();
    const auto& [tick, pub_ns] = pose_pub_ns_[static_cast<std::size_t>(c.tick) % pose_pub_ns_.size()];
    if (tick == c.tick) {
      loop_latency_.add(now - pub_ns);
      loop_tail_.add(now, now - pub_ns);
    }
    if (c.stamp_ns > 0 && c.stamp_ns <= now) cmd_latency_.add(now - c.stamp_ns);
  }

  void publish(std::int64_t k, const Vec2& v0_prev, std::int64_t state_tick) {
    const std::int64_t now = dds::monotonic_ns();
    pose_pub_ns_[static_cast<std::size_t>(k) % pose_pub_ns_.size()] = {k, now};
    if (opt_.mode == Mode::kRealtime) expected_tick_ = k;  // commands may now answer pose k
    for (std::size_t j = 0; j < followers_.size(); ++j) {
      const auto r = static_cast<std::size_t>(followers_[j]);
      dds::PoseData pd;
      pd.robot_id = followers_[j];
      pd.tick = k;
      pd.stamp_ns = now;
      pd.pose = pose_of(r);
      pd.v = v_[r];
      pose_writers_[j].write(pd);
    }
    if (serves0_ && state_tick >= 0) {
      dds::RobotStateData s;
      s.robot_id = 0;
      s.tick = state_tick;
      s.stamp_ns = now;
      s.pose = pose_of(0);
      s.v = v0_prev;
      state0_writer_->write(s);
    }
  }

  core::Pose2 pose_of(std::size_t r) const {
    if (sc_.plant == core::PlantKind::kSwerve && r > 0) return swerve_[r].pose;
    return core::Pose2{p_[r].x(), p_[r].y(), theta_[r]};
  }

  // sim/simulator.cpp integrate(): eq. (5) for robot 0 and the ideal plant, else swerve.
  void integrate(double dt) {
    p_[0] += dt * v_[0];
    for (int r : followers_) {
      const auto i = static_cast<std::size_t>(r);
      guard_.note_applied(r, v_[i]);
      if (sc_.plant == core::PlantKind::kIdeal) {
        p_[i] += dt * v_[i];
      } else {
        core::swerve_step(sc_.swerve, v_[i], dt, swerve_[i]);
        p_[i] = swerve_[i].pose.position();
      }
    }
  }

  void record0(double t) {
    csv_->write_row(t, 0, pose_of(0), v_[0], core::LawOutput{});
    if (Clock::now() - last_flush_ >= std::chrono::milliseconds(100)) {
      csv_->flush();
      last_flush_ = Clock::now();
    }
  }

  int run_lockstep() {
    const std::int64_t steps = sc_.steps();
    const int every = sc_.record_every;
    Vec2 v0_prev = Vec2::Zero();  // v_0(-1) = 0
    for (std::int64_t k = 0; k < steps; ++k) {
      if (g_stop.load(std::memory_order_relaxed)) return kExitOk;
      const double t = core::step_time(k, sc_.dt);
      // (1) poses, s_0(k) and Tick(k)
      publish(k, v0_prev, k);
      v_[0] = ref_.velocity(t);
      dds::TickData tick;
      tick.tick = k;
      tick.t = t;
      tick.stamp_ns = dds::monotonic_ns();
      tick_writer_.write(tick);
      // (3) every served agent's command of tick k
      expected_tick_ = k;
      const auto deadline = Clock::now() + std::chrono::milliseconds(opt_.command_timeout_ms);
      for (;;) {
        drain_commands();
        const auto it = pending_.find(k);
        if (it != pending_.end() && it->second.size() == followers_.size()) break;
        if (g_stop.load(std::memory_order_relaxed)) return kExitOk;
        if (Clock::now() > deadline) {
          ++command_timeouts_;
          std::vector<int> missing;
          for (int r : followers_) {
            if (it == pending_.end() || it->second.count(r) == 0) missing.push_back(r);
          }
          log_->error("command timeout at tick {}: no command from robots [{}] within {} ms", k,
                      join(missing), opt_.command_timeout_ms);
          return kExitCommandTimeout;
        }
        waitset_->wait(std::chrono::milliseconds(50));
      }
      for (const auto& [r, v] : pending_.at(k)) v_[static_cast<std::size_t>(r)] = v;
      pending_.erase(pending_.begin(), pending_.upper_bound(k));
      if (csv_ && every > 0 && k % every == 0) record0(t);
      // (4) integrate, next step
      integrate(sc_.dt);
      v0_prev = v_[0];
      steps_ = k + 1;
    }
    return kExitOk;
  }

  int run_realtime() {
    const double dt = 1.0 / opt_.plant_hz;
    const std::int64_t period_ns = runtime::period_from_hz(opt_.plant_hz).count();
    const auto ratio = std::max<std::int64_t>(1, std::llround(opt_.plant_hz / opt_.control_hz));
    const std::int64_t total = std::llround(sc_.duration * opt_.plant_hz);
    const int every = sc_.record_every;
    Vec2 v0_prev = Vec2::Zero();
    timespec next{};
    clock_gettime(CLOCK_MONOTONIC, &next);
    guard_.start(runtime::to_ns(next));
    for (std::int64_t j = 0; j < total; ++j) {
      if (g_stop.load(std::memory_order_relaxed)) break;
      const double t = core::step_time(j, dt);
      drain_commands();
      const bool control_tick = j % ratio == 0;
      const std::int64_t c = j / ratio;
      // No periodic tick in realtime (the poses carry the plant step; a reliable tick to
      // every agent each period cost a datagram and an ACKNACK per agent): only the stop tick.
      publish(j, v0_prev, control_tick ? c : -1);
      v_[0] = ref_.velocity(t);
      if (csv_ && control_tick && every > 0 && c % every == 0) record0(t);
      apply_watchdog();
      integrate(dt);
      if (control_tick) v0_prev = v_[0];
      steps_ = j + 1;
      runtime::add_ns(next, period_ns);
      if (runtime::late_ns(next) > period_ns) ++late_periods_;
      // Sleep until the next period, taking commands as they arrive (their receive time
      // is the end of the latency measured in note_latency).
      for (;;) {
        const std::int64_t left = -runtime::late_ns(next);
        if (left <= 0 || g_stop.load(std::memory_order_relaxed)) break;
        waitset_->wait(std::chrono::nanoseconds(left));
        drain_commands();
      }
    }
    return kExitOk;
  }

  // Realtime: a robot whose newest command is older than the bound is brought to zero
  // velocity until a fresh command arrives (command_guard.hpp).
  void apply_watchdog() {
    const std::int64_t now = dds::monotonic_ns();
    for (int r : followers_) {
      const auto i = static_cast<std::size_t>(r);
      const std::int64_t stops = guard_.counters(r).watchdog_stops;
      if (!guard_.watchdog(r, now)) continue;
      v_[i] = Vec2::Zero();
      if (guard_.counters(r).watchdog_stops != stops) {
        log_->warn("robot {}: no fresh command for {:.0f} ms: stopped (watchdog)", r,
                   1e-6 * static_cast<double>(guard_.config().watchdog_ns));
      }
    }
  }

  nlohmann::json safety_json() const {
    nlohmann::json robots = nlohmann::json::object();
    CommandCounters total;
    for (int r : followers_) {
      const CommandCounters& c = guard_.counters(r);
      robots[std::to_string(r)] = {{"accepted", c.accepted},         {"clamped", c.clamped},
                                   {"nonfinite", c.nonfinite},       {"implausible", c.implausible},
                                   {"tick_rejected", c.tick_rejected}, {"out_of_order", c.out_of_order},
                                   {"watchdog_stops", c.watchdog_stops},
                                   {"watchdog_periods", c.watchdog_periods},
                                   {"max_command_age_s", c.max_command_age_s},
                                   {"max_applied_speed", c.max_applied_speed}};
      total.clamped += c.clamped;
      total.nonfinite += c.nonfinite;
      total.implausible += c.implausible;
      total.tick_rejected += c.tick_rejected;
      total.out_of_order += c.out_of_order;
      total.watchdog_stops += c.watchdog_stops;
    }
    return {{"watchdog_bound_ms", 1e-6 * static_cast<double>(guard_.config().watchdog_ns)},
            {"watchdog_active", opt_.mode == Mode::kRealtime},
            {"implausible_factor", CommandGuard::kImplausibleFactor},
            {"events", {{"clamped_commands", total.clamped},
                        {"nonfinite_commands", total.nonfinite},
                        {"implausible_commands", total.implausible},
                        {"ticks_rejected", total.tick_rejected},
                        {"out_of_order_commands", total.out_of_order},
                        {"foreign_commands", foreign_commands_},
                        {"watchdog_stops", total.watchdog_stops}}},
            {"robots", robots}};
  }

  void write_json(int rc, double wall_s, double run_s) {
    nlohmann::json j;
    j["mode"] = runtime::to_string(opt_.mode);
    j["robots"] = opt_.robots;
    j["exit_code"] = rc;
    j["steps"] = steps_;
    j["command_timeouts"] = command_timeouts_;
    j["scheduling"] = runtime::scheduling_json(sched_);
    nlohmann::json counts = nlohmann::json::object();
    for (int r : followers_) counts[std::to_string(r)] = command_counts_[static_cast<std::size_t>(r)];
    j["command_counts"] = counts;
    j["safety"] = safety_json();
    j["foreign_commands"] = foreign_commands_;
    j["late_periods"] = late_periods_;
    j["wall_time_s"] = wall_s;
    j["run_time_s"] = run_s;
    j["steps_per_s"] = run_s > 0 ? static_cast<double>(steps_) / run_s : 0.0;
    j["rows"] = csv_ ? csv_->rows() : 0;
    if (opt_.mode == Mode::kRealtime) {
      nlohmann::json loop = runtime::percentiles_json(loop_latency_.percentiles());
      const auto tail = loop_tail_.result();
      loop["per_second_p99_median_us"] = tail.p99_median_us;  // ddsperf's statistic
      loop["per_second_p99_seconds"] = tail.seconds;
      j["latency"] = {{"pose_to_command", loop}, {"command_one_way", runtime::percentiles_json(cmd_latency_.percentiles())}};
    }
    write_file_atomic(opt_.out_dir / "plant.json", j.dump(2) + "\n");
  }

  core::Scenario sc_;
  PlantOptions opt_;
  int n_;
  std::shared_ptr<spdlog::logger> log_;
  core::ReferenceProfile ref_;
  runtime::FifoScheduling sched_;  // before participant_: Cyclone's threads inherit it
  dds::Participant participant_;
  dds::Topics topics_;
  dds::Subscriber cmd_sub_;
  dds::CommandReader cmd_reader_;
  dds::TickWriter tick_writer_;
  dds::ReadyWatch ready_watch_;  // the agents' announcements (idl/ready.hpp)
  std::unique_ptr<dds::ReadyAnnouncement> ready_announcement_;  // ours, once started
  std::vector<dds::Publisher> pose_pubs_;
  std::vector<dds::PoseWriter> pose_writers_;
  std::optional<dds::Publisher> state0_pub_;
  std::optional<dds::StateWriter> state0_writer_;
  std::optional<dds::ReadCondition> cmd_cond_;
  std::optional<dds::WaitSet> waitset_;
  std::unique_ptr<io::TrajectoryCsvWriter> csv_;
  CommandGuard guard_;
  std::int64_t expected_tick_ = -1;  // lockstep: the step waited for; realtime: newest pose tick

  bool serves0_ = false;
  std::vector<int> followers_;
  std::vector<Vec2> p_;
  std::vector<double> theta_;
  std::vector<Vec2> v_;  // robot 0: reference of the current step; others: last command
  std::vector<core::SwerveState> swerve_;
  std::map<std::int64_t, std::map<int, Vec2>> pending_;
  std::vector<std::int64_t> command_counts_;
  Clock::time_point last_flush_ = Clock::now();
  Clock::time_point warn_next_{};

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
};

}  // namespace

std::vector<int> parse_robot_list(const std::string& list, int n) {
  std::vector<int> out;
  if (list == "all") {
    for (int i = 0; i <= n; ++i) out.push_back(i);
    return out;
  }
  std::stringstream ss(list);
  std::string item;
  while (std::getline(ss, item, ',')) {
    std::size_t pos = 0;
    int r = -1;
    try {
      r = std::stoi(item, &pos);
    } catch (const std::exception&) {
      pos = 0;
    }
    if (pos != item.size() || item.empty() || r < 0 || r > n) {
      throw std::invalid_argument("--robots = \"" + list + "\": item \"" + item +
                                  "\" (expected all or robot indexes in [0, " + std::to_string(n) +
                                  "], comma-separated)");
    }
    out.push_back(r);
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  if (out.empty()) throw std::invalid_argument("--robots = \"" + list + "\" (no robot given)");
  return out;
}

void PlantOptions::validate(const core::Scenario& sc) const {
  validate_common();
  for (int r : robots) {
    if (r < 0 || r > sc.n()) throw std::invalid_argument("--robots: robot " + std::to_string(r) + " out of range");
  }
  if (command_timeout_ms <= 0) {
    throw std::invalid_argument("--command-timeout-ms = " + std::to_string(command_timeout_ms) + " (must be > 0)");
  }
  if (!(watchdog_periods > 0.0) || !std::isfinite(watchdog_periods)) {
    throw std::invalid_argument("--watchdog-periods = " + std::to_string(watchdog_periods) +
                                " (must be a finite number > 0)");
  }
  if (start_timeout_ms <= 0) {
    throw std::invalid_argument("--start-timeout-ms = " + std::to_string(start_timeout_ms) + " (must be > 0)");
  }
}

int run_plant(const core::Scenario& sc, const PlantOptions& opt) {
  opt.validate(sc);
  sc.validate();
  PlantOptions o = opt;
  o.config_xml = o.config_or_default(sc.n());
  Plant plant(sc, o);
  return plant.run();
}

void request_stop() noexcept { g_stop.store(true, std::memory_order_relaxed); }

}  // namespace cefc::plant
