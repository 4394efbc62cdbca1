// NeighbourTracker: what robot i knows about its chain neighbours (i-1 and, unless i is
// the last robot, i+1), and the single place that decides which neighbour sample the
// control step may use. No DDS: a transport hands samples in (agent/transport.hpp).
//
// Decisions taken here, per neighbour, in this order (on_sample):
//   - intake: a sample of a robot that is not a neighbour is foreign (counted, ignored);
//   - partition: a sample read in another robot's partition than its robot_id's
//     (StateSample::partition set and != robot_id: robot 3's identity publishing
//     "robot 1" in robot/3) is dropped and counted (wrong_partition, kWrongPartition),
//     before pinning, so such a writer is never pinned, not even after a loss;
//   - writer pinning: StateSample::writer identifies the sender. The writer matched at
//     start-up (pin_writer; else the first writer whose sample passes the checks below)
//     is PINNED for that robot; a sample of any other
//     writer while the pinned one is live is dropped and counted (foreign_writer,
//     kForeignWriter): a second live writer for a robot (a forger on the domain) is
//     never used and never resets the ordering. Only when the pinned writer is lost
//     (on_writer_lost for it: not matched, instance disposed; on_writer_not_alive: DDS
//     liveliness, believed only when the pinned writer's own samples stopped for
//     fallback.alive_lease - 1 periods, so a flood that delays the DDS status cannot
//     fake it) is the next writer pinned, and only one whose participant announced
//     readiness as that robot (StateSample::announced; the same writer back always):
//     the documented restart (writer_restarts, kWriterRestart, unless it is the same
//     writer back), a new epoch whose ticks start again at 0; any other writer's
//     samples are dropped and count as foreign_writer unless that writer announces
//     itself within kAnnouncementGracePeriods (a restarted agent's first states may
//     arrive before its announcement; counted at the latest in report());
//   - a non-finite pose or velocity is dropped (dropped_nonfinite); a pose or velocity
//     outside the scenario's StateBounds (state_bounds()) is dropped (implausible);
//   - ordering is per writer: a tick not greater than the newest accepted one of the
//     pinned writer is dropped (dropped_out_of_order);
//   - writer lost (on_writer_lost: DDS liveliness lost, instance disposed): the
//     neighbour is silent at once; copies of the old epoch still in the sample-level
//     network are stale; the next accepted sample brings it back. A loss reported for
//     a writer that is not the pinned one (a forger leaving) changes nothing;
//   - staleness and liveness: core::is_silent on the held sample (nothing held, no
//     sign of life for fallback.alive_lease periods, or no new sample for
//     fallback.silent_after periods), so the shared fallback of core/neighbours.hpp
//     applies (ChainFollower: missing samples of an alive neighbour bridged by the
//     prediction, silent follower -> tail, silent predecessor -> hold). stale_events
//     counts the entries into hold (predecessor) and tail (follower) (note_mode).
//     HeldSample::alive: lockstep, the link receiver's heartbeat model (with a network;
//     netem/link_receiver.hpp); realtime, release() sets it to the period unless the
//     writer was reported lost or the sample-level network cuts the link (netem::is_cut).
//   - sample-level network (scenario `network`, seed; netem/README.md), links j -> i:
//     lockstep: take_lockstep(k) passes s_j(k) through netem::LinkReceiver (the
//     simulator's receive path, bit for bit); realtime: each accepted sample goes through
//     netem::Network::decide at net_now_s and waits in a DeliveryQueue until release()
//     (freshest tick of the newest epoch wins).
// Lockstep keeps samples by tick until take_lockstep(k) (a neighbour may be ahead);
// realtime holds the newest sample with received = the period it was taken in.
// Units: ticks are steps (lockstep) or periods (realtime); times in ns, net_now_s in s.
// Errors: the constructor throws std::invalid_argument (self out of [1, n]; a network
// section with the exact reading); nothing else throws.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "agent/diagnostics.hpp"
#include "agent/samples.hpp"
#include "core/neighbours.hpp"
#include "core/scenario.hpp"

