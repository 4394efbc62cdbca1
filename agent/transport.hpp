// What the control loops (lockstep_driver.hpp, realtime_loop.hpp) need from the world
// around one robot, as two small interfaces:
//
//   Transport: samples in (own poses, neighbour states, writer-lost events, the stop
//     signal), samples out (command, own state), and a bounded wait until something
//     arrives. Implementations: agent_dds/dds_transport.hpp (Cyclone DDS, the daemon) and
//     agent/in_memory_transport.hpp (tests, embedding). A transport does no control
//     logic: which sample is usable is the NeighbourTracker's decision.
//   Clock: the loop's time base in ns and an absolute sleep (MonotonicClock:
//     CLOCK_MONOTONIC with clock_nanosleep; an embedding may supply its own).
//
// Errors: send_* return false when the sample could not be handed over (the loop ends
// with an error); poll/wait never throw once constructed.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <utility>
#include <vector>

#include "agent/samples.hpp"

namespace cefc::agent {

/// The loop's handlers for what a transport delivers (called from Transport::poll).
class Inbox {
 public:
  virtual ~Inbox() = default;
  virtual void on_pose(const PoseSample& p) = 0;
  virtual void on_state(const StateSample& s) = 0;
  /// The writer `writer` of `robot_id`'s states is gone (DDS liveliness lost, instance
  /// disposed, writer deleted; 0 = unknown which): the neighbour is silent at once when
  /// it is the pinned writer (NeighbourTracker). `why` is a static string.
  virtual void on_writer_lost(int robot_id, const char* why, std::uint64_t writer) = 0;
  /// DDS liveliness says `writer` of robot_id's states is not alive: lost unless the
  /// loop's own samples of it say otherwise (the realtime loop judges on the pinned
  /// writer's samples, NeighbourTracker::on_writer_not_alive). Default: lost.
  virtual void on_writer_not_alive(int robot_id, std::uint64_t writer) {
    on_writer_lost(robot_id, "DDS liveliness lost", writer);
  }
  /// A stop tick from the tick writer `writer` (DDS: its publication handle). The loop
  /// ends only when it is the plant's (Transport::plant_tick_writer).
  virtual void on_stop(std::uint64_t writer) = 0;
  /// `count` samples of `kind` for `robot_id` were dropped by the transport itself (they
  /// count as if the loop had dropped them; the loops count them, others may ignore them).
  virtual void on_dropped(Dropped kind, int robot_id, std::int64_t count) {
    (void)kind;
    (void)robot_id;
    (void)count;
  }
};

/// What poll() and wait() look at.
enum Channel : unsigned {
  kPoses = 1u << 0,    ///< own pose measurements
  kStates = 1u << 1,   ///< neighbour states and writer-lost events
  kControl = 1u << 2,  ///< the stop signal
  kAll = kPoses | kStates | kControl,
};

class Transport {
 public:
  virtual ~Transport() = default;
  /// Hands every waiting message of `channels` to `in`, then returns.
  virtual void poll(Inbox& in, unsigned channels) = 0;
  /// Returns when a message of `channels` may be waiting or after `timeout`, whichever
  /// comes first (spurious returns are allowed).
  virtual void wait(std::chrono::nanoseconds timeout, unsigned channels) = 0;
  virtual bool send_command(const CommandSample& c) = 0;
  virtual bool send_state(const StateSample& s) = 0;
  /// True when the plant (the pose source) is known to be gone (lockstep gives up).
  virtual bool peer_gone() const { return false; }
  /// Identity of the plant's tick writer, pinned at start-up (DDS: the tick writer of
  /// the participant that writes this robot's poses, found at readiness); a stop tick
  /// of any other writer is ignored and counted by the loops. 0 = unknown: every stop
  /// tick is accepted (a transport that cannot tell writers apart).
  virtual std::uint64_t plant_tick_writer() const { return 0; }
  /// Identity of the plant's pose writer, pinned at start-up with the tick writer (DDS:
  /// the pose writer of the same participant); a pose of any other writer is dropped and
  /// counted by the loops (foreign_poses). 0 = unknown: every pose is accepted.
  virtual std::uint64_t plant_pose_writer() const { return 0; }
  /// The neighbours' state writers matched at start-up, (robot, writer) (DDS: at
  /// readiness, exactly one per neighbour); the loops pin them in the tracker when run()
  /// starts, so a forger's samples queued before the run cannot pin themselves. Empty:
  /// the first good sample of each neighbour pins its writer.
  virtual std::vector<std::pair<int, std::uint64_t>> neighbour_writers() const { return {}; }
  /// The loop's tracker pinned `writer` for robot_id's states (0: none, after a loss):
  /// a transport that filters before its reader's history (DDS: the admission) admits
  /// only that writer's samples of robot_id from now on. Default: nothing to do.
  virtual void pin_neighbour(int robot_id, std::uint64_t writer) {
    (void)robot_id;
    (void)writer;
  }
  /// Data-driven stepping: `on_data(channel)` is called on the transport's own receive
  /// thread whenever a message of `channel` (one of `channels`) may be waiting (DDS: a
  /// DATA_AVAILABLE listener per reader), so the loop polls that channel and steps
  /// without a wake-up of its own thread. An empty function removes it; once this
  /// returns, `on_data` is not running and never called again. Returns false when the
  /// transport cannot call back (the loop waits and polls).
  virtual bool set_data_callback(std::function<void(unsigned channel)> on_data, unsigned channels) {
    (void)on_data;
    (void)channels;
    return false;
  }
};

class Clock {
 public:
  virtual ~Clock() = default;
  virtual std::int64_t now_ns() const = 0;
  /// Sleeps until now_ns() >= t_ns (may return early on a signal).
  virtual void sleep_until(std::int64_t t_ns) = 0;
};

/// CLOCK_MONOTONIC; sleep_until is clock_nanosleep(TIMER_ABSTIME), interrupted by signals.
class MonotonicClock final : public Clock {
 public:
  std::int64_t now_ns() const override;
  void sleep_until(std::int64_t t_ns) override;
};

}  // namespace cefc::agent
