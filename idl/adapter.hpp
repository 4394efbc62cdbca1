// The message set on DDS: typed endpoints over the samples of agent/samples.hpp (the
// one plain C++ form of each message), converted directly to and from the wire types of
// idl/cefc.idl (idl/wire.hpp, compiled into cefc_idl; nothing outside idl/ includes a
// generated header).
//
//   dds::Participant p(domain, dds::make_config_xml({.domain_id = domain, .participants = n}));
//   idl::Topics topics(p);
//   dds::Publisher pub(p, {idl::robot_partition(i)});
//   idl::StateWriter w(pub, topics.state, dds::Qos::lockstep());
//   dds::Subscriber sub(p, {idl::robot_partition(i - 1), idl::robot_partition(i + 1)});
//   idl::StateReader r(sub, topics.state, dds::Qos::lockstep());
//   w.write(state);
//   r.take_each([&](const agent::StateSample& s, const dds::SampleInfo& info) { ... });
//
// Every sent field keeps its value bit for bit across the wire (doubles are copied, never
// recomputed); the receiver fields of StateSample (writer, partition) are left at their
// defaults by the conversion: the transport sets them from the SampleInfo.
#pragma once

#include <string>
#include <type_traits>
#include <vector>

#include "agent/samples.hpp"
#include "dds/dds.hpp"

// Topic names and descriptors of the samples (the same topics as the wire types).
// (Specialisations of dds's template, named from the enclosing namespace.)
namespace cefc {
template <>
struct dds::TopicTraits<agent::StateSample> {
  static constexpr const char* kTopicName = "cefc_RobotState";
  static dds::TypeDescriptor descriptor();
};
template <>
struct dds::TopicTraits<agent::PoseSample> {
  static constexpr const char* kTopicName = "cefc_PoseMeasurement";
  static dds::TypeDescriptor descriptor();
};
template <>
struct dds::TopicTraits<agent::CommandSample> {
  static constexpr const char* kTopicName = "cefc_VelocityCommand";
  static dds::TypeDescriptor descriptor();
};
template <>
struct dds::TopicTraits<agent::TickSample> {
  static constexpr const char* kTopicName = "cefc_Tick";
  static dds::TypeDescriptor descriptor();
};
}  // namespace cefc

namespace cefc::idl {

/// The partition robot i's writers publish in: "robot/<i>".
std::string robot_partition(int robot_id);
/// j of a partition "robot/<j>"; -1 for any other name (a peer's partition names are
/// input: "robot/x" must not throw).
int robot_of_partition(const std::string& partition);

/// What a reader knows of one matched writer: the robots of its robot/<j> partitions and
/// its participant.
struct WriterInfo {
  dds::InstanceHandle writer = 0;
  std::vector<int> robots;
  dds::Guid participant{};
};

/// WriterInfo of a reader's matched writers, looked up (matched publication data) once
/// per writer and kept for at most kMaxWriters (then forgotten: writers come and go).
/// find() returns nullptr for a writer that is not matched (any more); the pointer is
/// valid until the next find(). Not thread-safe.
class WriterDirectory {
 public:
  static constexpr std::size_t kMaxWriters = 64;
  explicit WriterDirectory(const dds::ReaderBase& reader) : reader_(&reader) {}
  const WriterInfo* find(dds::InstanceHandle writer);

 private:
  const dds::ReaderBase* reader_;
  std::vector<WriterInfo> known_;
};

/// Writer of a sample: converts to the wire type on the stack and writes.
template <class S>
class SampleWriter : public dds::WriterBase {
 public:
  SampleWriter(const dds::Publisher& publisher, const dds::Topic<S>& topic,
               const dds::Qos& qos = {}, dds::Batching batching = dds::Batching::kOff)
      : WriterBase(publisher, topic, qos, batching) {}
  SampleWriter(const dds::Participant& participant, const dds::Topic<S>& topic,
               const dds::Qos& qos = {}, dds::Batching batching = dds::Batching::kOff)
      : WriterBase(participant, topic, qos, batching) {}
  /// kRetOk or the error; never throws.
  dds::ReturnCode write(const S& sample) const noexcept;
};

/// Reader of a sample: takes wire samples on loan and converts each one.
template <class S>
class SampleReader : public dds::ReaderBase {
 public:
  SampleReader(const dds::Subscriber& subscriber, const dds::Topic<S>& topic,
               const dds::Qos& qos = {})
      : ReaderBase(subscriber, topic, qos) {}
  SampleReader(const dds::Participant& participant, const dds::Topic<S>& topic,
               const dds::Qos& qos = {})
      : ReaderBase(participant, topic, qos) {}

