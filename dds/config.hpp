// The project's one Cyclone DDS config generator. Every participant cefc makes (tools,
// agents, plant, tests) runs on its output; deploy scripts get it from the
// `cefc-dds-config` executable. The defaults keep DDS on loopback with unicast
// discovery:
//
//   <CycloneDDS xmlns="https://cdds.io/config"><Domain Id="D">
//     <General> NetworkInterface address="127.0.0.1", AllowMulticast false </General>
//     <Discovery> ParticipantIndex auto, MaxAutoParticipantIndex M,
//                 Peers: Peer Address="127.0.0.1" </Discovery></Domain></CycloneDDS>
//
// Cyclone 0.10 expands a peer without a port to the unicast discovery ports of
// participant indexes 0..M only, so M must cover every participant on the host;
// ports are 7400 + 250 D + 10 + 2 index, so index <= 119 keeps a domain's ports below
// the next domain's.
#pragma once

#include <string>
#include <vector>

namespace cefc::dds {

/// Largest domain id whose ports (7400 + 250 D + [0, 250)) fit below 65536.
inline constexpr int kMaxDomainId = 230;
/// Largest participant index whose ports stay inside its domain's 250-port block.
inline constexpr int kMaxParticipantIndex = 119;
/// Indexes added to `participants` when max_auto_participant_index is derived: room for
/// a monitor, a test probe or a restarted process whose old index is still held.
inline constexpr int kSpareParticipantIndexes = 4;

struct ConfigOptions {
  int domain_id = 0;                             ///< [0, kMaxDomainId]
  std::string interface_address = "127.0.0.1";  ///< IPv4 of the one interface DDS uses
  bool allow_multicast = false;                  ///< false: discovery by Peers only
  std::vector<std::string> peers = {"127.0.0.1"};///< IPv4 or IPv4:port; non-empty w/o multicast
  int participants = 8;                          ///< participants expected per host, [1, 119]
  /// 0: participants + kSpareParticipantIndexes, capped at kMaxParticipantIndex;
  /// otherwise in [participants, kMaxParticipantIndex].
  int max_auto_participant_index = 0;
  /// Tracing/Verbosity: "" (Cyclone's default: errors only) or one of none, severe,
  /// warning, info, config, fine, finer, finest.
  std::string verbosity;
  std::string trace_file = "stderr";             ///< Tracing/OutputFile, used with verbosity
  int max_message_size = 0;                      ///< General/MaxMessageSize [B]; 0: default
  std::string discovery_tag;                     ///< Discovery/Tag; "" = none; [A-Za-z0-9_.-]
};

/// MaxAutoParticipantIndex the options give (after validation).
int effective_max_participant_index(const ConfigOptions& o);

/// The Cyclone XML for o. Throws std::invalid_argument naming the field, the value and
/// the allowed range when an option is invalid.
std::string make_config_xml(const ConfigOptions& o);

/// Writes make_config_xml(o) to path; throws std::runtime_error if the file cannot be
/// written.
void write_config_file(const std::string& path, const ConfigOptions& o);

}  // namespace cefc::dds