namespace cefc::agent {

enum class Role : std::uint8_t { kPredecessor, kFollower };

enum class Intake : std::uint8_t {
  kAccepted, kForeign, kNonFinite, kOutOfOrder, kForeignWriter, kImplausible, kWrongPartition
};

/// Plausibility bounds of a neighbour's state, from the scenario (per world axis):
///   v_ceiling = kImplausibleFactor x max(v_max, the reference's largest axis speed)
///               (v_max infinite: kNoLimitCeiling), the plant's command_guard.hpp rule;
///   |v_x|, |v_y| <= v_ceiling;
///   |x|, |y| <= extent + duration x v_ceiling, extent = the largest |x| or |y| of the
///               initial poses (robot 0 included).
/// No robot of the scenario can get further (each moves at most v_max, the reference at
/// its own speed; the factor 10 is the margin for a realtime run's overrun). Example:
/// the paper's robots (extent 8 m), v_max 1 m/s, 80 s: |x|, |y| <= 808 m, |v| <= 10 m/s.
struct StateBounds {
  static constexpr double kImplausibleFactor = 10.0;
  static constexpr double kNoLimitCeiling = 1e3;  ///< [m/s]
  double position = 0.0;  ///< [m]
  double speed = 0.0;     ///< [m/s] per axis
  bool contains(const StateSample& s) const;
};
StateBounds state_bounds(const core::Scenario& sc);

class NeighbourTracker {
 public:
  /// Robot `self` of sc.n(); fallback, network, seed and dt from the scenario. `sink`
  /// (optional, must outlive the tracker) gets the lost/back/dropped events.
  NeighbourTracker(const core::Scenario& sc, int self, TimeMode mode,
                   DiagnosticsSink* sink = nullptr);
  ~NeighbourTracker();
  NeighbourTracker(const NeighbourTracker&) = delete;
  NeighbourTracker& operator=(const NeighbourTracker&) = delete;

  // --- intake ---
  /// One received state sample. now_period: realtime period index (lockstep: unused);
  /// net_now_s: realtime time of the sample-level network [s] (used with a network).
  Intake on_sample(const StateSample& s, std::int64_t now_period = 0, double net_now_s = 0.0);
  /// Pins `writer` as robot_id's (the writer matched at start-up) unless one is pinned
  /// already; ignored for non-neighbours.
  void pin_writer(int robot_id, std::uint64_t writer);
  /// The writer `writer` of robot_id's states is gone: silent at once when it is the
  /// pinned writer or writer = 0 (unknown: the robot's writer); ignored for a writer
  /// that is not the pinned one and for non-neighbours.
  void on_writer_lost(int robot_id, const char* why, std::uint64_t writer = 0);
  /// DDS says `writer` is not alive (realtime): lost when it is the pinned writer and no
  /// sample of it was accepted for fallback.alive_lease - 1 periods before now_period;
  /// otherwise doubted, and lost by release() should its samples stay away that long.
  void on_writer_not_alive(int robot_id, std::uint64_t writer, std::int64_t now_period);
  /// The writer pinned for robot_id now (0: none, or not a neighbour).
  std::uint64_t pinned_writer(int robot_id) const;
  /// Calls pin(robot, writer) for each neighbour whose pinned writer changed since the
  /// last call (the transport's admission follows the tracker: Transport::pin_neighbour).
  template <class F>
  void sync_pins(F&& pin) {
    for (Slot* nb : {&pred_, foll_.get()}) {
      if (nb == nullptr) continue;
      const std::uint64_t w = nb->pinned ? nb->writer : 0;
      if (w == nb->synced) continue;
      nb->synced = w;
      pin(nb->id, w);
    }
  }
  /// `count` states of robot_id the transport dropped before they reached on_sample
  /// (its admission): counted as on_sample would have (foreign robot, foreign writer,
  /// wrong partition). kForeignPose is not the tracker's: ignored.
  void count_dropped(Dropped kind, int robot_id, std::int64_t count);

  // --- lockstep ---
  /// Both neighbours' samples of tick k arrived.
  bool has_tick(std::int64_t k) const;
  /// Takes s_j(k) of each neighbour (has_tick(k) must hold) as the held sample, through
  /// the link receiver with a network; drops buffered samples of ticks <= k.
  void take_lockstep(std::int64_t k);

