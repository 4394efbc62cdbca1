#include "agent/agent.hpp"
#include "dds/daemon_cli.hpp"
#include "dds/daemon_options.hpp"
#include "runtime/files.hpp"
#include "runtime/json_blocks.hpp"
#include "runtime/log.hpp"
#include "runtime/options.hpp"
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
#include <optional>
#include <stdexcept>
#include <vector>

#include "core/formation.hpp"
#include "core/neighbours.hpp"
#include "core/saturation.hpp"
#include "idl/adapter.hpp"
#include "idl/ready.hpp"
#include "dds/config.hpp"
#include "runtime/log.hpp"
#include "io/trajectory_csv.hpp"
#include "netem/delivery_queue.hpp"
#include "netem/network.hpp"
#include "sim/netem_network.hpp"

namespace cefc::agent {
namespace {

std::atomic<bool> g_stop{false};

using Clock = std::chrono::steady_clock;
using dds::RobotStateData;

bool finite_state(const RobotStateData& s) {
  return std::isfinite(s.pose.x) && std::isfinite(s.pose.y) && std::isfinite(s.pose.theta) &&
         core::is_finite(s.v);
}

bool finite_pose(const dds::PoseData& p) {
  return std::isfinite(p.pose.x) && std::isfinite(p.pose.y) && std::isfinite(p.pose.theta);
}

using runtime::write_file_atomic;

// At most one message per interval; counts what it swallowed.
class RateLimit {
 public:
  explicit RateLimit(std::chrono::milliseconds every = std::chrono::seconds(1)) : every_(every) {}
  bool allow() {
    const auto now = Clock::now();
    if (now - last_ < every_) {
      ++suppressed_;
      return false;
    }
    last_ = now;
    return true;
  }
  std::int64_t take_suppressed() { return std::exchange(suppressed_, 0); }

 private:
  std::chrono::milliseconds every_;
  Clock::time_point last_{};
  std::int64_t suppressed_ = 0;
};

// A realtime sample waiting in the sample-level network, with the writer generation it
// came from (a restarted or lost-and-back neighbour starts a new one, and its ticks again).
struct QueuedState {
  RobotStateData s;
  std::uint64_t epoch = 0;
};

// One chain neighbour as this agent sees it.
struct Neighbour {
  int id = -1;
  std::map<std::int64_t, RobotStateData> pending;  // lockstep: samples by tick
  core::HeldSample held;                           // realtime: the newest sample
  // Sample-level network (scenario `network` section), link id -> this robot:
  std::unique_ptr<sim::LinkReceiver> rx;           // lockstep: the simulator's receive path
  netem::DeliveryQueue<QueuedState> queue;         // realtime: copies until their release
  std::uint64_t epoch = 0;                         // writer generation of new samples
  std::uint64_t held_epoch = 0;                    // writer generation of `held`
  std::int64_t last_tick = -1;                     // newest accepted tick (ordering)
  dds::InstanceHandle writer = 0;                  // publication of the last sample
  std::int64_t last_stamp_ns = 0;                  // stamp of the newest sample
  bool lost = false;                               // DDS says the writer is gone
  // counters
  std::int64_t received = 0;
  std::int64_t dropped_nonfinite = 0;
  std::int64_t dropped_out_of_order = 0;
  std::int64_t stale_events = 0;
  std::int64_t max_age_ns = 0;
};

class Agent {
 public:
  Agent(const core::Scenario& sc, const AgentOptions& opt)
      : sc_(sc),
        opt_(opt),
        n_(sc.n()),
        i_(opt.id),
        log_(runtime::named_logger("agent." + std::to_string(opt.id))),
        chain_(sc.n(), sc.formation),
        sched_(opt.mode == Mode::kRealtime ? sc.realtime.priority : 0),
        participant_(opt.domain, opt.config_xml),
        topics_(participant_),
        own_pub_(participant_, {dds::robot_partition(i_)}),
        own_sub_(participant_, {dds::robot_partition(i_)}),
        nb_sub_(participant_, neighbour_partitions(opt.id, sc.n())),
        tick_sub_(participant_),
        state_writer_(own_pub_, topics_.state, state_qos()),
        cmd_writer_(own_pub_, topics_.cmd, stream_qos()),
        state_reader_(nb_sub_, topics_.state, state_qos()),
        pose_reader_(own_sub_, topics_.pose, stream_qos()),
        tick_reader_(tick_sub_, topics_.tick, dds::Qos::lockstep()),
        state_cond_(state_reader_),
        pose_cond_(pose_reader_),
        tick_cond_(tick_reader_),
        waitset_(participant_),
        rt_pose_cond_(pose_reader_),
        rt_tick_cond_(tick_reader_),
        rt_waitset_(participant_) {
    waitset_.attach(state_cond_, 1);
    waitset_.attach(pose_cond_, 2);
    waitset_.attach(tick_cond_, 3);
    rt_waitset_.attach(rt_pose_cond_, 2);
    rt_waitset_.attach(rt_tick_cond_, 3);
    pred_.id = i_ - 1;
    if (i_ < n_) {
      foll_.emplace();
      foll_->id = i_ + 1;
    }
    make_network();
    if (!sched_.error.empty()) log_->warn("realtime.priority: {}; running time-shared", sched_.error);
    std::filesystem::create_directories(opt.out_dir);
    csv_ = std::make_unique<io::TrajectoryCsvWriter>(opt.out_dir /
                                                     ("robot_" + std::to_string(i_) + ".csv"));
    policy_ = sc.fallback;
  }

