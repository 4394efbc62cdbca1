#include "idl/ready.hpp"

#include <array>
#include <stdexcept>
#include <string>

#include "cefc.h"  // generated

namespace cefc {
template <>
struct dds::TopicTraits<cefc_msgs_Ready> {
  static constexpr const char* kTopicName = idl::kReadyTopicName;
  static dds::TypeDescriptor descriptor() { return dds::TypeDescriptor(&cefc_msgs_Ready_desc); }
};
}  // namespace cefc

namespace cefc::idl {

using dds::Durability;
using dds::Participant;
using dds::Qos;
using dds::Topic;
using ReadyMsg = cefc_msgs_Ready;

namespace {

Qos ready_qos() {
  Qos q;
  q.reliable(std::chrono::milliseconds(1000)).durability(Durability::kTransientLocal).keep_last(1);
  return q;
}

}  // namespace

struct ReadyAnnouncement::Impl {
  explicit Impl(const Participant& p) : topic(p), writer(p, topic, ready_qos()) {}
  Topic<ReadyMsg> topic;
  dds::Writer<ReadyMsg> writer;
};

ReadyAnnouncement::ReadyAnnouncement(const Participant& participant, ReadyRole role, int id)
    : impl_(std::make_unique<Impl>(participant)) {
  ReadyMsg m{};
  m.role = static_cast<std::int32_t>(role);
  m.id = id;
  m.stamp_ns = dds::monotonic_ns();
  const dds::ReturnCode rc = impl_->writer.write(m);
  if (rc != dds::kRetOk) {
    throw std::runtime_error("announcing readiness failed: " + dds::retcode_text(rc));
  }
}

ReadyAnnouncement::~ReadyAnnouncement() = default;

std::unique_ptr<ReadyAnnouncement> announce_ready(const Participant& participant, ReadyRole role,
                                                  int id) {
  return std::make_unique<ReadyAnnouncement>(participant, role, id);
}

struct ReadyWatch::Impl {
  explicit Impl(const Participant& p) : topic(p), reader(p, topic, ready_qos()) {}
  Topic<ReadyMsg> topic;
  dds::Reader<ReadyMsg> reader;
};

ReadyWatch::ReadyWatch(const Participant& participant)
    : impl_(std::make_unique<Impl>(participant)) {}

ReadyWatch::~ReadyWatch() = default;

int ReadyWatch::poll() noexcept {
  int fresh = 0;
  impl_->reader.take_each([&](const ReadyMsg& m, const dds::SampleInfo& info) {
    if (!info.valid_data) return;
    if (m.role == static_cast<std::int32_t>(ReadyRole::kPlant)) {
      fresh += plant_ ? 0 : 1;
      plant_ = true;
    } else if (m.role == static_cast<std::int32_t>(ReadyRole::kAgent)) {
      fresh += agents_.insert(m.id).second ? 1 : 0;
    }
  });
  return fresh;
}

std::vector<int> ReadyWatch::missing_agents(const std::vector<int>& ids) const {
  std::vector<int> missing;
  for (int i : ids) {
    if (!agent_ready(i)) missing.push_back(i);
  }
  return missing;
}

std::vector<int> ReadyWatch::missing_agents(int n) const {
  std::vector<int> ids;
  for (int i = 1; i <= n; ++i) ids.push_back(i);
  return missing_agents(ids);
}

}  // namespace cefc::idl