  /// Takes everything the reader holds (dds::ReaderBase::take_each_of, the one take
  /// loop: loans of dds::kTakeBatch, no empty take once drained) and calls
  /// visit(const S&, const dds::SampleInfo&) on each sample. A sample with
  /// !info.valid_data (dispose, unregister) carries only its key (robot_id). Returns the
  /// count or a negative ReturnCode.
  template <class Visit>
  dds::ReturnCode take_each(Visit&& visit, dds::StateMask mask = dds::kAnyState) const {
    using V = std::remove_reference_t<Visit>;
    return take_each_erased(
        [](void* ctx, const S& s, const dds::SampleInfo& info) { (*static_cast<V*>(ctx))(s, info); },
        const_cast<void*>(static_cast<const void*>(&visit)), mask);
  }
  /// Takes (take) or reads up to min(out.size(), infos.size(), kMaxBatch) samples into
  /// the caller's buffers, in one call; returns the count or a negative ReturnCode.
  dds::ReturnCode take(std::span<S> out, std::span<dds::SampleInfo> infos,
                       dds::StateMask mask = dds::kAnyState) const noexcept;
  dds::ReturnCode read(std::span<S> out, std::span<dds::SampleInfo> infos,
                       dds::StateMask mask = dds::kAnyState) const noexcept;
  /// Takes one sample: 1 (out, info set), 0 (nothing there) or a negative ReturnCode.
  dds::ReturnCode take_one(S& out, dds::SampleInfo& info) const noexcept {
    return take(std::span<S>(&out, 1), std::span<dds::SampleInfo>(&info, 1));
  }

 private:
  using Erased = void (*)(void* ctx, const S& sample, const dds::SampleInfo& info);
  dds::ReturnCode take_each_erased(Erased visit, void* ctx, dds::StateMask mask) const;
};

extern template class SampleWriter<agent::StateSample>;
extern template class SampleWriter<agent::PoseSample>;
extern template class SampleWriter<agent::CommandSample>;
extern template class SampleWriter<agent::TickSample>;
extern template class SampleReader<agent::StateSample>;
extern template class SampleReader<agent::PoseSample>;
extern template class SampleReader<agent::CommandSample>;
extern template class SampleReader<agent::TickSample>;

using StateTopic = dds::Topic<agent::StateSample>;
using PoseTopic = dds::Topic<agent::PoseSample>;
using CommandTopic = dds::Topic<agent::CommandSample>;
using TickTopic = dds::Topic<agent::TickSample>;

/// The run's four topics on one participant (what cefc-agent and cefc-plant both make).
struct Topics {
  explicit Topics(const dds::Participant& p) : state(p), pose(p), cmd(p), tick(p) {}
  StateTopic state;
  PoseTopic pose;
  CommandTopic cmd;
  TickTopic tick;
};
using StateWriter = SampleWriter<agent::StateSample>;
using StateReader = SampleReader<agent::StateSample>;
using PoseWriter = SampleWriter<agent::PoseSample>;
using PoseReader = SampleReader<agent::PoseSample>;
using CommandWriter = SampleWriter<agent::CommandSample>;
using CommandReader = SampleReader<agent::CommandSample>;
using TickWriter = SampleWriter<agent::TickSample>;
using TickReader = SampleReader<agent::TickSample>;

}  // namespace cefc::idl