  int run() {
    const auto t0 = Clock::now();
    int rc = wait_ready();
    if (rc == kExitOk) rc = opt_.mode == Mode::kLockstep ? run_lockstep() : run_realtime();
    csv_->flush();
    write_json(rc, std::chrono::duration<double>(Clock::now() - t0).count());
    log_->info("exit {} after {} steps, {} rows", rc, steps_, csv_->rows());
    return rc;
  }

 private:
  static std::vector<std::string> neighbour_partitions(int i, int n) {
    std::vector<std::string> p{dds::robot_partition(i - 1)};
    if (i < n) p.push_back(dds::robot_partition(i + 1));
    return p;
  }

  std::chrono::nanoseconds period() const { return runtime::period_from_hz(opt_.control_hz); }
  dds::Qos state_qos() const { return dds::state_qos(opt_.mode, period()); }
  dds::Qos stream_qos() const { return dds::stream_qos(opt_.mode); }

  int expected_state_writers() const { return i_ < n_ ? 2 : 1; }
  // Agents reading robot/<i>: i-1 (if it is an agent, i.e. i >= 2) and i+1 (if any).
  int expected_state_readers() const { return (i_ >= 2 ? 1 : 0) + (i_ < n_ ? 1 : 0); }

  // Neighbour writers matched: count and the robot ids from their partitions.
  std::vector<int> matched_neighbour_ids() const {
    std::vector<int> ids;
    for (const auto ih : state_reader_.matched_publications()) {
      const auto info = state_reader_.matched_publication(ih);
      if (!info) continue;
      for (const auto& p : info->partitions) {
        if (p.rfind("robot/", 0) == 0) ids.push_back(std::stoi(p.substr(6)));
      }
    }
    return ids;
  }

  int wait_ready() {
    const auto start = Clock::now();
    RateLimit progress(std::chrono::seconds(5));
    progress.allow();
    while (!g_stop.load(std::memory_order_relaxed)) {
      const int sw = static_cast<int>(state_reader_.subscription_matched().current_count);
      const int sr = static_cast<int>(state_writer_.publication_matched().current_count);
      const int pw = static_cast<int>(pose_reader_.subscription_matched().current_count);
      const int cr = static_cast<int>(cmd_writer_.publication_matched().current_count);
      const int tw = static_cast<int>(tick_reader_.subscription_matched().current_count);
      if (sw > expected_state_writers() && progress.allow()) {
        log_->error("state reader matched {} writers, expected {}", sw, expected_state_writers());
      }
      if (sw == expected_state_writers() && sr >= expected_state_readers() && pw >= 1 &&
          cr >= 1 && tw >= 1) {
        const auto ids = matched_neighbour_ids();
        ready_ids_ = ids;
        match_ms_ = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
        if (!opt_.ready_dir.empty()) {
          std::filesystem::create_directories(opt_.ready_dir);
          write_file_atomic(opt_.ready_dir / ("agent_" + std::to_string(i_)), "ready\n");
        }
        ready_announcement_ = dds::announce_ready(participant_, dds::ReadyRole::kAgent, i_);
        log_->info("ready: matched neighbour writers {} (robots {}), plant, in {:.0f} ms",
                   sw, fmt_ids(ids), match_ms_);
        ready_ = true;
        return kExitOk;
      }
      if (progress.allow()) {
        log_->info("waiting for matches: state writers {}/{}, state readers {}/{}, pose {}, "
                   "command {}, tick {}",
                   sw, expected_state_writers(), sr, expected_state_readers(), pw, cr, tw);
      }
      waitset_.wait(std::chrono::milliseconds(5));
    }
    return kExitOk;  // stopped by a signal before starting
  }

