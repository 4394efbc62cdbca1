#include "idl/adapter.hpp"

#include <charconv>
#include <system_error>

#include <algorithm>

#include "idl/wire.hpp"

namespace cefc {

dds::TypeDescriptor dds::TopicTraits<agent::StateSample>::descriptor() {
  return TypeDescriptor(&cefc_msgs_RobotState_desc);
}
dds::TypeDescriptor dds::TopicTraits<agent::PoseSample>::descriptor() {
  return TypeDescriptor(&cefc_msgs_PoseMeasurement_desc);
}
dds::TypeDescriptor dds::TopicTraits<agent::CommandSample>::descriptor() {
  return TypeDescriptor(&cefc_msgs_VelocityCommand_desc);
}
dds::TypeDescriptor dds::TopicTraits<agent::TickSample>::descriptor() {
  return TypeDescriptor(&cefc_msgs_LockstepTick_desc);
}

}  // namespace cefc

namespace cefc::idl {

using agent::CommandSample;
using agent::PoseSample;
using agent::StateSample;
using agent::TickSample;

std::string robot_partition(int robot_id) { return "robot/" + std::to_string(robot_id); }

int robot_of_partition(const std::string& p) {
  if (p.rfind("robot/", 0) != 0) return -1;
  int j = -1;
  const char* end = p.data() + p.size();
  const auto r = std::from_chars(p.data() + 6, end, j);
  return r.ec == std::errc() && r.ptr == end && j >= 0 ? j : -1;
}

const WriterInfo* WriterDirectory::find(dds::InstanceHandle writer) {
  for (const WriterInfo& w : known_) {
    if (w.writer == writer) return &w;
  }
  const auto pub = reader_->matched_publication(writer);
  if (!pub) return nullptr;  // not matched (any more): not kept
  WriterInfo w;
  w.writer = writer;
  w.participant = pub->participant_guid;
  for (const auto& p : pub->partitions) {
    if (const int j = robot_of_partition(p); j >= 0) w.robots.push_back(j);
  }
  if (known_.size() >= kMaxWriters) known_.clear();
  known_.push_back(std::move(w));
  return &known_.back();
}

// ---- sample -> wire ----

RobotStateMsg to_msg(const StateSample& s) noexcept {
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

PoseMsg to_msg(const PoseSample& s) noexcept {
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

CommandMsg to_msg(const CommandSample& s) noexcept {
  CommandMsg m{};
  m.robot_id = s.robot_id;
  m.tick = s.tick;
  m.stamp_ns = s.stamp_ns;
  m.vx = s.v_world.x();
  m.vy = s.v_world.y();
  m.omega = s.omega;
  return m;
}

TickMsg to_msg(const TickSample& s) noexcept {
  TickMsg m{};
  m.tick = s.tick;
  m.t = s.t;
  m.stamp_ns = s.stamp_ns;
  m.stop = s.stop;
  return m;
}

// ---- wire -> sample (StateSample's receiver fields stay at their defaults) ----

StateSample from_msg(const RobotStateMsg& m) noexcept {
  StateSample s;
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

PoseSample from_msg(const PoseMsg& m) noexcept {
  PoseSample s;
  s.robot_id = m.robot_id;
  s.tick = m.tick;
  s.stamp_ns = m.stamp_ns;
  s.pose = {m.x, m.y, m.theta};
  s.v = {m.vx, m.vy};
  return s;
}

CommandSample from_msg(const CommandMsg& m) noexcept {
  CommandSample s;
  s.robot_id = m.robot_id;
  s.tick = m.tick;
  s.stamp_ns = m.stamp_ns;
  s.v_world = {m.vx, m.vy};
  s.omega = m.omega;
  return s;
}

TickSample from_msg(const TickMsg& m) noexcept {
  TickSample s;
  s.tick = m.tick;
  s.t = m.t;
  s.stamp_ns = m.stamp_ns;
  s.stop = m.stop;
  return s;
}

// ---- typed endpoints ----

template <class S>
dds::ReturnCode SampleWriter<S>::write(const S& sample) const noexcept {
  const auto m = to_msg(sample);
  return this->write_raw(&m);
}

template <class S>
dds::ReturnCode SampleReader<S>::take_each_erased(Erased visit, void* ctx,
                                                  dds::StateMask mask) const {
  auto convert = [&](const typename WireOf<S>::type& m, const dds::SampleInfo& info) {
    visit(ctx, from_msg(m), info);
  };
  return this->template take_each_of<typename WireOf<S>::type>(convert, mask, dds::kTakeBatch);
}

namespace {

// One take or read call into the caller's buffers, converting each sample.
template <class S, class R>
dds::ReturnCode copy_out(const R& loan, std::span<S> out, std::span<dds::SampleInfo> infos) {
  for (std::size_t j = 0; j < loan.size(); ++j) {
    out[j] = from_msg(loan[j]);
    infos[j] = loan.info(j);
  }
  return loan.status();
}

}  // namespace

template <class S>
dds::ReturnCode SampleReader<S>::take(std::span<S> out, std::span<dds::SampleInfo> infos,
                                      dds::StateMask mask) const noexcept {
  using W = typename WireOf<S>::type;
  return copy_out(this->template loan_raw<W>(std::min(out.size(), infos.size()), mask, true), out, infos);
}

template <class S>
dds::ReturnCode SampleReader<S>::read(std::span<S> out, std::span<dds::SampleInfo> infos,
                                      dds::StateMask mask) const noexcept {
  using W = typename WireOf<S>::type;
  return copy_out(this->template loan_raw<W>(std::min(out.size(), infos.size()), mask, false), out, infos);
}

template class SampleWriter<StateSample>;
template class SampleWriter<PoseSample>;
template class SampleWriter<CommandSample>;
template class SampleWriter<TickSample>;
template class SampleReader<StateSample>;
template class SampleReader<PoseSample>;
template class SampleReader<CommandSample>;
template class SampleReader<TickSample>;

}  // namespace cefc::idl
