#include "dds/config.hpp"
#include "dds/config_check.hpp"

#include <arpa/inet.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <utility>

namespace cefc::dds {
namespace {

[[noreturn]] void invalid(const std::string& field, const std::string& value,
                          const std::string& allowed) {
  throw std::invalid_argument("cefc::dds::ConfigOptions." + field + " = \"" + value +
                              "\": must be " + allowed);
}

bool is_ipv4(const std::string& s) {
  in_addr a{};
  return inet_pton(AF_INET, s.c_str(), &a) == 1;
}

// IPv4 or IPv4:port with port in [1, 65535].
bool is_peer(const std::string& s) {
  const auto colon = s.find(':');
  if (colon == std::string::npos) return is_ipv4(s);
  const std::string port = s.substr(colon + 1);
  if (port.empty() || port.size() > 5 ||
      !std::all_of(port.begin(), port.end(), [](char c) { return c >= '0' && c <= '9'; })) {
    return false;
  }
  const int p = std::stoi(port);
  return is_ipv4(s.substr(0, colon)) && p >= 1 && p <= 65535;
}

bool is_tag(const std::string& s) {
  return !s.empty() && s.size() <= 64 && std::all_of(s.begin(), s.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
           c == '_' || c == '.' || c == '-';
  });
}

// A path or "stderr"/"stdout": anything printable that needs no XML escaping.
bool is_plain_text(const std::string& s) {
  return !s.empty() && std::none_of(s.begin(), s.end(), [](char c) {
    return c == '<' || c == '>' || c == '&' || c == '"' || c == '\'' ||
           static_cast<unsigned char>(c) < 0x20;
  });
}

void validate(const ConfigOptions& o) {
  if (o.domain_id < 0 || o.domain_id > kMaxDomainId) {
    invalid("domain_id", std::to_string(o.domain_id), "in [0, " + std::to_string(kMaxDomainId) + "]");
  }
  if (!is_ipv4(o.interface_address)) {
    invalid("interface_address", o.interface_address, "an IPv4 address such as 127.0.0.1");
  }
  if (!o.allow_multicast && o.peers.empty()) {
    invalid("peers", "", "non-empty when allow_multicast is false (no way to discover)");
  }
  for (const auto& p : o.peers) {
    if (!is_peer(p)) invalid("peers", p, "IPv4 or IPv4:port");
  }
  if (o.participants < 1 || o.participants > kMaxParticipantIndex) {
    invalid("participants", std::to_string(o.participants),
            "in [1, " + std::to_string(kMaxParticipantIndex) + "]");
  }
  if (o.max_auto_participant_index != 0 &&
      (o.max_auto_participant_index < o.participants ||
       o.max_auto_participant_index > kMaxParticipantIndex)) {
    invalid("max_auto_participant_index", std::to_string(o.max_auto_participant_index),
            "0 (derived) or in [participants = " + std::to_string(o.participants) + ", " +
                std::to_string(kMaxParticipantIndex) + "]");
  }
  static const std::array<const char*, 8> kVerbosities = {
      "none", "severe", "warning", "info", "config", "fine", "finer", "finest"};
  if (!o.verbosity.empty() &&
      std::find(kVerbosities.begin(), kVerbosities.end(), o.verbosity) == kVerbosities.end()) {
    invalid("verbosity", o.verbosity,
            "empty or one of none, severe, warning, info, config, fine, finer, finest");
  }
  if (!o.verbosity.empty() && !is_plain_text(o.trace_file)) {
    invalid("trace_file", o.trace_file, "a path without < > & \" ' or control characters");
  }
  if (o.receive_buffer_size != 0 && (o.receive_buffer_size < 262144 || o.receive_buffer_size > 16777216)) {
    invalid("receive_buffer_size", std::to_string(o.receive_buffer_size), "0 (Cyclone's 1 MiB) or in [262144, 16777216]");
  }
  if (o.max_message_size != 0 && (o.max_message_size < 1024 || o.max_message_size > 65000)) {
    invalid("max_message_size", std::to_string(o.max_message_size), "0 (default) or in [1024, 65000]");
  }
  if (!o.discovery_tag.empty() && !is_tag(o.discovery_tag)) {
    invalid("discovery_tag", o.discovery_tag, "1-64 characters of [A-Za-z0-9_.-]");
  }
  if (!o.security.empty()) {
    const SecurityFiles& s = o.security;
    for (const auto& [field, path] : {std::pair{"identity_ca", &s.identity_ca},
                                      {"identity_cert", &s.identity_cert},
                                      {"private_key", &s.private_key},
                                      {"permissions_ca", &s.permissions_ca},
                                      {"governance", &s.governance},
                                      {"permissions", &s.permissions}}) {
      if (path->empty() || path->front() != '/' || !is_plain_text(*path)) {
        invalid(std::string("security.") + field, *path,
                "an absolute path without < > & \" ' or control characters (all six files "
                "or none)");
      }
    }
  }
}

// The Security section's elements, in Cyclone's order, with their files.
std::vector<std::pair<const char*, const std::string*>> security_elements(const SecurityFiles& s) {
  return {{"IdentityCA", &s.identity_ca},       {"IdentityCertificate", &s.identity_cert},
          {"PrivateKey", &s.private_key},       {"PermissionsCA", &s.permissions_ca},
          {"Governance", &s.governance},        {"Permissions", &s.permissions}};
}

}  // namespace

int effective_max_participant_index(const ConfigOptions& o) {
  validate(o);
  if (o.max_auto_participant_index != 0) return o.max_auto_participant_index;
  return std::min(o.participants + kSpareParticipantIndexes, kMaxParticipantIndex);
}