  static std::string fmt_ids(const std::vector<int>& ids) {
    std::string s;
    for (int id : ids) {
      if (!s.empty()) s += ',';
      s += std::to_string(id);
    }
    return s;
  }

  // The scenario's sample-level network (sim/netem_network.hpp), the same model and
  // seeds as `cefc sim`: this agent owns only its incoming links (i-1 -> i, i+1 -> i),
  // and every link has its own stream seeded by (seed, from, to), so calling each link
  // once per step k with the sample published at k -- as Simulator::step_networked does
  // -- draws exactly the simulator's decisions for it; the order between the two links
  // (and between robots) does not matter.
  void make_network() {
    if (sc_.network.empty()) return;
    if (sc_.reading == core::Reading::kExact) {
      throw std::invalid_argument(
          "reading = exact with a network section (the exact reading uses no samples, so "
          "it cannot be impaired; use reading: delayed, or remove network)");
    }
    net_ = std::make_unique<netem::Network>(sim::network_config(sc_), n_);
    if (opt_.mode != Mode::kLockstep) return;
    pred_.rx = std::make_unique<sim::LinkReceiver>(*net_, pred_.id, i_, sc_.dt);
    if (foll_) foll_->rx = std::make_unique<sim::LinkReceiver>(*net_, foll_->id, i_, sc_.dt);
  }

  // Realtime model clock: seconds since this agent's control loop started, so windows
  // [from, to) are in run time (the agents start together, after the common readiness).
  double net_now_s() const {
    return 1e-9 * static_cast<double>(dds::monotonic_ns() - rt_start_ns_);
  }

  // Realtime: the sample becomes the one robot i holds (period index now_period).
  void hold(Neighbour& nb, const RobotStateData& s, std::int64_t now_period) {
    nb.held = core::HeldSample{s.pose.position(), s.v, s.tick, now_period};
    nb.last_stamp_ns = s.stamp_ns;
    if (nb.lost) {
      nb.lost = false;
      log_->info("robot {} is back", nb.id);
    }
  }

  // Realtime with a network: every copy released by now is fed in as received. A late,
  // reordered or duplicate copy of an older tick never replaces a newer one (the
  // lockstep receiver's freshest rule); a copy of an older writer generation is stale.
  void release(Neighbour& nb, std::int64_t now_period) {
    if (nb.queue.empty()) return;
    for (QueuedState& q : nb.queue.pop_ready(net_now_s())) {
      const bool newer =
          q.epoch > nb.held_epoch || (q.epoch == nb.held_epoch && q.s.tick > nb.held.tick);
      if (!newer) continue;
      nb.held_epoch = q.epoch;
      hold(nb, q.s, now_period);
    }
  }

  Neighbour* neighbour(int robot_id) {
    if (robot_id == pred_.id) return &pred_;
    if (foll_ && robot_id == foll_->id) return &*foll_;
    return nullptr;
  }

  // Takes every state sample; period is the realtime period index (lockstep: unused).
  void drain_states(std::int64_t now_period) {
    std::array<RobotStateData, dds::kMaxBatch> buf;
    std::array<dds::SampleInfo, dds::kMaxBatch> infos;
    for (;;) {
      const dds_return_t m = state_reader_.take(buf, infos);
      if (m <= 0) break;
      for (int j = 0; j < m; ++j) {
        const auto& s = buf[static_cast<std::size_t>(j)];
        const auto& info = infos[static_cast<std::size_t>(j)];
        Neighbour* nb = neighbour(s.robot_id);
        if (nb == nullptr) {
          ++foreign_samples_;
          continue;
        }
        if (!info.valid_data) {
          if (info.instance_state != DDS_IST_ALIVE) mark_lost(*nb, "its writer is gone");
          continue;
        }
        accept(*nb, s, info, now_period);
      }
    }
    if (net_ && opt_.mode == Mode::kRealtime) {
      release(pred_, now_period);
      if (foll_) release(*foll_, now_period);
    }
  }

