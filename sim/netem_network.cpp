#include "sim/netem_network.hpp"

#include <stdexcept>
#include <string>

namespace cefc::sim {

NetemSampleNetwork::NetemSampleNetwork(const core::Scenario& scenario)
    : n_(scenario.n()), net_(network_config(scenario), scenario.n()) {
  rx_.resize(2 * static_cast<std::size_t>(n_) + 2);
  for (int i = 1; i <= n_; ++i) {
    const auto at = 2 * static_cast<std::size_t>(i);
    rx_[at] = std::make_unique<LinkReceiver>(net_, i - 1, i, scenario.dt);
    if (i < n_) rx_[at + 1] = std::make_unique<LinkReceiver>(net_, i + 1, i, scenario.dt);
  }
}

core::HeldSample NetemSampleNetwork::deliver(int from, int to, std::int64_t k,
                                             const core::HeldSample& published) {
  const auto at = 2 * static_cast<std::size_t>(to) + (from > to ? 1 : 0);
  if (to < 1 || to > n_ || (from != to - 1 && from != to + 1) || !rx_[at]) {
    throw std::out_of_range("NetemSampleNetwork: " + netem::link_key(from, to) +
                            " is not a link into a follower");
  }
  return rx_[at]->on_step(k, published);
}

std::map<std::string, netem::LinkCounters> NetemSampleNetwork::counters() const {
  std::map<std::string, netem::LinkCounters> out;
  for (const auto& r : rx_) {
    if (r) out.emplace(netem::link_key(r->from(), r->to()), r->counters());
  }
  return out;
}

std::unique_ptr<NetemSampleNetwork> make_sample_network(const core::Scenario& scenario) {
  if (scenario.network.empty()) return nullptr;
  if (scenario.reading == core::Reading::kExact) {
    throw std::invalid_argument(
        "reading = exact with a network section: the exact reading solves the whole chain "
        "at once and uses no samples, so it cannot be impaired (use reading: delayed, or "
        "remove network)");
  }
  return std::make_unique<NetemSampleNetwork>(scenario);
}

RunResult simulate_over_network(const core::Scenario& scenario, StepSink* sink) {
  const auto network = make_sample_network(scenario);
  return Simulator(scenario).run(sink, network.get());
}

}  // namespace cefc::sim
