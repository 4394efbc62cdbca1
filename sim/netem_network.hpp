// The simulator's sample-level network: the scenario's `network` section and seed as
// netem models, applied per directed link in lockstep through netem::LinkReceiver
// (netem/link_receiver.hpp: the rule, and the same receive path each agent's lockstep
// tracker uses, so `cefc run` draws the simulator's decisions bit for bit).
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "core/neighbours.hpp"
#include "core/scenario.hpp"
#include "netem/link_receiver.hpp"
#include "netem/network.hpp"
#include "sim/simulator.hpp"

namespace cefc::sim {

// The receive path lives in netem/ (the agent uses it too, without the simulator).
using netem::kStateSampleBytes;
using netem::LinkReceiver;
using netem::network_config;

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

/// Runs `scenario` in process over make_sample_network(scenario) (none: simulate()).
RunResult simulate_over_network(const core::Scenario& scenario, StepSink* sink = nullptr);

}  // namespace cefc::sim