  void accept(Neighbour& nb, const RobotStateData& s, const dds::SampleInfo& info,
              std::int64_t now_period) {
    ++nb.received;
    if (!finite_state(s)) {
      ++nb.dropped_nonfinite;
      if (warn_.allow()) log_->warn("dropped a non-finite state sample of robot {}", nb.id);
      return;
    }
    // A new writer (a restarted neighbour) starts its ticks again: ordering is per writer.
    if (info.publication_handle != nb.writer) {
      nb.writer = info.publication_handle;
      nb.last_tick = -1;
      ++nb.epoch;
    }
    if (s.tick <= nb.last_tick) {
      ++nb.dropped_out_of_order;
      if (warn_.allow()) {
        log_->warn("dropped out-of-order state of robot {}: tick {} after {}", nb.id, s.tick,
                   nb.last_tick);
      }
      return;
    }
    nb.last_tick = s.tick;
    if (opt_.mode == Mode::kLockstep) {
      nb.last_stamp_ns = s.stamp_ns;
      nb.pending.emplace(s.tick, s);
    } else if (net_) {
      // Through the model at the time DDS handed the sample over; drain_states releases.
      nb.queue.push(QueuedState{s, nb.epoch},
                    net_->decide(nb.id, i_, net_now_s(), sim::kStateSampleBytes));
    } else {
      hold(nb, s, now_period);
    }
  }

  void mark_lost(Neighbour& nb, const char* why) {
    if (nb.lost) return;
    nb.lost = true;
    nb.held.tick = -1;  // silent at once (core::is_silent)
    nb.writer = 0;
    nb.held_epoch = ++nb.epoch;  // copies still in the network from before are stale
    log_->warn("robot {} lost: {}", nb.id, why);
  }

  // Lockstep: takes poses and ticks into their buffers.
  void drain_poses() {
    std::array<dds::PoseData, dds::kMaxBatch> buf;
    std::array<dds::SampleInfo, dds::kMaxBatch> infos;
    for (;;) {
      const dds_return_t m = pose_reader_.take(buf, infos);
      if (m <= 0) break;
      for (int j = 0; j < m; ++j) {
        const auto& p = buf[static_cast<std::size_t>(j)];
        const auto& info = infos[static_cast<std::size_t>(j)];
        if (!info.valid_data || p.robot_id != i_) continue;
        if (!finite_pose(p)) {
          ++pose_nonfinite_;
          continue;
        }
        if (opt_.mode == Mode::kLockstep) {
          poses_.emplace(p.tick, p);
        } else if (!latest_pose_ || p.tick > latest_pose_->tick) {
          latest_pose_ = p;
        }
      }
    }
  }

  void drain_ticks() {
    std::array<dds::TickData, dds::kMaxBatch> buf;
    std::array<dds::SampleInfo, dds::kMaxBatch> infos;
    for (;;) {
      const dds_return_t m = tick_reader_.take(buf, infos);
      if (m <= 0) break;
      for (int j = 0; j < m; ++j) {
        if (!infos[static_cast<std::size_t>(j)].valid_data) continue;
        const auto& t = buf[static_cast<std::size_t>(j)];
        if (t.stop) stop_tick_ = true;
      }
    }
  }

  void drain_all(std::int64_t now_period) {
    drain_states(now_period);
    drain_poses();
    drain_ticks();
  }

  // Flushes the records at most every 100 ms of wall time.
  void maybe_flush() {
    const auto now = Clock::now();
    if (now - last_flush_ >= std::chrono::milliseconds(100)) {
      csv_->flush();
      last_flush_ = now;
    }
  }

  bool plant_gone() const {
    return pose_reader_.subscription_matched().current_count == 0;
  }

  // Waits (waitset, 50 ms slices for signals) until pred() holds. Returns kExitOk when it
  // holds, -1 on stop (signal or stop tick), kExitCommandTimeout on timeout, kExitError
  // when the plant disappeared.
  template <class Pred>
  int wait_for(const Pred& pred, const char* what, std::int64_t k) {
    const auto deadline = Clock::now() + std::chrono::milliseconds(opt_.step_timeout_ms);
    for (;;) {
      drain_all(k);
      if (pred()) return kExitOk;
      if (g_stop.load(std::memory_order_relaxed) || stop_tick_) return -1;
      if (Clock::now() > deadline) {
        log_->error("timeout waiting for {} of tick {}", what, k);
        return kExitCommandTimeout;
      }
      if (plant_gone()) {
        log_->error("the plant disappeared while waiting for {} of tick {}", what, k);
        return kExitError;
      }
      waitset_.wait(std::chrono::milliseconds(50));
    }
  }

