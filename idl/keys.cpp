#include "idl/keys.hpp"

#include "cefc.h"  // generated

namespace cefc::idl {
namespace {

template <class Wire>
int robot_id_of(const void* sample) noexcept {
  return static_cast<const Wire*>(sample)->robot_id;
}

int ready_of(const void* sample) noexcept {
  const auto* m = static_cast<const cefc_msgs_Ready*>(sample);
  return ready_key(m->role, m->id);
}

}  // namespace

dds::KeyOf state_key() noexcept { return &robot_id_of<cefc_msgs_RobotState>; }
dds::KeyOf pose_key() noexcept { return &robot_id_of<cefc_msgs_PoseMeasurement>; }
dds::KeyOf command_key() noexcept { return &robot_id_of<cefc_msgs_VelocityCommand>; }
dds::KeyOf ready_key_of() noexcept { return &ready_of; }

}  // namespace cefc::idl
