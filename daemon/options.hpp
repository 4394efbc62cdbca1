// What the two DDS daemons, cefc-agent and cefc-plant, share: their common options (with
// validation), their default Cyclone config, and the QoS profiles of their topics.
// (Their common command-line options are daemon/cli.hpp.)
#pragma once

#include <chrono>
#include <filesystem>
#include <string>

#include "dds/dds.hpp"
#include "runtime/options.hpp"

namespace cefc::daemon {

/// What cefc-agent's and cefc-plant's options share (AgentOptions, PlantOptions).
struct CommonOptions {
  std::filesystem::path out_dir;    ///< CSV and JSON outputs go here
  runtime::Mode mode = runtime::Mode::kLockstep;
  int domain = 0;                   ///< DDS domain id
  std::string config_xml;           ///< Cyclone XML (make_config_xml); "" = generate
  std::filesystem::path ready_dir;  ///< readiness files; "" = none
  double control_hz = 50.0;         ///< realtime control rate [Hz]
  double plant_hz = 200.0;          ///< the plant's realtime integration and pose rate [Hz]
  /// Throws std::invalid_argument naming the option: --domain in [0, kMaxDomainId],
  /// --plant-hz in (0, 100000], --control-hz in (0, plant-hz], --out non-empty.
  void validate_common() const;
  /// config_xml, or default_config_xml(domain, n) when it is empty.
  std::string config_or_default(int n) const;
};

/// The Cyclone XML for a process of a run of n robots on `domain` (make_config_xml,
/// participant indexes for n + 2 participants).
std::string default_config_xml(int domain, int n);

/// The realtime RobotState liveliness lease [control periods]: a killed writer is
/// reported lost about this long after its last write. It must exceed the bursts of
/// lost state datagrams a link is expected to have (under the packet-level router every
/// write is the only liveliness assertion, so 10 lost in a row -- 1e-3 at 50 % random
/// loss -- is a false "gone"); equal to core::FallbackPolicy's default alive_lease.
constexpr int kStateLeasePeriods = 10;

/// RobotState: lockstep reliable keep-last 16 (dds::Qos::lockstep()); realtime
/// best-effort keep-last 1 with a deadline of one control period and MANUAL_BY_TOPIC
/// liveliness with a lease of kStateLeasePeriods periods, asserted by every write (AUTOMATIC with so
/// short a lease makes Cyclone send a reliable ParticipantMessageData to every other
/// participant every 80 % of it: N^2 datagrams, 2/3 of a 50-agent run's traffic).
dds::Qos state_qos(runtime::Mode mode, std::chrono::nanoseconds control_period);
/// Poses and commands: lockstep as states; realtime best-effort keep-last 1.
dds::Qos stream_qos(runtime::Mode mode);

/// The history depth of the mode's streams: lockstep 16 (Qos::lockstep), realtime 1.
constexpr std::int32_t history_depth(runtime::Mode mode) {
  return mode == runtime::Mode::kLockstep ? dds::kLockstepDepth : 1;
}
/// A reader's QoS: `qos` with RESOURCE_LIMITS of `instances` keys (the robot ids the
/// reader may legitimately see; 1 for a keyless topic) of `depth` samples each, so no
/// writer can make the reader hold more.
dds::Qos bounded(dds::Qos qos, int instances, std::int32_t depth);

}  // namespace cefc::daemon
