// cefc-dds-config: prints (or writes) the Cyclone DDS config cefc uses, from the one
// generator (dds/config.hpp), for deploy scripts: every host, container and unit gets its
// config from here.
//   cefc-dds-config --domain D [--participants N] [--interface A] [--peer A[:port]]...
//                   [--max-index M] [--multicast] [--max-message-size B] [--tag T]
//                   [--verbosity V] [--trace-file F] [--keystore DIR --enclave NAME]
//                   [--output FILE]
// --keystore/--enclave add DDS Security with that enclave's files (security/keystore.hpp):
// DIR needs only enclaves/NAME/ (a host's copy of its enclave), not the CA keys.
// Exit codes (also in --help): 0 written, 2 bad input (one line `cefc-dds-config: ...`),
// 1 a keystore file unreadable or --output not writable.
#include <filesystem>
#include <iostream>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli/program.hpp"
#include "dds/config.hpp"
#include "runtime/options.hpp"
#include "security/keystore.hpp"

namespace {

struct Args {
  cefc::dds::ConfigOptions o;
  std::vector<std::string> peers;
  std::string output, keystore, enclave;
};

void add_options(CLI::App& app, Args& a) {
  app.add_option("--domain", a.o.domain_id, "DDS domain id")->required()->check(CLI::Range(0, cefc::dds::kMaxDomainId));
  app.add_option("--participants", a.o.participants, "participants expected on this host")->check(CLI::Range(1, 119));
  app.add_option("--interface", a.o.interface_address, "IPv4 address of the one interface DDS uses");
  app.add_option("--peer", a.peers, "a unicast discovery peer, IPv4 or IPv4:port (repeatable)")->default_str("127.0.0.1");
  app.add_option("--max-index", a.o.max_auto_participant_index,
                 "MaxAutoParticipantIndex (0: participants + 4, at most 119)");
  app.add_flag("--multicast", a.o.allow_multicast, "allow multicast (default: off, discovery by the peers only)");
  app.add_option("--max-message-size", a.o.max_message_size, "General/MaxMessageSize [B] (0: Cyclone's default)");
  app.add_option("--tag", a.o.discovery_tag, "Discovery/Tag, [A-Za-z0-9_.-] (default: none)");
  app.add_option("--verbosity", a.o.verbosity,
                 "Tracing/Verbosity: none, severe, warning, info, config, fine, finer, finest (default: errors only)");
  app.add_option("--trace-file", a.o.trace_file, "Tracing/OutputFile, used with --verbosity");
  app.add_option("--keystore", a.keystore, "keystore directory made by cefc keys, with --enclave (default: no DDS Security)");
  app.add_option("--enclave", a.enclave, "enclave of the keystore: plant, supervisor or robot_<i> (default: none)");
  app.add_option("--output", a.output, "write the config to this file (default: standard output)");
}

int write_config(Args& a) {
  if (!a.peers.empty()) a.o.peers = a.peers;
  if (a.keystore.empty() != a.enclave.empty()) {
    throw std::invalid_argument("--keystore and --enclave go together");
  }
  if (!a.keystore.empty()) {
    cefc::security::enclave_by_name(a.enclave);  // validates the name
    // The enclave's directory is all a host needs (no CA key): a whole keystore on the
    // operator, or a host's copy of its own enclaves (deploy/ansible, containers).
    const std::filesystem::path dir = cefc::security::enclave_dir(a.keystore, a.enclave);
    if (!std::filesystem::is_directory(dir)) {
      throw std::invalid_argument("--keystore \"" + a.keystore + "\": no enclave " + a.enclave + " (" + dir.string() +
                                  "; make it with cefc keys)");
    }
    a.o.security = cefc::security::enclave_files(a.keystore, a.enclave);
    cefc::dds::check_security_files(cefc::dds::make_config_xml(a.o));
  }
  if (a.output.empty()) {
    std::cout << cefc::dds::make_config_xml(a.o);
  } else {
    cefc::dds::write_config_file(a.output, a.o);
  }
  return cefc::runtime::kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "cefc-dds-config: prints the Cyclone DDS config cefc uses (loopback interface and peer, no multicast, "
      "unicast discovery; DDS Security with --keystore and --enclave)"};
  cefc::cli::setup(app, "cefc-dds-config");
  Args a;
  add_options(app, a);
  cefc::cli::finish(app, {{0, "the config was printed or written"},
                          {1, "a keystore file is unreadable or the --output file could not be written"},
                          {2, "bad input (an option, the keystore or its enclave)"}});
  if (const auto rc = cefc::cli::parse(app, argc, argv)) return *rc;
  return cefc::runtime::run_guarded("cefc-dds-config", [&] { return write_config(a); });
}