std::string make_config_xml(const ConfigOptions& o) {
  const int max_index = effective_max_participant_index(o);  // validates
  std::ostringstream x;
  x << "<CycloneDDS xmlns=\"https://cdds.io/config\">\n"
    << "  <Domain Id=\"" << o.domain_id << "\">\n"
    << "    <General>\n"
    << "      <Interfaces><NetworkInterface address=\"" << o.interface_address
    << "\"/></Interfaces>\n"
    << "      <AllowMulticast>" << (o.allow_multicast ? "true" : "false") << "</AllowMulticast>\n";
  if (o.max_message_size != 0) {
    x << "      <MaxMessageSize>" << o.max_message_size << "B</MaxMessageSize>\n";
  }
  x << "    </General>\n"
    << "    <Discovery>\n"
    << "      <ParticipantIndex>auto</ParticipantIndex>\n"
    << "      <MaxAutoParticipantIndex>" << max_index << "</MaxAutoParticipantIndex>\n";
  if (!o.peers.empty()) {
    x << "      <Peers>\n";
    for (const auto& p : o.peers) x << "        <Peer Address=\"" << p << "\"/>\n";
    x << "      </Peers>\n";
  }
  if (!o.discovery_tag.empty()) x << "      <Tag>" << o.discovery_tag << "</Tag>\n";
  x << "    </Discovery>\n";
  if (o.receive_buffer_size != 0) {
    x << "    <Sizing><ReceiveBufferSize>" << o.receive_buffer_size << "B</ReceiveBufferSize></Sizing>\n";
  }
  if (!o.security.empty()) {
    const auto e = security_elements(o.security);
    auto line = [&x](const std::pair<const char*, const std::string*>& el) {
      x << "        <" << el.first << ">file:" << *el.second << "</" << el.first << ">\n";
    };
    x << "    <Security>\n"
      << "      <Authentication>\n";
    for (size_t i = 0; i < 3; ++i) line(e[i]);
    x << "      </Authentication>\n"
      << "      <AccessControl>\n";
    for (size_t i = 3; i < 6; ++i) line(e[i]);
    x << "      </AccessControl>\n"
      << "    </Security>\n";
  }
  if (!o.verbosity.empty()) {
    x << "    <Tracing>\n"
      << "      <Verbosity>" << o.verbosity << "</Verbosity>\n"
      << "      <OutputFile>" << o.trace_file << "</OutputFile>\n"
      << "    </Tracing>\n";
  }
  x << "  </Domain>\n"
    << "</CycloneDDS>\n";
  return x.str();
}

void check_security_files(const std::string& xml) {
  const auto begin = xml.find("<Security>");
  if (begin == std::string::npos) return;
  const auto end = xml.find("</Security>", begin);
  const std::string sec = xml.substr(begin, end == std::string::npos ? std::string::npos : end - begin);
  static const std::array<const char*, 6> kElements = {
      "IdentityCA", "IdentityCertificate", "PrivateKey", "PermissionsCA", "Governance", "Permissions"};
  for (const char* el : kElements) {
    const std::string open = std::string("<") + el + ">";
    const auto at = sec.find(open);
    if (at == std::string::npos) continue;  // Cyclone reports a missing element itself
    const auto from = at + open.size();
    const auto to = sec.find('<', from);
    std::string uri = sec.substr(from, to == std::string::npos ? std::string::npos : to - from);
    // Trim the whitespace an XML writer may put around the value.
    uri.erase(0, uri.find_first_not_of(" \t\r\n"));
    uri.erase(uri.find_last_not_of(" \t\r\n") + 1);
    if (uri.rfind("file:", 0) != 0) continue;  // data: or pkcs11: URIs are Cyclone's to check
    const std::string path = uri.substr(5);
    struct stat st {};
    if (::stat(path.c_str(), &st) != 0 || !S_ISREG(st.st_mode) || ::access(path.c_str(), R_OK) != 0) {
      throw std::runtime_error("cefc::dds: DDS Security " + std::string(el) + " file " + path +
                               " is missing or unreadable (see docs/security.md: cefc keys)");
    }
  }
}

void write_config_file(const std::string& path, const ConfigOptions& o) {
  const std::string xml = make_config_xml(o);
  std::ofstream f(path, std::ios::trunc);
  f << xml;
  f.flush();
  if (!f) throw std::runtime_error("cefc::dds: cannot write Cyclone config to " + path);
}

void check_config_xml(const std::string& xml, const std::string& what, const std::string& path) {
  // Skip the XML declaration, comments and whitespace before the first element.
  std::size_t i = 0;
  for (;;) {
    i = xml.find_first_not_of(" \t\r\n", i);
    if (i == std::string::npos) break;
    if (xml.compare(i, 5, "<?xml") == 0) {
      i = xml.find("?>", i);
      i = i == std::string::npos ? i : i + 2;
    } else if (xml.compare(i, 4, "<!--") == 0) {
      i = xml.find("-->", i);
      i = i == std::string::npos ? i : i + 3;
    } else {
      break;
    }
    if (i == std::string::npos) break;
  }
  const bool ok = i != std::string::npos && xml.compare(i, 11, "<CycloneDDS") == 0 &&
                  i + 11 < xml.size() && std::string(" \t\r\n>/").find(xml[i + 11]) != std::string::npos;
  if (!ok) {
    throw std::invalid_argument(what + " = " + path +
                                ": not a Cyclone DDS configuration (its first element is not <CycloneDDS>; "
                                "make one with cefc-dds-config)");
  }
}

}  // namespace cefc::dds
