#include "netem/link_receiver.hpp"

#include <cstdint>
#include <stdexcept>
#include <string>

namespace cefc::netem {

bool is_cut(const Spec& spec) {
  return spec.loss_model == LossModel::kRandom && spec.loss == UINT32_MAX && !spec.ecn;
}

NetworkConfig network_config(const core::Scenario& scenario) {
  NetworkConfig c;
  c.default_spec = scenario.network.default_spec;
  c.links = scenario.network.links;
  for (const core::NetworkWindow& w : scenario.network.windows) {
    c.windows.push_back(Window{w.from, w.to, w.links, w.spec});
  }
  c.seed = scenario.seed;
  return c;
}

LinkReceiver::LinkReceiver(Network& net, int from, int to, double dt, std::size_t bytes)
    : net_(&net), from_(from), to_(to), dt_(dt), bytes_(bytes), rx_(from, to) {
  if (!(dt > 0.0)) {
    throw std::invalid_argument("LinkReceiver " + link_key(from, to) + ": dt = " +
                                std::to_string(dt) + " (must be > 0)");
  }
  (void)net.link(from, to);  // throws std::out_of_range for a non-link
}

const core::HeldSample& LinkReceiver::on_step(std::int64_t k, const core::HeldSample& published) {
  if (!is_cut(net_->spec_at(from_, to_, core::step_time(k, dt_)))) alive_ = k;
  const std::int64_t before = rx_.held_step();
  const auto& held = rx_.step(*net_, k, dt_, published, bytes_);
  if (rx_.held_step() > before) {  // a fresher copy arrived in this step
    held_ = *held;
    held_.tick = rx_.held_step();
    held_.received = k;
  }
  held_.alive = alive_;
  return held_;
}

}  // namespace cefc::netem
