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
//
// With ConfigOptions::security set (a keystore enclave's files, made by `cefc keys`), the
// Domain also gets DDS Security 1.1 (docs/security.md):
//
//   <Security><Authentication> IdentityCA, IdentityCertificate, PrivateKey </Authentication>
//             <AccessControl> PermissionsCA, Governance, Permissions </AccessControl>
//   </Security>     (the plugins' default libraries: dds_security_auth, _ac, _crypto)
//
// each value a file: URI of an absolute path. Without it the output is unchanged.
#pragma once

#include <string>
#include <vector>

namespace cefc::dds {

/// The largest domain id, the one limit of every program, script and grant (0..230):
/// its ports, 7400 + 250 D + [0, 250), stay below 65536, and the keystore's governance
/// and permissions grant exactly 0..kMaxDomainId.
inline constexpr int kMaxDomainId = 230;
/// Largest participant index whose ports stay inside its domain's 250-port block.
inline constexpr int kMaxParticipantIndex = 119;
/// Indexes added to `participants` when max_auto_participant_index is derived: room for
/// a monitor, a test probe or a restarted process whose old index is still held.
inline constexpr int kSpareParticipantIndexes = 4;

/// The six files of one DDS Security identity (absolute paths, no XML special characters).
struct SecurityFiles {
  std::string identity_ca;       ///< identity CA certificate (PEM)
  std::string identity_cert;     ///< this participant's certificate, signed by identity_ca
  std::string private_key;       ///< its private key (PEM, unencrypted)
  std::string permissions_ca;    ///< permissions CA certificate (PEM)
  std::string governance;        ///< governance document, S/MIME signed by permissions_ca
  std::string permissions;       ///< this participant's permissions, S/MIME signed
  bool empty() const { return identity_ca.empty() && identity_cert.empty() && private_key.empty() &&
                              permissions_ca.empty() && governance.empty() && permissions.empty(); }
};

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
  /// Sizing/ReceiveBufferSize [B], [262144, 16777216]; 0: Cyclone's 1 MiB. Each receive
  /// thread carves incoming messages from one such buffer and takes a fresh one when it is
  /// full, so a process's resident memory rises by up to this much, then falls back: a
  /// sawtooth whose period is this size over the bytes/s the thread receives (discovery
  /// traffic, about 1.6 kB/s here: 1 MiB gives a 10-minute tooth that looks like a leak in
  /// a soak; 256 KiB, the default, 2.5 minutes). Cyclone's 128 KiB message chunks fit.
  int receive_buffer_size = 262144;
  std::string discovery_tag;                     ///< Discovery/Tag; "" = none; [A-Za-z0-9_.-]
  SecurityFiles security;                        ///< empty: no <Security>; else all six set
};

/// MaxAutoParticipantIndex the options give (after validation).
int effective_max_participant_index(const ConfigOptions& o);

/// The Cyclone XML for o. Throws std::invalid_argument naming the field, the value and
/// the allowed range when an option is invalid.
std::string make_config_xml(const ConfigOptions& o);

/// Throws std::runtime_error naming the file and the config element when a file: URI of
/// xml's <Security> section is not a readable regular file (Cyclone's own message for that
/// is a bare "load_file_into_BIO" or no message at all). No-op without <Security>.
void check_security_files(const std::string& xml);

/// Writes make_config_xml(o) to path; throws std::runtime_error if the file cannot be
/// written.
void write_config_file(const std::string& path, const ConfigOptions& o);

}  // namespace cefc::dds