  int run_lockstep() {
    const auto& off = chain_.offsets();
    const core::Vec2 off_f = i_ < n_ ? off[static_cast<std::size_t>(i_ + 1)] : core::Vec2::Zero();
    const core::Vec2 off_i = off[static_cast<std::size_t>(i_)];
    core::Vec2 v_prev = core::Vec2::Zero();  // v_i(-1) = 0
    core::LawOutput out;
    core::RobotView view;
    const int every = sc_.record_every;
    for (std::int64_t k = 0;; ++k) {
      // (1) the pose of tick k
      int rc = wait_for([&] { return poses_.count(k) > 0; }, "the pose", k);
      if (rc == -1) return kExitOk;
      if (rc != kExitOk) return rc;
      const dds::PoseData pose = poses_.at(k);
      poses_.erase(poses_.begin(), poses_.upper_bound(k));
      // (2) s_i(k) = (p_i(k), v_i(k-1))
      RobotStateData s;
      s.robot_id = i_;
      s.tick = k;
      s.stamp_ns = dds::monotonic_ns();
      s.pose = pose.pose;
      s.v = v_prev;
      s.set_law(out);
      if (const dds_return_t w = state_writer_.write(s); w != DDS_RETCODE_OK) {
        log_->error("state write of tick {} failed: {}", k, dds::retcode_text(w));
        return kExitError;
      }
      // (3) the neighbours' s_j(k)
      rc = wait_for(
          [&] { return pred_.pending.count(k) > 0 && (!foll_ || foll_->pending.count(k) > 0); },
          "the neighbours' state", k);
      if (rc == -1) return kExitOk;
      if (rc != kExitOk) return rc;
      // Reliable DDS delivered s_j(k); with a network, the simulator's LinkReceiver then
      // decides what robot i may use at k (the freshest copy released by k, its tick and
      // arrival step), exactly as Simulator::step_networked.
      const auto take_held = [k](Neighbour& nb) {
        const RobotStateData& d = nb.pending.at(k);
        core::HeldSample h{d.pose.position(), d.v, k, k};
        nb.pending.erase(nb.pending.begin(), nb.pending.upper_bound(k));
        if (nb.rx) h = nb.rx->on_step(k, h);
        return h;
      };
      const core::HeldSample pred = take_held(pred_);
      core::HeldSample foll;
      if (foll_) foll = take_held(*foll_);
      const auto mode = core::build_view(pose.pose.position(), off_i, off_f, pred,
                                         foll_ ? &foll : nullptr, k, policy_, view);
      count_mode(mode);
      if (core::control_step(sc_.law, mode, view, out) != core::LawStatus::kOk) ++law_nonfinite_;
      const core::Vec2 v = core::saturate(out.v, sc_.limits);
      // (4) the command, then the record
      dds::CommandData c;
      c.robot_id = i_;
      c.tick = k;
      c.stamp_ns = dds::monotonic_ns();
      c.v_world = v;
      if (const dds_return_t w = cmd_writer_.write(c); w != DDS_RETCODE_OK) {
        log_->error("command write of tick {} failed: {}", k, dds::retcode_text(w));
        return kExitError;
      }
      if (every > 0 && k % every == 0) {
        csv_->write_row(core::step_time(k, sc_.dt), i_, pose.pose, v, out);
      }
      v_prev = v;
      steps_ = k + 1;
      maybe_flush();
    }
  }

  void count_mode(core::ViewMode mode) {
    if (mode == core::ViewMode::kHold) ++hold_periods_;
    if (mode == core::ViewMode::kTail) ++tail_periods_;
    if (mode != last_mode_) {
      if (mode == core::ViewMode::kHold) {
        log_->warn("predecessor robot {} silent: holding position, commanding zero", pred_.id);
        ++pred_.stale_events;
      } else if (mode == core::ViewMode::kTail) {
        log_->warn("follower robot {} silent: acting as the tail (eq. 13)", foll_ ? foll_->id : -1);
        if (foll_) ++foll_->stale_events;
      } else {
        log_->info("neighbours back: normal mode");
      }
      last_mode_ = mode;
    }
  }

  // Sample ages [ns] at period start, for the json.
  void note_age(Neighbour& nb, std::int64_t now_ns) {
    if (nb.held.tick < 0) return;
    nb.max_age_ns = std::max(nb.max_age_ns, now_ns - nb.last_stamp_ns);
  }

  // DDS liveliness: the writer whose liveliness changed last, if it went not-alive, is
  // lost at once; several changes between two polls are left to the silent_after rule.
  void check_liveliness() {
    const auto st = state_reader_.liveliness_changed();
    if (st.not_alive_count_change <= 0) return;
    const auto info = state_reader_.matched_publication(st.last_publication_handle);
    if (!info) return;
    for (const auto& p : info->partitions) {
      if (p.rfind("robot/", 0) != 0) continue;
      if (Neighbour* nb = neighbour(std::stoi(p.substr(6)))) mark_lost(*nb, "DDS liveliness lost");
    }
  }

