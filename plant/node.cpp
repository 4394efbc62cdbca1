#include "plant/node.hpp"

namespace cefc::plant::detail {

std::string join(const std::vector<int>& v) {
  std::string s;
  for (int x : v) {
    if (!s.empty()) s += ',';
    s += std::to_string(x);
  }
  return s;
}

Plant::Plant(const core::Scenario& sc, const PlantOptions& opt)
    : sc_(sc),
      opt_(opt),
      n_(sc.n()),
      log_(runtime::named_logger("plant")),
      ref_(sc.reference),
      // One above the agents: the plant does n agents' worth of writes per period.
      sched_(opt.mode == runtime::Mode::kRealtime && sc.realtime.priority > 0 ? sc.realtime.priority + 1 : 0),
      participant_(opt.domain, opt.config_xml),
      topics_(participant_),
      cmd_sub_(participant_, follower_partitions(opt.robots)),
      cmd_gate_(followers_of(opt.robots)),
      cmd_topic_(participant_),
      cmd_reader_(cmd_sub_, dds::gated(cmd_gate_, cmd_topic_, idl::command_key()),
                  command_reader_qos(followers_of(opt.robots).size())),
      tick_writer_(participant_, topics_.tick, dds::Qos::lockstep()),
      method_hash_(io::method_hash(sc)),
      ready_watch_(participant_, sc.n()),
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
  bodies_.reserve(m);
  for (std::size_t i = 0; i < m; ++i) {  // robot 0 moves by eq. (5), the others by sc.plant
    bodies_.emplace_back(i == 0 ? core::PlantKind::kIdeal : sc.plant, sc.robots[i]);
  }
  v_.assign(m, Vec2::Zero());
  command_counts_.assign(m, 0);
  pins_.assign(m, CommandPin{});
  // Realtime: an agent writes every control period, so silence for the neighbours'
  // state lease is death; lockstep: silence for the command timeout ends the run anyway.
  pin_lease_ns_ = opt.mode == runtime::Mode::kRealtime
                      ? daemon::kStateLeasePeriods * runtime::period_from_hz(opt.control_hz).count()
                      : opt.command_timeout_ms * 1000000;
  pose_pubs_.reserve(followers_.size());
  pose_writers_.reserve(followers_.size());
  for (int r : followers_) {
    pose_pubs_.emplace_back(participant_, std::vector<std::string>{idl::robot_partition(r)});
    pose_writers_.emplace_back(pose_pubs_.back(), topics_.pose, stream_qos());
  }
  if (serves0_) {
    state0_pub_.emplace(participant_, std::vector<std::string>{idl::robot_partition(0)});
    // Batching: lockstep sends robot 0's states kState0Ahead steps ahead in one datagram
    // (begin_step); every other write is flushed at once.
    state0_writer_.emplace(*state0_pub_, topics_.state, state_qos(), dds::Batching::kOn);
  }
  cmd_cond_.emplace(cmd_reader_);
  waitset_.emplace(participant_);
  waitset_->attach(*cmd_cond_, 1);
  std::filesystem::create_directories(opt.out_dir);
  if (serves0_) csv_ = std::make_unique<io::TrajectoryCsvWriter>(opt.out_dir / "robot_0.csv");
  // Present (not started): a second plant for these robots sees this one at once.
  ready_announcement_ = idl::announce_ready(participant_, idl::ReadyRole::kPlant, opt.robots, method_hash_, false);
  log_->info("present: robots {} on domain {}, scenario method hash {}; waiting for the agents", join(opt.robots),
             opt.domain, io::hash_hex(method_hash_));
}

int Plant::run() {
  const auto t0 = Clock::now();
  int rc = wait_start();
  const auto t_start = Clock::now();
  if (rc == runtime::kExitOk && !runtime::stop_requested()) {
    rc = opt_.mode == runtime::Mode::kLockstep ? run_lockstep() : run_realtime();
  }
  const double run_s = std::chrono::duration<double>(Clock::now() - t_start).count();
  // The stop tick also on errors, so agents exit rather than wait for their timeout.
  agent::TickSample stop;
  stop.tick = steps_;
  stop.t = core::step_time(steps_, sc_.dt);
  stop.stamp_ns = dds::monotonic_ns();
  stop.stop = true;
  tick_writer_.write(stop);
  judge_unjudged(std::numeric_limits<std::int64_t>::max());  // a stranger that never announced: foreign
  if (csv_) csv_->flush();
  write_json(rc, std::chrono::duration<double>(Clock::now() - t0).count(), run_s);
  log_->info("exit {} after {} steps in {:.3f} s ({:.0f} steps/s)", rc, steps_, run_s,
             run_s > 0 ? static_cast<double>(steps_) / run_s : 0.0);
  return rc;
}

int Plant::wait_start() {
  const auto deadline = Clock::now() + std::chrono::milliseconds(opt_.start_timeout_ms);
  auto next_log = Clock::now() + std::chrono::seconds(5);
  while (!runtime::stop_requested()) {
    const std::string refusal = check_announcements(true);
    if (!refusal.empty()) {
      log_->error("{}: refusing to start (no robot has moved)", refusal);
      linger_refused();
      return runtime::kExitError;
    }
    const auto missing = missing_agents();
    const bool matched = writers_matched();
    // all_heard: a second plant or agent discovered so far has been read before the start.
    if (missing.empty() && matched && ready_watch_.all_heard() && pin_agents()) {
      if (!opt_.ready_dir.empty()) {
        std::filesystem::create_directories(opt_.ready_dir);
        write_file_atomic(opt_.ready_dir / "plant", "ready\n");
      }
      ready_announcement_->start();
      log_->info("ready: robots {} ({} agents matched, method hash {}), starting", join(opt_.robots),
                 followers_.size(), io::hash_hex(method_hash_));
      return runtime::kExitOk;
    }
    const auto now = Clock::now();
    if (now > deadline || now > next_log) {
      const auto lvl = now > deadline ? spdlog::level::err : spdlog::level::info;
      log_->log(lvl, "{}: agents not ready: [{}]; command writers matched {}/{}",
                now > deadline ? "start timeout" : "waiting", join(missing),
                cmd_reader_.subscription_matched().current_count, followers_.size());
      if (now > deadline) return runtime::kExitStartTimeout;
      next_log = now + std::chrono::seconds(5);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return runtime::kExitOk;
}

void Plant::publish(std::int64_t k) {
  const std::int64_t now = dds::monotonic_ns();
  pose_pub_ns_[static_cast<std::size_t>(k) % pose_pub_ns_.size()] = {k, now};
  if (opt_.mode == runtime::Mode::kRealtime) expected_tick_ = k;  // commands may now answer pose k
  for (std::size_t j = 0; j < followers_.size(); ++j) {
    const auto r = static_cast<std::size_t>(followers_[j]);
    agent::PoseSample pd;
    pd.robot_id = followers_[j];
    pd.tick = k;
    pd.stamp_ns = now;
    pd.pose = pose_of(r);
    pd.v = v_[r];
    pose_writers_[j].write(pd);
  }
}

void Plant::publish_state0(std::int64_t tick, const core::Pose2& pose, const Vec2& v_prev, bool flush) {
  if (!serves0_) return;
  agent::StateSample s;
  s.robot_id = 0;
  s.tick = tick;
  s.stamp_ns = dds::monotonic_ns();
  s.pose = pose;
  s.v = v_prev;
  state0_writer_->write(s);
  if (flush) state0_writer_->flush();
}

}  // namespace cefc::plant::detail
