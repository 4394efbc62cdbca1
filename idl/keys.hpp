// The key ids of the run's keyed topics, read from a sample of their wire type, for a
// reader's admission gate (dds/admission.hpp): the robot_id of RobotState,
// PoseMeasurement and VelocityCommand; Ready's (role, id) as ready_key(role, id).
#pragma once

#include "dds/admission.hpp"

namespace cefc::idl {

dds::KeyOf state_key() noexcept;
dds::KeyOf pose_key() noexcept;
dds::KeyOf command_key() noexcept;
/// Ready's key: ready_key(role, id) for role 0 or 1 and id in [0, 2^20), else -1.
dds::KeyOf ready_key_of() noexcept;
constexpr int ready_key(int role, int id) noexcept {
  return (role == 0 || role == 1) && id >= 0 && id < (1 << 20) ? (role << 20) | id : -1;
}

}  // namespace cefc::idl
