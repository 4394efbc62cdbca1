// cefc-dds-config: prints the Cyclone DDS config cefc uses (dds/config.hpp).
//   cefc-dds-config --domain D --participants N [--interface A] [--peer A[:port]]...
//                   [--max-index M] [--multicast] [--max-message-size B] [--tag T]
//                   [--verbosity V] [--trace-file F] [--keystore DIR --enclave NAME]
//                   [--output FILE]
// --keystore/--enclave add DDS Security with that enclave's files (security/keystore.hpp).
#include <cstdio>
#include <exception>
#include <iostream>
#include <stdexcept>
#include <string>

#include "dds/config.hpp"
#include "security/keystore.hpp"

namespace {

constexpr const char* kUsage =
    "usage: cefc-dds-config --domain D --participants N [--interface A] [--peer A[:port]]...\n"
    "                       [--max-index M] [--multicast] [--max-message-size B] [--tag T]\n"
    "                       [--verbosity V] [--trace-file F] [--keystore DIR --enclave NAME]\n"
    "                       [--output FILE]\n"
    "Prints a loopback/unicast Cyclone DDS config (defaults: interface 127.0.0.1, peer\n"
    "127.0.0.1, no multicast, MaxAutoParticipantIndex = N + 4). With --keystore and\n"
    "--enclave (plant, supervisor, robot_<i>; made by cefc keys) it has DDS Security.\n";

int to_int(const std::string& flag, const std::string& v) {
  std::size_t used = 0;
  int x = 0;
  try {
    x = std::stoi(v, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != v.size() || v.empty()) {
    throw std::invalid_argument(flag + " \"" + v + "\": expected an integer");
  }
  return x;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    cefc::dds::ConfigOptions o;
    std::string output, keystore, enclave;
    bool have_domain = false, peers_given = false;
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      if (a == "-h" || a == "--help") {
        std::cout << kUsage;
        return 0;
      }
      if (a == "--multicast") {
        o.allow_multicast = true;
        continue;
      }
      if (i + 1 >= argc) throw std::invalid_argument(a + ": missing value (or unknown flag)");
      const std::string v = argv[++i];
      if (a == "--domain") {
        o.domain_id = to_int(a, v);
        have_domain = true;
      } else if (a == "--participants") {
        o.participants = to_int(a, v);
      } else if (a == "--max-index") {
        o.max_auto_participant_index = to_int(a, v);
      } else if (a == "--interface") {
        o.interface_address = v;
      } else if (a == "--peer") {
        if (!peers_given) o.peers.clear();
        peers_given = true;
        o.peers.push_back(v);
      } else if (a == "--max-message-size") {
        o.max_message_size = to_int(a, v);
      } else if (a == "--tag") {
        o.discovery_tag = v;
      } else if (a == "--verbosity") {
        o.verbosity = v;
      } else if (a == "--trace-file") {
        o.trace_file = v;
      } else if (a == "--keystore") {
        keystore = v;
      } else if (a == "--enclave") {
        enclave = v;
      } else if (a == "--output") {
        output = v;
      } else {
        throw std::invalid_argument("unknown flag " + a);
      }
    }
    if (!have_domain) throw std::invalid_argument("--domain is required");
    if (keystore.empty() != enclave.empty()) {
      throw std::invalid_argument("--keystore and --enclave go together");
    }
    if (!keystore.empty()) {
      cefc::security::enclave_by_name(enclave);  // validates the name
      if (!cefc::security::is_keystore(keystore)) {
        throw std::invalid_argument("--keystore \"" + keystore + "\": not a keystore (cefc keys init)");
      }
      o.security = cefc::security::enclave_files(keystore, enclave);
      cefc::dds::check_security_files(cefc::dds::make_config_xml(o));
    }
    if (output.empty()) {
      std::cout << cefc::dds::make_config_xml(o);
    } else {
      cefc::dds::write_config_file(output, o);
    }
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "cefc-dds-config: %s\n%s", e.what(), kUsage);
    return 2;
  }
}
