#include "idl/adapter.hpp"

#include <algorithm>

#include "idl/wire.hpp"

namespace cefc::dds {

std::string robot_partition(int robot_id) { return "robot/" + std::to_string(robot_id); }

TypeDescriptor TopicTraits<RobotStateData>::descriptor() {
  return TypeDescriptor(&cefc_msgs_RobotState_desc);
}
TypeDescriptor TopicTraits<PoseData>::descriptor() {
  return TypeDescriptor(&cefc_msgs_PoseMeasurement_desc);
}
TypeDescriptor TopicTraits<CommandData>::descriptor() {
  return TypeDescriptor(&cefc_msgs_VelocityCommand_desc);
}
TypeDescriptor TopicTraits<TickData>::descriptor() {
  return TypeDescriptor(&cefc_msgs_LockstepTick_desc);
}

// ---- plain -> wire ----

RobotStateMsg to_msg(const RobotStateData& s) noexcept {
  RobotStateMsg m{};
  m.robot_id = s.robot_id;
  m.tick = s.tick;
  m.stamp_ns = s.stamp_ns;
  m.x = s.pose.x;
  m.y = s.pose.y;
  m.theta = s.pose.theta;
  m.vx = s.v.x();
  m.vy = s.v.y();
  m.ex = s.e.x();
  m.ey = s.e.y();
  m.coupled_ex = s.E.x();
  m.coupled_ey = s.E.y();
  m.relay_cx = s.relay.c.x();
  m.relay_cy = s.relay.c.y();
  m.relay_fx = s.relay.F.x();
  m.relay_fy = s.relay.F.y();
  m.relay_bx = s.relay.B.x();
  m.relay_by = s.relay.B.y();
  m.q = s.q;
  return m;
}

PoseMsg to_msg(const PoseData& s) noexcept {
  PoseMsg m{};
  m.robot_id = s.robot_id;
  m.tick = s.tick;
  m.stamp_ns = s.stamp_ns;
  m.x = s.pose.x;
  m.y = s.pose.y;
  m.theta = s.pose.theta;
  m.vx = s.v.x();
  m.vy = s.v.y();
  return m;
}

CommandMsg to_msg(const CommandData& s) noexcept {
  CommandMsg m{};
  m.robot_id = s.robot_id;
  m.tick = s.tick;
  m.stamp_ns = s.stamp_ns;
  m.vx = s.v_world.x();
  m.vy = s.v_world.y();
  m.omega = s.omega;
  return m;
}

TickMsg to_msg(const TickData& s) noexcept {
  TickMsg m{};
  m.tick = s.tick;
  m.t = s.t;
  m.stamp_ns = s.stamp_ns;
  m.stop = s.stop;
  return m;
}

// ---- wire -> plain ----

RobotStateData from_msg(const RobotStateMsg& m) noexcept {
  RobotStateData s;
  s.robot_id = m.robot_id;
  s.tick = m.tick;
  s.stamp_ns = m.stamp_ns;
  s.pose = {m.x, m.y, m.theta};
  s.v = {m.vx, m.vy};
  s.e = {m.ex, m.ey};
  s.E = {m.coupled_ex, m.coupled_ey};
  s.relay = core::Relay{{m.relay_cx, m.relay_cy}, {m.relay_fx, m.relay_fy}, {m.relay_bx, m.relay_by}};
  s.q = m.q;
  return s;
}

PoseData from_msg(const PoseMsg& m) noexcept {
  PoseData s;
  s.robot_id = m.robot_id;
  s.tick = m.tick;
  s.stamp_ns = m.stamp_ns;
  s.pose = {m.x, m.y, m.theta};
  s.v = {m.vx, m.vy};
  return s;
}

CommandData from_msg(const CommandMsg& m) noexcept {
  CommandData s;
  s.robot_id = m.robot_id;
  s.tick = m.tick;
  s.stamp_ns = m.stamp_ns;
  s.v_world = {m.vx, m.vy};
  s.omega = m.omega;
  return s;
}

TickData from_msg(const TickMsg& m) noexcept {
  TickData s;
  s.tick = m.tick;
  s.t = m.t;
  s.stamp_ns = m.stamp_ns;
  s.stop = m.stop;
  return s;
}

// ---- typed endpoints ----

template <class P>
ReturnCode TypedWriter<P>::write(const P& sample) const noexcept {
  const auto m = to_msg(sample);
  return this->write_raw(&m);
}

template <class P>
ReturnCode TypedReader<P>::take(std::span<P> out, std::span<SampleInfo> infos,
                                StateMask mask) const noexcept {
  const auto loan = loan_raw<typename WireOf<P>::type>(std::min(out.size(), infos.size()), mask,
                                                       true);
  for (std::size_t j = 0; j < loan.size(); ++j) {
    out[j] = from_msg(loan[j]);
    infos[j] = loan.info(j);
  }
  return loan.status();
}

template <class P>
ReturnCode TypedReader<P>::read(std::span<P> out, std::span<SampleInfo> infos,
                                StateMask mask) const noexcept {
  const auto loan = loan_raw<typename WireOf<P>::type>(std::min(out.size(), infos.size()), mask,
                                                       false);
  for (std::size_t j = 0; j < loan.size(); ++j) {
    out[j] = from_msg(loan[j]);
    infos[j] = loan.info(j);
  }
  return loan.status();
}

template class TypedWriter<RobotStateData>;
template class TypedWriter<PoseData>;
template class TypedWriter<CommandData>;
template class TypedWriter<TickData>;
template class TypedReader<RobotStateData>;
template class TypedReader<PoseData>;
template class TypedReader<CommandData>;
template class TypedReader<TickData>;

}  // namespace cefc::dds
