// The sample-level network of a scenario: the scenario's `network` section and seed turned
// into netem models (netem/network.hpp), applied per directed link in lockstep. One piece
// of code for both users:
//   - the in-process simulator, through NetemSampleNetwork (a sim::SampleNetwork);
//   - each DDS agent's lockstep receive path, through LinkReceiver (one per incoming link,
//     on its own netem::Network built by network_config()).
// Each directed link has its own seeded stream, so an agent that owns only its two
// incoming links draws exactly the decisions the simulator draws for them, provided it
// calls on_step once per step with the sample published at that step.
//
// Lockstep rule (netem/delivery_queue.hpp, delay_steps): the sample robot `from`
// publishes at step k goes through the model at t_k = core::step_time(k, dt); a copy with
// delay d is usable from step k + max(0, ceil(d / dt - 1e-9)). At every step the receiver
// holds the freshest copy by publication step; `received` is the step that copy arrived
// (so the fallback policy of core/neighbours.hpp sees how long a neighbour was silent).
// Scenario windows are in scenario seconds [from, to), compared with t_k.
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "core/neighbours.hpp"
#include "core/scenario.hpp"
#include "netem/delivery_queue.hpp"
#include "netem/network.hpp"
#include "sim/simulator.hpp"

namespace cefc::sim {

/// Size [bytes] given to the model for one state sample (matters only for `rate` and
/// `limit`): the RobotState message's payload (about 12 doubles and a few ints) plus
/// RTPS/UDP/IP headers. Sim and agent must pass the same value.
constexpr std::size_t kStateSampleBytes = 160;

/// The scenario's network section and seed as a netem configuration.
netem::NetworkConfig network_config(const core::Scenario& scenario);

/// The lockstep reading of one directed link from -> to, returning the HeldSample the
/// receiver holds. `net` must outlive the receiver.
class LinkReceiver {
 public:
  /// Throws std::out_of_range when from -> to is not a link of `net`, and
  /// std::invalid_argument when dt is not > 0.
  LinkReceiver(netem::Network& net, int from, int to, double dt,
               std::size_t bytes = kStateSampleBytes);

  /// One call per step k (k = 0, 1, ... increasing) with the sample `from` published at
  /// k. Returns what the receiver holds at k: the freshest copy delivered by step k (tick
  /// = its publication step, received = the step it arrived), or tick = -1 if none yet.
  const core::HeldSample& on_step(std::int64_t k, const core::HeldSample& published);

  const core::HeldSample& held() const { return held_; }
  const netem::LinkCounters& counters() const { return net_->link(from_, to_).counters(); }
  int from() const { return from_; }
  int to() const { return to_; }

 private:
  netem::Network* net_;
  int from_, to_;
  double dt_;
  std::size_t bytes_;
  netem::LockstepReceiver<core::HeldSample> rx_;
  core::HeldSample held_;
};

/// The simulator's SampleNetwork for a scenario: one LinkReceiver per directed link into
/// a follower (i-1 -> i and i+1 -> i, i = 1..n). Not copyable or movable (the receivers
/// point at the owned Network).
class NetemSampleNetwork final : public SampleNetwork {
 public:
  /// Throws std::invalid_argument for a spec, link key or window netem rejects.
  explicit NetemSampleNetwork(const core::Scenario& scenario);
  NetemSampleNetwork(const NetemSampleNetwork&) = delete;
  NetemSampleNetwork& operator=(const NetemSampleNetwork&) = delete;

  core::HeldSample deliver(int from, int to, std::int64_t k,
                           const core::HeldSample& published) override;

  /// Counters of the links the simulator uses, keyed "from->to", ordered by key.
  std::map<std::string, netem::LinkCounters> counters() const;

  const netem::Network& network() const { return net_; }

 private:
  int n_;
  netem::Network net_;
  std::vector<std::unique_ptr<LinkReceiver>> rx_;  // [2 to]: to-1 -> to, [2 to + 1]: to+1 -> to
};

/// The network a simulation of `scenario` needs: nullptr when its network section is
/// empty (the simulator's perfect delivery, bit-identical to no network), else a
/// NetemSampleNetwork. Throws std::invalid_argument when the section is not empty and
/// the reading is exact (the exact reading solves the chain without samples).
std::unique_ptr<NetemSampleNetwork> make_sample_network(const core::Scenario& scenario);

}  // namespace cefc::sim