  // --- realtime ---
  /// Marks each neighbour alive at now_period (unless lost or cut at net_now_s) and, with
  /// a network, feeds in every copy released by net_now_s as received at now_period.
  void release(std::int64_t now_period, double net_now_s);
  /// At period start (realtime): the max-age bookkeeping (now_ns minus the held sample's
  /// stamp) and each held sample's HeldSample::origin, the period its stamp falls in on
  /// this robot's grid: now_period - round(age / period_ns) (the age meet_delay
  /// compensates; stamps are CLOCK_MONOTONIC, one clock for every process of a host;
  /// the realtime loop moves the stamps of a link on another clock onto its own).
  void note_ages(std::int64_t now_ns, std::int64_t now_period, std::int64_t period_ns);

  // --- what the control step uses ---
  const core::HeldSample& predecessor() const { return pred_.held; }
  /// nullptr for the chain's last robot.
  const core::HeldSample* follower() const { return foll_ ? &foll_->held : nullptr; }
  bool silent(Role r, std::int64_t now) const;
  const core::FallbackPolicy& fallback() const { return fallback_; }
  const StateBounds& bounds() const { return bounds_; }
  /// Counts a stale event when the step's mode changes into hold (predecessor) or tail
  /// (follower), and reports the change to the sink.
  void note_mode(core::ViewMode mode);

  // --- counters ---
  bool has_follower() const { return foll_ != nullptr; }
  int id(Role r) const { return slot(r).id; }
  const NeighbourCounters& counters(Role r) const { return slot(r).c; }
  std::int64_t foreign_samples() const { return foreign_; }
  bool has_network() const { return net_ != nullptr; }
  /// The neighbours' counters and, with a network, the links into this robot.
  void report(Summary& s) const;

 private:
  // The sample-level network (netem, internal to neighbour_tracker.cpp): the links into
  // this robot, and per neighbour its lockstep LinkReceiver or realtime DeliveryQueue.
  struct Net;
  struct SlotNet;
  static constexpr std::int64_t kNever = INT64_MIN / 2;
  struct Slot {
    int id = -1;
    std::vector<StateSample> pending;          // lockstep: by tick, ascending
    core::HeldSample held;                     // what the step uses
    std::unique_ptr<SlotNet> net;              // with a network
    std::uint64_t epoch = 0;                   // writer generation of new samples
    std::uint64_t held_epoch = 0;              // writer generation of `held`
    std::int64_t last_tick = -1;               // newest accepted tick of this writer
    std::uint64_t writer = 0;                  // the pinned writer (when pinned)
    bool pinned = false;                       // a writer is pinned and live
    bool ever_pinned = false;                  // a later pin is a restart
    std::int64_t last_stamp_ns = 0;            // stamp of the held sample
    std::int64_t last_rx = kNever;             // realtime: period of the newest accepted sample
    bool doubted = false;                      // DDS said not alive, its samples said otherwise
    std::uint64_t synced = 0;                  // the pin last given to sync_pins
    std::uint64_t unjudged_writer = 0;         // after a loss: a writer not (yet) announced ...
    std::int64_t unjudged = 0;                 // ... its samples dropped so far ...
    std::int64_t unjudged_since = 0;           // ... since this period (hold_unjudged)
    bool lost = false;
    NeighbourCounters c;
  };
  Slot* find(int robot_id);
  const Slot* find(int robot_id) const;
  const Slot& slot(Role r) const { return r == Role::kPredecessor ? pred_ : *foll_; }
  void hold(Slot& nb, const StateSample& s, std::int64_t now_period);
  void mark_lost(Slot& nb, const char* why);
  // Periods a writer seen after a loss may take to announce itself before its dropped
  // samples count as foreign (2 s at 50 Hz; an announcement arrives within ms).
  static constexpr std::int64_t kAnnouncementGracePeriods = 100;
  void hold_unjudged(Slot& nb, std::uint64_t writer, std::int64_t now_period);
  // Counts the unjudged samples as foreign once the grace is over (kNever: now).
  void judge(Slot& nb, std::int64_t now_period);
  void emit(const Event& e) const {
    if (sink_ != nullptr) sink_->on_event(e);
  }

  int self_;
  TimeMode mode_;
  core::FallbackPolicy fallback_;
  StateBounds bounds_;
  DiagnosticsSink* sink_;
  std::unique_ptr<Net> net_;  // nullptr: perfect delivery
  Slot pred_;
  std::unique_ptr<Slot> foll_;
  std::int64_t foreign_ = 0;
  core::ViewMode last_mode_ = core::ViewMode::kNormal;
};

}  // namespace cefc::agent
