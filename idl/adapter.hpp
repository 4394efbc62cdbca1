// Core types <-> DDS, without the generated types: the plain structs agents and the
// plant publish and read, and typed endpoints over them. The conversion to the wire
// structs (idl/wire.hpp) is compiled into cefc_dds; nothing outside idl/ includes a
// generated header.
//
//   Participant p(domain, make_config_xml({.domain_id = domain, .participants = n}));
//   StateTopic topic(p);
//   Publisher pub(p, {robot_partition(i)});
//   StateWriter w(pub, topic, Qos::lockstep());
//   Subscriber sub(p, {robot_partition(i - 1), robot_partition(i + 1)});
//   StateReader r(sub, topic, Qos::lockstep());
//   ReadCondition data(r);  WaitSet ws(p);  ws.attach(data, 1);
//   w.write(state);  ws.wait(timeout);  r.take(buffer, infos);
//
// Every field keeps its value bit for bit across the wire (doubles are copied, never
// recomputed).
#pragma once

#include <cstdint>
#include <string>

#include "core/laws.hpp"
#include "core/types.hpp"
#include "dds/dds.hpp"

namespace cefc::dds {

/// Robot i's state after step k (RobotState). World frame.
struct RobotStateData {
  std::int32_t robot_id = 0;               ///< i: 0 = the reference, 1 = the leader
  std::int64_t tick = 0;                   ///< step k
  std::int64_t stamp_ns = 0;               ///< CLOCK_MONOTONIC at publication [ns]
  core::Pose2 pose;                        ///< p_i(k), theta [m, rad]
  core::Vec2 v = core::Vec2::Zero();       ///< applied velocity v_i(k-1) [m/s]
  core::Vec2 e = core::Vec2::Zero();       ///< position error e_i, eq. (7) [m]
  core::Vec2 E = core::Vec2::Zero();       ///< coupled error E_i, eq. (9)/(11) [m]
  core::Relay relay{};                     ///< the meet law's relay of step k-1 (c, F, B)
  double q = 0.0;                          ///< coupling ratio used [-]

  /// Copies the law's diagnostics e, E, q and its relay (law.v, the unsaturated command,
  /// is not sent).
  void set_law(const core::LawOutput& law) {
    e = law.e;
    E = law.E;
    relay = law.relay;
    q = law.q;
  }
};

/// The plant's measurement of robot i at step k (PoseMeasurement). World frame.
struct PoseData {
  std::int32_t robot_id = 0;
  std::int64_t tick = 0;
  std::int64_t stamp_ns = 0;               ///< [ns] CLOCK_MONOTONIC
  core::Pose2 pose;                        ///< [m, rad]
  core::Vec2 v = core::Vec2::Zero();       ///< measured velocity [m/s]
};

/// Agent i's command for step k (VelocityCommand).
struct CommandData {
  std::int32_t robot_id = 0;
  std::int64_t tick = 0;
  std::int64_t stamp_ns = 0;               ///< [ns] CLOCK_MONOTONIC
  core::Vec2 v_world = core::Vec2::Zero(); ///< saturated world velocity command [m/s]
  double omega = 0.0;                      ///< yaw rate, CCW [rad/s]
};

/// The plant's lockstep clock (LockstepTick).
struct TickData {
  std::int64_t tick = 0;                   ///< step k
  double t = 0.0;                          ///< t_k = core::step_time(k, dt) [s]
  std::int64_t stamp_ns = 0;               ///< [ns] CLOCK_MONOTONIC
  bool stop = false;                       ///< the run is over
};

/// The partition robot i's writers publish in: "robot/<i>".
std::string robot_partition(int robot_id);

// Topic names and descriptors of the plain structs (the same topics as the wire types).
template <>
struct TopicTraits<RobotStateData> {
  static constexpr const char* kTopicName = "cefc_RobotState";
  static TypeDescriptor descriptor();
};
template <>
struct TopicTraits<PoseData> {
  static constexpr const char* kTopicName = "cefc_PoseMeasurement";
  static TypeDescriptor descriptor();
};
template <>
struct TopicTraits<CommandData> {
  static constexpr const char* kTopicName = "cefc_VelocityCommand";
  static TypeDescriptor descriptor();
};
template <>
struct TopicTraits<TickData> {
  static constexpr const char* kTopicName = "cefc_Tick";
  static TypeDescriptor descriptor();
};

/// Writer of a plain struct: converts to the wire type on the stack and writes.
template <class P>
class TypedWriter : public WriterBase {
 public:
  TypedWriter(const Publisher& publisher, const Topic<P>& topic, const Qos& qos = {},
              Batching batching = Batching::kOff)
      : WriterBase(publisher, topic, qos, batching) {}
  TypedWriter(const Participant& participant, const Topic<P>& topic, const Qos& qos = {},
              Batching batching = Batching::kOff)
      : WriterBase(participant, topic, qos, batching) {}
  /// kRetOk or the error; never throws.
  ReturnCode write(const P& sample) const noexcept;
};

/// Reader of a plain struct: takes wire samples on loan and converts them.
template <class P>
class TypedReader : public ReaderBase {
 public:
  TypedReader(const Subscriber& subscriber, const Topic<P>& topic, const Qos& qos = {})
      : ReaderBase(subscriber, topic, qos) {}
  TypedReader(const Participant& participant, const Topic<P>& topic, const Qos& qos = {})
      : ReaderBase(participant, topic, qos) {}
  /// Takes up to min(out.size(), infos.size(), kMaxBatch) samples; returns the count or
  /// a negative ReturnCode. Samples with !infos[j].valid_data (dispose, unregister)
  /// carry only robot_id. Never throws.
  ReturnCode take(std::span<P> out, std::span<SampleInfo> infos,
                  StateMask mask = kAnyState) const noexcept;
  /// Like take, but leaves the samples in the reader (marked read).
  ReturnCode read(std::span<P> out, std::span<SampleInfo> infos,
                  StateMask mask = kAnyState) const noexcept;
  /// Takes one sample: 1 (out, info set), 0 (nothing there) or a negative ReturnCode.
  ReturnCode take_one(P& out, SampleInfo& info) const noexcept {
    return take(std::span<P>(&out, 1), std::span<SampleInfo>(&info, 1));
  }
};

extern template class TypedWriter<RobotStateData>;
extern template class TypedWriter<PoseData>;
extern template class TypedWriter<CommandData>;
extern template class TypedWriter<TickData>;
extern template class TypedReader<RobotStateData>;
extern template class TypedReader<PoseData>;
extern template class TypedReader<CommandData>;
extern template class TypedReader<TickData>;

using StateTopic = Topic<RobotStateData>;
using PoseTopic = Topic<PoseData>;
using CommandTopic = Topic<CommandData>;
using TickTopic = Topic<TickData>;

/// The run's four topics on one participant (what cefc-agent and cefc-plant both make).
struct Topics {
  explicit Topics(const Participant& p) : state(p), pose(p), cmd(p), tick(p) {}
  StateTopic state;
  PoseTopic pose;
  CommandTopic cmd;
  TickTopic tick;
};
using StateWriter = TypedWriter<RobotStateData>;
using StateReader = TypedReader<RobotStateData>;
using PoseWriter = TypedWriter<PoseData>;
using PoseReader = TypedReader<PoseData>;
using CommandWriter = TypedWriter<CommandData>;
using CommandReader = TypedReader<CommandData>;
using TickWriter = TypedWriter<TickData>;
using TickReader = TypedReader<TickData>;

}  // namespace cefc::dds