  // Realtime pose trigger (agent.hpp): after the period tick, waits on rt_waitset_ (the
  // pose reader's read condition and the tick reader's, which carries the plant's stop
  // tick) for the first pose whose tick is newer than the newest one held at the tick,
  // at most 2 plant periods and never past mid-period (a pose one plant period late,
  // a busy host's wake-up of the plant, is still waited for: with 1.5 periods about 1 %
  // of the periods fell back to a held pose 7.5-12 ms old). Returns false on
  // stop (signal or stop tick); a timeout keeps the newest pose held and is counted.
  bool wait_fresh_pose(std::int64_t period_end_ns) {
    const std::int64_t held_tick = latest_pose_ ? latest_pose_->tick : -1;
    const std::int64_t tick_ns = dds::monotonic_ns();
    const std::int64_t plant_period_ns = runtime::period_from_hz(opt_.plant_hz).count();
    const std::int64_t period_ns = period().count();
    // Never past mid-period: the rest is left for the step and a loaded host's wake-ups.
    const std::int64_t guard_ns = period_ns / 2;
    const std::int64_t deadline =
        std::min(tick_ns + plant_period_ns * 2, period_end_ns - guard_ns);
    for (;;) {
      if (latest_pose_ && latest_pose_->tick > held_tick) {
        ++pose_triggered_;
        return true;
      }
      if (g_stop.load(std::memory_order_relaxed) || stop_tick_) return false;
      const std::int64_t left = deadline - dds::monotonic_ns();
      if (left <= 0) {
        ++pose_wait_timeouts_;
        return true;
      }
      rt_waitset_.wait(std::chrono::nanoseconds(left));
      drain_poses();
      drain_ticks();
    }
  }

  int run_realtime() {
    const auto& off = chain_.offsets();
    const core::Vec2 off_f = i_ < n_ ? off[static_cast<std::size_t>(i_ + 1)] : core::Vec2::Zero();
    const core::Vec2 off_i = off[static_cast<std::size_t>(i_)];
    const std::int64_t period_ns = period().count();
    // The control loop starts with the plant: the first pose (the plant starts once every
    // agent is ready, seconds later for a large chain). Periods before it are not control
    // periods, so they are neither run nor counted as missed.
    const int first = wait_for([&] { return latest_pose_.has_value(); }, "the plant's first pose", 0);
    if (first != kExitOk) return first < 0 ? kExitOk : first;
    rt_start_ns_ = dds::monotonic_ns();
    core::Vec2 v_prev = core::Vec2::Zero();
    core::LawOutput out;
    core::RobotView view;
    const int every = sc_.record_every;
    timespec next{};  // the start of period p on the grid
    clock_gettime(CLOCK_MONOTONIC, &next);
    std::int64_t p = 0;
    while (!g_stop.load(std::memory_order_relaxed)) {
      drain_all(p);
      check_liveliness();
      if (stop_tick_) break;
      // Pose trigger: wait for a pose newer than the newest one held at the period tick.
      if (!wait_fresh_pose(runtime::to_ns(next) + period_ns)) break;
      drain_states(p);
      check_liveliness();
      const std::int64_t now_ns = dds::monotonic_ns();
      note_age(pred_, now_ns);
      if (foll_) note_age(*foll_, now_ns);
      if (latest_pose_) {
        const dds::PoseData& pose = *latest_pose_;
        RobotStateData s;
        s.robot_id = i_;
        s.tick = p;
        s.stamp_ns = now_ns;
        s.pose = pose.pose;
        s.v = v_prev;
        s.set_law(out);  // this period's state: the pose and the previous step's law output
        const auto mode = core::build_view(pose.pose.position(), off_i, off_f, pred_.held,
                                           foll_ ? &foll_->held : nullptr, p, policy_, view);
        count_mode(mode);
        if (core::control_step(sc_.law, mode, view, out) != core::LawStatus::kOk) ++law_nonfinite_;
        const core::Vec2 v = core::saturate(out.v, sc_.limits);
        // Age of a new pose when the loop uses it (its wait for the period + transport).
        if (pose.tick != last_used_pose_tick_) pose_age_ns_.push_back(now_ns - pose.stamp_ns);
        last_used_pose_tick_ = pose.tick;
        dds::CommandData c;
        c.robot_id = i_;
        c.tick = pose.tick;  // the plant's pose tick it was computed from (latency probe)
        c.stamp_ns = dds::monotonic_ns();
        c.v_world = v;
        cmd_writer_.write(c);
        // The state after the command: its two datagrams (one per neighbour) are not on
        // the pose -> command path the plant waits for; neighbours read it next period.
        state_writer_.write(s);
        if (every > 0 && p % every == 0) {
          // Plant time: the pose's plant step time plus the wall time since it was stamped.
          const double t = core::step_time(pose.tick, 1.0 / opt_.plant_hz) +
                           1e-9 * static_cast<double>(now_ns - pose.stamp_ns);
          csv_->write_row(t, i_, pose.pose, v, out);
        }
        v_prev = v;
        steps_ = p + 1;
      } else {
        ++periods_without_pose_;
      }
      maybe_flush();
      // Next period on the absolute monotonic grid; a late wake-up skips whole periods.
      runtime::add_ns(next, period_ns);
      const std::int64_t late = runtime::late_ns(next);
      if (late > 0) {
        const std::int64_t skipped = late / period_ns + 1;
        missed_periods_ += skipped;
        if (late_events_.size() < kMaxLateEvents) {
          late_events_.push_back({1e-9 * static_cast<double>(dds::monotonic_ns() - rt_start_ns_),
                                  late / 1000, skipped});
        }
        runtime::add_ns(next, skipped * period_ns);
        p += skipped;
        if (warn_.allow()) log_->warn("control loop late by {} us: skipped {} periods", late / 1000, skipped);
      }
      clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr);
      ++p;
    }
    return kExitOk;
  }

