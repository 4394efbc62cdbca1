#include "security/policy.hpp"

#include <sstream>
#include <stdexcept>

#include "dds/config.hpp"

namespace cefc::security {
namespace {

constexpr int kMaxRobot = 9999;

std::string robot_partition(int i) { return "robot/" + std::to_string(i); }

std::vector<std::string> resolve(Scope s, const Enclave& e) {
  switch (s) {
    case Scope::kOwn: return {robot_partition(e.robot)};
    case Scope::kNeighbours: return {robot_partition(e.robot - 1), robot_partition(e.robot + 1)};
    case Scope::kRobot0: return {robot_partition(0)};
    case Scope::kAllRobots: return {"robot/*"};
    case Scope::kDefault: return {""};
  }
  return {};
}

const char* kXsi = "xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\"";

}  // namespace

const std::vector<TopicGrant>& topic_grants() {
  using enum Role;
  using enum Access;
  using enum Scope;
  static const std::vector<TopicGrant> kTable = {
      {"cefc_RobotState", kRobot, kPublish, kOwn},
      {"cefc_RobotState", kRobot, kSubscribe, kNeighbours},
      {"cefc_RobotState", kPlant, kPublish, kRobot0},
      {"cefc_PoseMeasurement", kRobot, kSubscribe, kOwn},
      {"cefc_PoseMeasurement", kPlant, kPublish, kAllRobots},
      {"cefc_VelocityCommand", kRobot, kPublish, kOwn},
      {"cefc_VelocityCommand", kPlant, kSubscribe, kAllRobots},
      {"cefc_Tick", kRobot, kSubscribe, kDefault},
      {"cefc_Tick", kPlant, kPublish, kDefault},
      // Readiness (idl/ready.hpp): announced in the default partition, keyed by role and id.
      {"cefc_Ready", kRobot, kPublish, kDefault},
      // Robots read it to tell a restarted neighbour from a flood (agent_dds/dds_transport.hpp).
      {"cefc_Ready", kRobot, kSubscribe, kDefault},
      {"cefc_Ready", kPlant, kPublish, kDefault},
      {"cefc_Ready", kPlant, kSubscribe, kDefault},
      {"cefc_Ready", kSupervisor, kSubscribe, kDefault},
  };
  return kTable;
}

Enclave robot_enclave(int i) {
  if (i < 1 || i > kMaxRobot) {
    throw std::invalid_argument("robot id = " + std::to_string(i) + " (must be in [1, " +
                                std::to_string(kMaxRobot) + "]; robot 0 is the plant's)");
  }
  return Enclave{"robot_" + std::to_string(i), Role::kRobot, i};
}
Enclave plant_enclave() { return Enclave{"plant", Role::kPlant, 0}; }
Enclave supervisor_enclave() { return Enclave{"supervisor", Role::kSupervisor, 0}; }

Enclave enclave_by_name(const std::string& name) {
  if (name == "plant") return plant_enclave();
  if (name == "supervisor") return supervisor_enclave();
  if (name.rfind("robot_", 0) == 0 && name.size() > 6 && name.size() <= 10 &&
      name.find_first_not_of("0123456789", 6) == std::string::npos) {
    return robot_enclave(std::stoi(name.substr(6)));
  }
  throw std::invalid_argument("enclave = \"" + name + "\" (allowed: plant, supervisor, robot_<i>)");
}

std::vector<Criterion> criteria_for(const Enclave& e) {
  std::vector<Criterion> out;
  for (const TopicGrant& g : topic_grants()) {
    if (g.role == e.role) out.push_back({g.access, g.topic, resolve(g.scope, e)});
  }
  return out;
}

DataProtection parse_data_protection(const std::string& s) {
  if (s == "encrypt") return DataProtection::kEncrypt;
  if (s == "sign") return DataProtection::kSign;
  throw std::invalid_argument("--data = \"" + s + "\" (allowed: encrypt, sign)");
}

const char* to_string(DataProtection p) { return p == DataProtection::kEncrypt ? "encrypt" : "sign"; }

std::string governance_xml(DataProtection data) {
  std::ostringstream x;
  x << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
    << "<dds " << kXsi
    << " xsi:noNamespaceSchemaLocation=\"http://www.omg.org/spec/DDS-SECURITY/20170901/"
       "omg_shared_ca_governance.xsd\">\n"
    << "  <domain_access_rules>\n"
    << "    <domain_rule>\n"
    << "      <domains><id_range><min>0</min><max>" << dds::kMaxDomainId << "</max></id_range></domains>\n"
    << "      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>\n"
    << "      <enable_join_access_control>true</enable_join_access_control>\n"
    << "      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>\n"
    << "      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>\n"
    << "      <rtps_protection_kind>NONE</rtps_protection_kind>\n"
    << "      <topic_access_rules>\n"
    << "        <topic_rule>\n"
    << "          <topic_expression>*</topic_expression>\n"
    << "          <enable_discovery_protection>true</enable_discovery_protection>\n"
    << "          <enable_liveliness_protection>true</enable_liveliness_protection>\n"
    << "          <enable_read_access_control>true</enable_read_access_control>\n"
    << "          <enable_write_access_control>true</enable_write_access_control>\n"
    << "          <metadata_protection_kind>SIGN</metadata_protection_kind>\n"
    << "          <data_protection_kind>" << (data == DataProtection::kEncrypt ? "ENCRYPT" : "SIGN")
    << "</data_protection_kind>\n"
    << "        </topic_rule>\n"
    << "      </topic_access_rules>\n"
    << "    </domain_rule>\n"
    << "  </domain_access_rules>\n"
    << "</dds>\n";
  return x.str();
}

std::string permissions_xml(const Enclave& e, const Validity& validity) {
  std::ostringstream x;
  x << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
    << "<dds " << kXsi
    << " xsi:noNamespaceSchemaLocation=\"http://www.omg.org/spec/DDS-SECURITY/20170901/"
       "omg_shared_ca_permissions.xsd\">\n"
    << "  <permissions>\n"
    << "    <grant name=\"" << e.name << "\">\n"
    << "      <subject_name>" << e.subject().rfc2253() << "</subject_name>\n"
    << "      <validity><not_before>" << xml_datetime(validity.not_before) << "</not_before><not_after>"
    << xml_datetime(validity.not_after) << "</not_after></validity>\n"
    << "      <allow_rule>\n"
    << "        <domains><id_range><min>0</min><max>" << dds::kMaxDomainId << "</max></id_range></domains>\n";
  for (const Criterion& c : criteria_for(e)) {
    const char* tag = c.access == Access::kPublish ? "publish" : "subscribe";
    x << "        <" << tag << "><topics><topic>" << c.topic << "</topic></topics><partitions>";
    for (const auto& p : c.partitions) x << "<partition>" << p << "</partition>";
    x << "</partitions></" << tag << ">\n";
  }
  x << "      </allow_rule>\n"
    << "      <default>DENY</default>\n"
    << "    </grant>\n"
    << "  </permissions>\n"
    << "</dds>\n";
  return x.str();
}

}  // namespace cefc::security
