// An in-process Transport (agent/transport.hpp) for tests and embeddings: an
// InMemoryBus connects robots 1..n and whoever plays the plant (poses, robot 0's state,
// the stop signal, the commands). No DDS, no threads of its own; thread-safe (one mutex),
// so loops may run on threads of their own and block in wait().
//
// Routing: a state of robot j goes to the endpoints of j-1 and j+1 (robot 0's, published
// by the plant, goes to robot 1); a pose of robot i to robot i's endpoint; commands to
// the plant's queue (take_commands). Writer identity: each connect() is a new
// incarnation; states sent through an endpoint carry it as StateSample::writer (so a
// robot reconnected after a restart is a new writer, as with DDS); the plant's stop
// signal carries kPlantWriter (plant_tick_writer()), a forged one any other id. Nothing
// is lost or
// reordered: impairments are the NeighbourTracker's sample-level network.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <utility>
#include <vector>

#include "agent/transport.hpp"

namespace cefc::agent {

class InMemoryTransport;

class InMemoryBus {
 public:
  /// Robots 1..n; throws std::invalid_argument for n < 1.
  explicit InMemoryBus(int n);
  ~InMemoryBus();
  InMemoryBus(const InMemoryBus&) = delete;
  InMemoryBus& operator=(const InMemoryBus&) = delete;

  /// Robot i's endpoint (i in [1, n], else std::invalid_argument). A second connect for
  /// the same robot replaces the first (a restart): the old endpoint gets nothing more.
  /// The bus must outlive the endpoint.
  std::unique_ptr<InMemoryTransport> connect(int robot);

  // --- the plant's side ---
  void publish_pose(const PoseSample& p);
  /// A state as sent by robot s.robot_id (0: the reference, from the plant). s.writer is
  /// kept as given (0 = the robot's first writer).
  void publish_state(const StateSample& s);
  /// The stop signal from the tick writer `writer` (kPlantWriter: the plant's; any other
  /// value plays a forger, whose stop the loops ignore).
  void publish_stop(std::uint64_t writer = kPlantWriter);
  /// robot's state writer `writer` is gone (DDS: liveliness lost; 0 = unknown which):
  /// its neighbours are told.
  void lose_writer(int robot, std::uint64_t writer = 0);
  static constexpr std::uint64_t kPlantWriter = 0xC0FFEEULL;
  /// Appends the commands sent since the last call, in send order.
  void take_commands(std::vector<CommandSample>& out);
  /// Blocks until a command is waiting or `timeout` passed.
  void wait_commands(std::chrono::nanoseconds timeout);

  int n() const { return n_; }

 private:
  friend class InMemoryTransport;
  struct Inbox {
    std::deque<PoseSample> poses;
    std::deque<StateSample> states;
    std::deque<std::pair<int, std::uint64_t>> lost;
    std::deque<std::uint64_t> stops;  // stop signals by tick writer
    std::uint64_t incarnation = 0;  // of the endpoint connected now
  };
  void deliver_state_locked(const StateSample& s);

  int n_;
  std::mutex mu_;
  std::condition_variable cv_;
  std::vector<Inbox> in_;  // [robot]
  std::vector<CommandSample> commands_;
  std::uint64_t next_incarnation_ = 1;
};

class InMemoryTransport final : public Transport {
 public:
  void poll(Inbox& in, unsigned channels) override;
  void wait(std::chrono::nanoseconds timeout, unsigned channels) override;
  bool send_command(const CommandSample& c) override;
  bool send_state(const StateSample& s) override;
  std::uint64_t plant_tick_writer() const override { return InMemoryBus::kPlantWriter; }
  int robot() const { return robot_; }
  std::uint64_t writer() const { return incarnation_; }

 private:
  friend class InMemoryBus;
  InMemoryTransport(InMemoryBus& bus, int robot, std::uint64_t incarnation)
      : bus_(&bus), robot_(robot), incarnation_(incarnation) {}
  bool current_locked() const;
  bool ready_locked(unsigned channels) const;
  InMemoryBus* bus_;
  int robot_;
  std::uint64_t incarnation_;
  // poll() hands messages over outside the lock (a handler may send).
  std::vector<PoseSample> poses_;
  std::vector<StateSample> states_;
  std::vector<std::pair<int, std::uint64_t>> lost_;
  std::vector<std::uint64_t> stops_;
};

}  // namespace cefc::agent
