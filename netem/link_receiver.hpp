// The lockstep reading of one directed link of a scenario's sample-level network: the
// scenario's `network` section and seed as a netem configuration (network_config), and
// LinkReceiver, the receive path both the in-process simulator (sim::NetemSampleNetwork)
// and each agent's lockstep tracker (agent/neighbour_tracker.hpp) use. Each directed link
// has its own seeded stream, so a receiver that owns only its two incoming links draws
// exactly the decisions the simulator draws for them, provided it calls on_step once per
// step with the sample published at that step.
//
// Lockstep rule (delivery_queue.hpp, delay_steps): the sample robot `from` publishes at
// step k goes through the model at t_k = core::step_time(k, dt); a copy with delay d is
// usable from step k + max(0, ceil(d / dt - 1e-9)). At every step the receiver holds the
// freshest copy by publication step; `received` is the step that copy arrived (so the
// fallback rule of core/neighbours.hpp sees how long a neighbour was silent). Scenario
// windows are in scenario seconds [from, to), compared with t_k.
//
// Liveness (core/neighbours.hpp, docs/fallback.md): besides the samples, the link
// carries the writer's heartbeat (DDS liveliness rides on Cyclone's own protocol
// messages, which the sample-level model does not impair). It is modelled as delivered
// at every step, undelayed, except while the spec in force at t_k is a cut (is_cut: 100 %
// random loss, the scenario's way to kill a neighbour or a link). The HeldSample's
// `alive` is the last step a heartbeat got through.
#pragma once

#include <cstddef>
#include <cstdint>

#include "core/neighbours.hpp"
#include "core/scenario.hpp"
#include "netem/delivery_queue.hpp"
#include "netem/network.hpp"

namespace cefc::netem {

/// Size [bytes] the model charges for one state sample (matters only for `rate` and
/// `limit`); simulator and agent must pass the same value. It was sized for the
/// RobotState of 10 doubles and 3 ints plus RTPS/UDP/IP headers; the meet law's relay
/// (6 more doubles) is not charged, so `rate` results stay comparable with earlier runs
/// (an under-estimate of about 48 B per sample).
constexpr std::size_t kStateSampleBytes = 160;

/// True when `spec` drops every packet (random loss of 100 %, no ECN): a cut link, which
/// stops the modelled heartbeat too.
bool is_cut(const Spec& spec);

/// The scenario's network section and seed as a netem configuration.
NetworkConfig network_config(const core::Scenario& scenario);

/// The lockstep reading of one directed link from -> to, returning the HeldSample the
/// receiver holds. `net` must outlive the receiver.
class LinkReceiver {
 public:
  /// Throws std::out_of_range when from -> to is not a link of `net`, and
  /// std::invalid_argument when dt is not > 0.
  LinkReceiver(Network& net, int from, int to, double dt, std::size_t bytes = kStateSampleBytes);

  /// One call per step k (k = 0, 1, ... increasing) with the sample `from` published at
  /// k. Returns what the receiver holds at k: the freshest copy delivered by step k (tick
  /// = its publication step, received = the step it arrived, alive = the last step the
  /// heartbeat got through), or tick = -1 if none yet.
  const core::HeldSample& on_step(std::int64_t k, const core::HeldSample& published);

  const core::HeldSample& held() const { return held_; }
  const LinkCounters& counters() const { return net_->link(from_, to_).counters(); }
  int from() const { return from_; }
  int to() const { return to_; }

 private:
  Network* net_;
  int from_, to_;
  double dt_;
  std::size_t bytes_;
  LockstepReceiver<core::HeldSample> rx_;
  core::HeldSample held_;
  std::int64_t alive_ = -1;
};

}  // namespace cefc::netem