  nlohmann::json neighbour_json(const Neighbour& nb) const {
    return {{"robot", nb.id},
            {"samples_received", nb.received},
            {"dropped_nonfinite", nb.dropped_nonfinite},
            {"dropped_out_of_order", nb.dropped_out_of_order},
            {"stale_events", nb.stale_events},
            {"max_age_ms", 1e-6 * static_cast<double>(nb.max_age_ns)}};
  }

  // The model's counters of the links into robot i, keyed "from->to" (the fields of
  // summary.json's network.counters); {} without a network section.
  nlohmann::json network_json() const {
    nlohmann::json links = nlohmann::json::object();
    if (!net_) return links;
    std::vector<const Neighbour*> nbs{&pred_};
    if (foll_) nbs.push_back(&*foll_);
    for (const Neighbour* nb : nbs) {
      const netem::LinkCounters& c = net_->link(nb->id, i_).counters();
      nlohmann::json l = {{"sent", c.sent},           {"delivered", c.delivered},
                          {"dropped", c.dropped},     {"duplicated", c.duplicated},
                          {"reordered", c.reordered}, {"delayed", c.delayed}};
      // Realtime: copies decided (counted as delivered) but not yet released at exit.
      if (opt_.mode == Mode::kRealtime) l["queued_at_exit"] = nb->queue.size();
      links[netem::link_key(nb->id, i_)] = std::move(l);
    }
    return links;
  }

  void write_json(int rc, double wall_s) {
    nlohmann::json j;
    j["robot"] = i_;
    j["mode"] = runtime::to_string(opt_.mode);
    j["exit_code"] = rc;
    j["ready"] = ready_;
    j["steps"] = steps_;
    j["rows"] = csv_->rows();
    j["wall_time_s"] = wall_s;
    j["time_to_match_ms"] = match_ms_;
    nlohmann::json nbs = nlohmann::json::array();
    nbs.push_back(neighbour_json(pred_));
    if (foll_) nbs.push_back(neighbour_json(*foll_));
    j["neighbours"] = nbs;
    j["network"] = network_json();
    j["hold_periods"] = hold_periods_;
    j["tail_periods"] = tail_periods_;
    j["law_nonfinite"] = law_nonfinite_;
    j["pose_nonfinite"] = pose_nonfinite_;
    j["foreign_samples"] = foreign_samples_;
    j["missed_periods"] = missed_periods_;
    j["periods_without_pose"] = periods_without_pose_;
    if (opt_.mode == Mode::kRealtime) {
      j["pose_age_at_use"] = runtime::percentiles_json(pose_age_ns_);  // a new pose's age when used
      j["pose_triggered_periods"] = pose_triggered_;
      j["pose_wait_timeouts"] = pose_wait_timeouts_;
      j["scheduling"] = runtime::scheduling_json(sched_);
      nlohmann::json late = nlohmann::json::array();  // when and by how much the loop ran late
      for (const auto& e : late_events_) late.push_back({{"t_s", e.t_s}, {"late_us", e.late_us}, {"skipped", e.skipped}});
      j["late_events"] = late;
    }
    try {
      j["deadline_misses"] = state_reader_.requested_deadline_missed().total_count;
      // At readiness (the claim the tests check) and at exit (writers may be gone).
      j["matched_neighbour_writers"] = {{"count", ready_ids_.size()}, {"robots", ready_ids_}};
      const auto ids = matched_neighbour_ids();
      j["matched_neighbour_writers_at_exit"] = {{"count", ids.size()}, {"robots", ids}};
      j["expected_neighbour_writers"] = expected_state_writers();
    } catch (const std::exception& e) {
      j["dds_error"] = e.what();
    }
    write_file_atomic(opt_.out_dir / ("agent_" + std::to_string(i_) + ".json"), j.dump(2) + "\n");
  }

