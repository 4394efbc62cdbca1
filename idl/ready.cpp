#include "idl/ready.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "cefc.h"  // generated
#include "dds/admission.hpp"
#include "idl/keys.hpp"

namespace cefc {
template <>
struct dds::TopicTraits<cefc_msgs_Ready> {
  static constexpr const char* kTopicName = idl::kReadyTopicName;
  static dds::TypeDescriptor descriptor() { return dds::TypeDescriptor(&cefc_msgs_Ready_desc); }
};
}  // namespace cefc

namespace cefc::idl {

using dds::Admission;
using dds::Durability;
using dds::InstanceHandle;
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

// The watch keeps a few samples per (role, id): two participants announcing one robot
// write one instance, and the second must not push out the first before a poll.
constexpr std::int32_t kWatchDepth = 8;

// What a watch of n followers admits: plants serving robots 0..n, agents 1..n.
std::vector<int> ready_keys(int n) {
  std::vector<int> keys;
  for (int i = 0; i <= n; ++i) keys.push_back(ready_key(static_cast<int>(ReadyRole::kPlant), i));
  for (int i = 1; i <= n; ++i) keys.push_back(ready_key(static_cast<int>(ReadyRole::kAgent), i));
  return keys;
}

}  // namespace

struct ReadyAnnouncement::Impl {
  Impl(const Participant& p, ReadyRole r, std::vector<int> i, std::uint64_t h)
      : topic(p), writer(p, topic, ready_qos()), role(r), ids(std::move(i)), hash(h) {}
  Topic<ReadyMsg> topic;
  dds::Writer<ReadyMsg> writer;
  ReadyRole role;
  std::vector<int> ids;
  std::uint64_t hash;
};

ReadyAnnouncement::ReadyAnnouncement(const Participant& participant, ReadyRole role, std::vector<int> ids,
                                     std::uint64_t method_hash, bool started)
    : impl_(std::make_unique<Impl>(participant, role, std::move(ids), method_hash)) {
  write(started);
}

ReadyAnnouncement::~ReadyAnnouncement() = default;

void ReadyAnnouncement::start() { write(true); }

void ReadyAnnouncement::write(bool started) {
  for (const int id : impl_->ids) {
    ReadyMsg m{};
    m.role = static_cast<std::int32_t>(impl_->role);
    m.id = id;
    m.stamp_ns = dds::monotonic_ns();
    m.method_hash = impl_->hash;
    m.started = started;
    const dds::ReturnCode rc = impl_->writer.write(m);
    if (rc != dds::kRetOk) throw std::runtime_error("announcing readiness failed: " + dds::retcode_text(rc));
  }
}

std::unique_ptr<ReadyAnnouncement> announce_ready(const Participant& participant, ReadyRole role,
                                                  std::vector<int> ids, std::uint64_t method_hash,
                                                  bool started) {
  return std::make_unique<ReadyAnnouncement>(participant, role, std::move(ids), method_hash, started);
}

struct ReadyWatch::Impl {
  Impl(const Participant& p, int n)
      : gate(ready_keys(n)),
        topic(p),
        reader(p, dds::gated(gate, topic, ready_key_of()),
               Qos(ready_qos()).keep_last(kWatchDepth).resource_limits(static_cast<int>(gate.ids().size()),
                                                                       kWatchDepth)) {}
  Admission gate;  // outlives the reader
  Topic<ReadyMsg> topic;
  dds::Reader<ReadyMsg> reader;

  // The matched writers, fetched again only when a writer came or went since the last
  // fetch (the status' total and current counts moved): no allocation in the steady state.
  const std::vector<InstanceHandle>& matched() {
    const auto st = reader.subscription_matched();
    if (static_cast<std::int64_t>(st.total_count) != seen_total ||
        static_cast<std::int64_t>(st.current_count) != seen_current) {
      live = reader.matched_publications();
      seen_total = st.total_count;
      seen_current = st.current_count;
    }
    return live;
  }
  std::vector<InstanceHandle> live;
  std::int64_t seen_total = -1, seen_current = -1;
};

ReadyWatch::ReadyWatch(const Participant& participant, int n)
    : impl_(std::make_unique<Impl>(participant, std::max(n, 0))) {}

ReadyWatch::~ReadyWatch() = default;

int ReadyWatch::poll() noexcept {
  int fresh = 0;
  try {
    impl_->reader.take_each([&](const ReadyMsg& m, const dds::SampleInfo& info) {
      if (!info.valid_data) return;  // a writer gone: prune_gone() forgets it
      const auto it = std::find_if(entries_.begin(), entries_.end(), [&](const Entry& e) {
        return e.role == m.role && e.id == m.id && e.a.writer == info.publication_handle;
      });
      const bool is_new = it == entries_.end();
      Entry& e = is_new ? entries_.emplace_back(Entry{m.role, m.id, {}}) : *it;
      if (is_new) {
        ++fresh;
        e.a.writer = info.publication_handle;
        if (const auto pub = impl_->reader.matched_publication(info.publication_handle)) {
          e.a.participant = pub->participant_guid;
        }
      }
      e.a.method_hash = m.method_hash;
      e.a.started = m.started;
    });
    prune_gone();
    foreign_ += impl_->gate.take_foreign_ids();
  } catch (const std::exception&) {
    // Out of memory while looking up a writer: the next poll tries again.
  }
  return fresh;
}

// An announcer is live while its writer is matched (a participant that ended, or whose
// lease expired, no longer is).
void ReadyWatch::prune_gone() {
  if (entries_.empty()) return;
  const std::vector<InstanceHandle>& live = impl_->matched();
  std::erase_if(entries_, [&](const Entry& e) {
    return std::find(live.begin(), live.end(), e.a.writer) == live.end();
  });
}

bool ReadyWatch::all_heard() const {
  for (const InstanceHandle w : impl_->matched()) {
    if (std::none_of(entries_.begin(), entries_.end(), [w](const Entry& e) { return e.a.writer == w; })) return false;
  }
  return true;
}

bool ReadyWatch::plant_ready() const {
  return std::any_of(entries_.begin(), entries_.end(), [](const Entry& e) {
    return e.role == static_cast<int>(ReadyRole::kPlant) && e.a.started;
  });
}

std::vector<ReadyAnnouncer> ReadyWatch::announcers(ReadyRole role, int id) const {
  std::vector<ReadyAnnouncer> out;
  for (const Entry& e : entries_) {
    if (e.role == static_cast<int>(role) && e.id == id) out.push_back(e.a);
  }
  return out;
}

bool ReadyWatch::agent_ready(int id) const {
  return std::any_of(entries_.begin(), entries_.end(), [id](const Entry& e) {
    return e.role == static_cast<int>(ReadyRole::kAgent) && e.id == id;
  });
}

bool ReadyWatch::announced(const dds::Guid& participant, ReadyRole role, int id) const {
  return std::any_of(entries_.begin(), entries_.end(), [&](const Entry& e) {
    return e.role == static_cast<int>(role) && e.id == id && e.a.participant == participant;
  });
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
