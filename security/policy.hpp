// What each process of a run may do on DDS, as one table, and the two XML documents of
// DDS Security 1.1 built from it (docs/security.md):
//
//   kTopicGrants: (topic, role, publish|subscribe, partition scope) rows. A process gets
//   exactly the rows of its role, each scope resolved for it; everything else is denied
//   (<default>DENY</default>). Adding a topic is adding its rows here.
//
//   robot i     publishes cefc_RobotState and cefc_VelocityCommand in robot/<i>,
//               subscribes cefc_RobotState in robot/<i-1> and robot/<i+1>,
//               cefc_PoseMeasurement in robot/<i>, cefc_Tick in the default partition;
//               publishes cefc_Ready (default partition, as idl/ready.hpp announces it)
//   plant       publishes cefc_RobotState in robot/0 (it plays the reference robot 0),
//               cefc_PoseMeasurement in robot/*, cefc_Tick and cefc_Ready (default);
//               subscribes cefc_VelocityCommand in robot/* and cefc_Ready (its agents)
//   supervisor  (`cefc run`, `cefc wait-ready`) subscribes cefc_Ready only
//
// Governance: one domain rule for domains [0, 230]: unauthenticated participants are not
// allowed, join access control on, discovery and liveliness ENCRYPT, RTPS NONE; one topic
// rule "*" with read and write access control, metadata SIGN and data ENCRYPT (default)
// or SIGN.
#pragma once

#include <string>
#include <vector>

#include "security/pki.hpp"

namespace cefc::security {

enum class Role { kRobot, kPlant, kSupervisor };
enum class Access { kPublish, kSubscribe };
/// Which partitions a row grants, resolved per process.
enum class Scope {
  kOwn,         ///< robot/<i>
  kNeighbours,  ///< robot/<i-1>, robot/<i+1>
  kRobot0,      ///< robot/0
  kAllRobots,   ///< robot/*
  kDefault,     ///< the default (empty) partition
};

struct TopicGrant {
  const char* topic;
  Role role;
  Access access;
  Scope scope;
};

/// The table (policy.cpp).
const std::vector<TopicGrant>& topic_grants();

/// One process's identity: its enclave name (robot_<i>, plant, supervisor) and role.
struct Enclave {
  std::string name;
  Role role = Role::kRobot;
  int robot = 0;  ///< i for kRobot
  Subject subject() const { return Subject{name}; }
};
/// robot_<i>, i in [1, 9999]; throws std::invalid_argument otherwise.
Enclave robot_enclave(int i);
Enclave plant_enclave();
Enclave supervisor_enclave();
/// "robot_<i>", "plant" or "supervisor" -> the enclave; throws std::invalid_argument.
Enclave enclave_by_name(const std::string& name);

/// One allow-rule criterion: publish or subscribe one topic in these partitions.
struct Criterion {
  Access access;
  std::string topic;
  std::vector<std::string> partitions;  ///< "" is the default partition
};
/// The table's rows for e, partitions resolved.
std::vector<Criterion> criteria_for(const Enclave& e);

/// Data protection of the governance topic rule.
enum class DataProtection { kEncrypt, kSign };
/// "encrypt" / "sign" -> the kind; throws std::invalid_argument naming the value.
DataProtection parse_data_protection(const std::string& s);
const char* to_string(DataProtection p);

/// The governance document (unsigned XML).
std::string governance_xml(DataProtection data);

/// e's permissions document (unsigned XML): one grant for e.subject(), the window, one
/// allow_rule with criteria_for(e), default DENY.
std::string permissions_xml(const Enclave& e, const Validity& validity);

}  // namespace cefc::security