  core::Scenario sc_;
  AgentOptions opt_;
  int n_;
  int i_;
  std::shared_ptr<spdlog::logger> log_;
  core::FormationChain chain_;
  runtime::FifoScheduling sched_;  // before participant_: Cyclone's threads inherit it
  dds::Participant participant_;
  dds::Topics topics_;
  dds::Publisher own_pub_;
  dds::Subscriber own_sub_;
  dds::Subscriber nb_sub_;
  dds::Subscriber tick_sub_;
  dds::StateWriter state_writer_;
  dds::CommandWriter cmd_writer_;
  dds::StateReader state_reader_;
  dds::PoseReader pose_reader_;
  dds::TickReader tick_reader_;
  dds::ReadCondition state_cond_;
  dds::ReadCondition pose_cond_;
  dds::ReadCondition tick_cond_;
  dds::WaitSet waitset_;
  // Realtime pose trigger: new poses and ticks (the stop tick) only, not states.
  dds::ReadCondition rt_pose_cond_;
  dds::ReadCondition rt_tick_cond_;
  dds::WaitSet rt_waitset_;
  std::unique_ptr<io::TrajectoryCsvWriter> csv_;
  core::FallbackPolicy policy_;
  std::unique_ptr<netem::Network> net_;  // nullptr: no network section (perfect delivery)
  std::int64_t rt_start_ns_ = 0;         // realtime: the model's t = 0

  Neighbour pred_;
  std::optional<Neighbour> foll_;
  std::map<std::int64_t, dds::PoseData> poses_;
  std::optional<dds::PoseData> latest_pose_;
  bool stop_tick_ = false;
  bool ready_ = false;
  std::unique_ptr<dds::ReadyAnnouncement> ready_announcement_;  // idl/ready.hpp
  std::vector<int> ready_ids_;  // neighbour robots whose state writers matched at readiness
  double match_ms_ = 0.0;
  core::ViewMode last_mode_ = core::ViewMode::kNormal;
  RateLimit warn_;
  Clock::time_point last_flush_ = Clock::now();

  std::int64_t steps_ = 0;
  std::int64_t hold_periods_ = 0;
  std::int64_t tail_periods_ = 0;
  std::int64_t law_nonfinite_ = 0;
  std::int64_t pose_nonfinite_ = 0;
  std::int64_t foreign_samples_ = 0;
  std::int64_t missed_periods_ = 0;
  std::int64_t periods_without_pose_ = 0;
  std::int64_t pose_triggered_ = 0;      // realtime: periods stepped on a fresh pose
  std::int64_t pose_wait_timeouts_ = 0;  // realtime: no fresh pose in time (held one used)
  std::int64_t last_used_pose_tick_ = -1;
  std::vector<std::int64_t> pose_age_ns_;  // realtime latency instrumentation
  struct LateEvent {
    double t_s;             // since the loop started [s]
    std::int64_t late_us;   // how late the period tick was taken [us]
    std::int64_t skipped;   // periods skipped
  };
  static constexpr std::size_t kMaxLateEvents = 10000;
  std::vector<LateEvent> late_events_;     // realtime: the first kMaxLateEvents misses
};

}  // namespace

void AgentOptions::validate(const core::Scenario& sc) const {
  if (id < 1 || id > sc.n()) {
    throw std::invalid_argument("--id = " + std::to_string(id) + " (must be in [1, " +
                                std::to_string(sc.n()) + "], the scenario's followers)");
  }
  validate_common();
}

int run_agent(const core::Scenario& sc, const AgentOptions& opt) {
  opt.validate(sc);
  AgentOptions o = opt;
  o.config_xml = o.config_or_default(sc.n());
  Agent agent(sc, o);
  return agent.run();
}

void request_stop() noexcept { g_stop.store(true, std::memory_order_relaxed); }

}  // namespace cefc::agent
