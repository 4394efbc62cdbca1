// `cefc run --net packet`: every robot in its own network namespace behind the packet
// router (`cefc-netem`, netem/README.md "Packet router"). Robot r = 0..n lives in
// namespace cefc<RUN>_r<r> at 10.213.<b>.<r+1>; the plant (which also plays robot 0, the
// reference) runs in robot 0's namespace and serves every robot. The router applies the
// scenario's network section per directed link (--default, --link, --seed; windows are
// rejected by the caller: the router has none). The plant's own traffic (0->i for
// i >= 2, i->0) is left unimpaired; 0->1 is robot 0's state link and so also carries
// robot 1's poses.
//
// prepare(): a free run id and `cefc-netem layout` (the namespaces and addresses, for
// the plan: tools/run/plan.hpp writes each robot's Cyclone config with its address, no
// multicast, peers = every robot, plain or with its enclave's <Security>: the router
// only relays datagrams, so DDS Security works through it unchanged). start(): `cefc-netem
// up` as net_sup's child 0 ("router"), waits until its state file says "routing"
// (20 s). Throws
// std::runtime_error naming the step that failed (with the log's tail). Teardown:
// down() (`cefc-netem down --run RUN`, idempotent) runs in every path once `up` was
// started, from the destructor at the latest.
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/scenario.hpp"
#include "dds/config.hpp"
#include "netem/link_model.hpp"
#include "runtime/supervisor.hpp"
#include "tools/run/plan.hpp"

namespace cefc::tools::run {

struct PacketNet {
  std::filesystem::path netem;               ///< the cefc-netem executable
  std::string run;                           ///< the run id (1-6 chars of [0-9a-z])
  std::filesystem::path logs;                ///< DIR/logs
  std::vector<std::string> netns, address;   ///< by robot 0..n
  bool up = false;
  /// A run id and the router's layout of `robots` robots (see above).
  PacketLayout prepare(int robots, const std::filesystem::path& out);
  /// Starts the router (see above); prepare() first when it was not called.
  void start(const core::Scenario& sc, const std::filesystem::path& out, runtime::ProcessSupervisor& net_sup);
  void down();
  ~PacketNet() { down(); }
};

/// The ip tool (iproute2); throws std::runtime_error when it is not found.
std::filesystem::path find_ip();


}  // namespace cefc::tools::run
