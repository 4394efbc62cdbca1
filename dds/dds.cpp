#include "dds/dds.hpp"

#include <dds/dds.h>
#include <time.h>

#include <cstring>
#include <map>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <type_traits>

#include "dds/config.hpp"
#include "dds/qos_access.hpp"

namespace cefc::dds {

std::string retcode_text(ReturnCode rc) { return dds_strretcode(rc); }

std::string guid_text(const Guid& g) {
  static const char* hex = "0123456789abcdef";
  std::string s;
  for (std::size_t k = 0; k < 12; ++k) {
    s += hex[g[k] >> 4];
    s += hex[g[k] & 15];
  }
  return s;
}

void throw_dds_error(const std::string& what, ReturnCode rc) {
  throw std::runtime_error("cefc::dds: cannot " + what + ": " + retcode_text(rc) + " (" +
                           std::to_string(rc) + ")");
}

namespace {

dds_entity_t check(dds_entity_t h, const std::string& what) {
  if (h < 0) throw_dds_error(what, h);
  return h;
}

void check_rc(dds_return_t rc, const std::string& what) {
  if (rc < 0) throw_dds_error(what, rc);
}

dds_duration_t to_dds(Duration d) { return d == kInfinite ? DDS_INFINITY : d.count(); }

// One Cyclone domain per id per process, shared by that domain's participants.
// The registry counts references itself (rather than holding weak_ptrs) so that a
// domain is deleted under the same lock that a new participant would create it under:
// no window in which dds_create_domain sees a domain that is about to go.
class DomainRegistry {
 public:
  static DomainRegistry& instance() {
    // Never destroyed: a participant released during static destruction still finds it.
    static DomainRegistry* r = new DomainRegistry;
    return *r;
  }
  void acquire(int domain_id, const std::string& xml) {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = domains_.find(domain_id);
    if (it != domains_.end()) {
      if (it->second.xml != xml) {
        throw std::invalid_argument("cefc::dds: domain " + std::to_string(domain_id) +
                                    " already exists in this process with a different config");
      }
      ++it->second.refs;
      return;
    }
    const dds_entity_t h = dds_create_domain(static_cast<dds_domainid_t>(domain_id), xml.c_str());
    check(h, "create domain " + std::to_string(domain_id));
    domains_.emplace(domain_id, Entry{h, xml, 1});
  }
  void release(int domain_id) noexcept {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = domains_.find(domain_id);
    if (it == domains_.end()) return;
    if (--it->second.refs == 0) {
      dds_delete(it->second.handle);
      domains_.erase(it);
    }
  }

 private:
  struct Entry {
    dds_entity_t handle;
    std::string xml;
    int refs;
  };
  std::mutex mutex_;
  std::map<int, Entry> domains_;
};

// A participant's share of its domain.
class DomainLease {
 public:
  DomainLease(int domain_id, const std::string& xml) : domain_id_(domain_id) {
    DomainRegistry::instance().acquire(domain_id, xml);
  }
  ~DomainLease() { DomainRegistry::instance().release(domain_id_); }
  DomainLease(const DomainLease&) = delete;
  DomainLease& operator=(const DomainLease&) = delete;

 private:
  int domain_id_;
};

// The value of the first `<Domain Id="...">` attribute, or "" if none.
std::string xml_domain_id(const std::string& xml) {
  const auto pos = xml.find("<Domain");
  if (pos == std::string::npos) return {};
  const auto end = xml.find('>', pos);
  const auto id = xml.find("Id=", pos);
  if (id == std::string::npos || id > end || id + 4 > xml.size()) return {};
  const char quote = xml[id + 3];
  const auto close = xml.find(quote, id + 4);
  if (close == std::string::npos) return {};
  return xml.substr(id + 4, close - id - 4);
}

std::array<std::uint8_t, 16> guid_bytes(const dds_guid_t& g) {
  std::array<std::uint8_t, 16> out{};
  static_assert(sizeof(g.v) == 16);
  std::memcpy(out.data(), g.v, 16);
  return out;
}

SampleInfo from_c(const dds_sample_info_t& c) noexcept {
  SampleInfo i;
  i.valid_data = c.valid_data;
  i.sample_state = c.sample_state == DDS_SST_READ ? SampleState::kRead : SampleState::kNotRead;
  i.view_state = c.view_state == DDS_VST_NEW ? ViewState::kNew : ViewState::kNotNew;
  i.instance_state = c.instance_state == DDS_IST_ALIVE ? InstanceState::kAlive
                     : c.instance_state == DDS_IST_NOT_ALIVE_DISPOSED
                         ? InstanceState::kNotAliveDisposed
                         : InstanceState::kNotAliveNoWriters;
  i.source_timestamp = c.source_timestamp;
  i.instance_handle = c.instance_handle;
  i.publication_handle = c.publication_handle;
  return i;
}

// take/read with the C sample infos converted into `infos`.
dds_return_t take_or_read(dds_entity_t reader, void** ptrs, SampleInfo* infos, std::size_t n,
                          std::uint32_t mask, bool take) noexcept {
  std::array<dds_sample_info_t, kMaxBatch> c;  // filled by Cyclone (rc of them): no zeroing per take
  const auto max = static_cast<uint32_t>(n);
  const dds_return_t rc = take ? dds_take_mask(reader, ptrs, c.data(), n, max, mask)
                               : dds_read_mask(reader, ptrs, c.data(), n, max, mask);
  for (dds_return_t j = 0; j < rc; ++j) infos[j] = from_c(c[static_cast<std::size_t>(j)]);
  return rc;
}

// Describes and frees a matched endpoint (nullptr: nullopt).
std::optional<PublicationInfo> endpoint_info(dds_builtintopic_endpoint_t* ep, InstanceHandle ih) {
  if (ep == nullptr) return std::nullopt;
  PublicationInfo info;
  info.handle = ih;
  info.guid = guid_bytes(ep->key);
  info.participant_guid = guid_bytes(ep->participant_key);
  info.participant_handle = ep->participant_instance_handle;
  if (ep->topic_name) info.topic_name = ep->topic_name;
  if (ep->type_name) info.type_name = ep->type_name;
  uint32_t np = 0;
  char** ps = nullptr;
  if (ep->qos && dds_qget_partition(ep->qos, &np, &ps)) {
    for (uint32_t i = 0; i < np; ++i) {
      info.partitions.emplace_back(ps[i]);
      dds_free(ps[i]);
    }
    dds_free(ps);
  }
  dds_builtintopic_free_endpoint(ep);
  return info;
}

void poll_until(Duration timeout, const auto& done) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!done() && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
}

}  // namespace

detail::Handle::~Handle() {
  // A negative result (already gone because Cyclone was deinitialized at exit) is
  // harmless; there is nothing a destructor could do about it.
  if (h_ > 0) dds_delete(h_);
}

void detail::return_loan(EntityHandle reader, void** ptrs, std::int32_t n) noexcept {
  dds_return_loan(reader, ptrs, n);
}

void Entity::set_status_mask(StatusMask mask) const {
  check_rc(dds_set_status_mask(handle(), mask), "set status mask");
}

// ---- Participant, Publisher, Subscriber, Topic ----

Participant::Participant(int domain_id, const std::string& config_xml) : domain_id_(domain_id) {
  if (domain_id < 0 || domain_id > kMaxDomainId) {
    throw std::invalid_argument("cefc::dds::Participant: domain_id " + std::to_string(domain_id) +
                                " outside [0, " + std::to_string(kMaxDomainId) + "]");
  }
  std::string xml = config_xml;
  if (xml.empty()) {
    ConfigOptions o;
    o.domain_id = domain_id;
    xml = make_config_xml(o);
  }
  const std::string id = xml_domain_id(xml);
  if (!id.empty() && id != "any" && id != std::to_string(domain_id)) {
    throw std::invalid_argument("cefc::dds::Participant: config is for Domain Id \"" + id +
                                "\", not domain " + std::to_string(domain_id));
  }
  check_security_files(xml);
  auto lease = std::make_shared<const DomainLease>(domain_id, xml);
  const dds_entity_t h = dds_create_participant(static_cast<dds_domainid_t>(domain_id),
                                                nullptr, nullptr);
  check(h, "create participant on domain " + std::to_string(domain_id));
  h_ = std::make_shared<const detail::Handle>(h, std::move(lease));
}

Guid Participant::guid() const {
  dds_guid_t g{};
  check_rc(dds_get_guid(handle(), &g), "get participant guid");
  return guid_bytes(g);
}

namespace {
Qos with_partitions(const Qos& qos, const std::vector<std::string>& partitions) {
  Qos q(qos);
  if (!partitions.empty()) q.partitions(partitions);
  return q;
}
std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ",") + x;
  return s;
}
}  // namespace

Publisher::Publisher(const Participant& participant, const std::vector<std::string>& partitions,
                     const Qos& qos) {
  const Qos q = with_partitions(qos, partitions);
  const dds_entity_t h = dds_create_publisher(participant.handle(), QosAccess::get(q), nullptr);
  check(h, "create publisher in partitions [" + join(partitions) + "]");
  h_ = std::make_shared<const detail::Handle>(h, participant.lifetime());
}

Subscriber::Subscriber(const Participant& participant, const std::vector<std::string>& partitions,
                       const Qos& qos) {
  const Qos q = with_partitions(qos, partitions);
  const dds_entity_t h = dds_create_subscriber(participant.handle(), QosAccess::get(q), nullptr);
  check(h, "create subscriber in partitions [" + join(partitions) + "]");
  h_ = std::make_shared<const detail::Handle>(h, participant.lifetime());
}

TopicBase::TopicBase(const Participant& participant, TypeDescriptor descriptor, std::string name,
                     const Qos& qos)
    : name_(std::move(name)) {
  const dds_entity_t h = dds_create_topic(
      participant.handle(), static_cast<const dds_topic_descriptor_t*>(descriptor.get()), name_.c_str(), QosAccess::get(qos), nullptr);
  check(h, "create topic \"" + name_ + "\"");
  h_ = std::make_shared<const detail::Handle>(h, participant.lifetime());
}

// ---- Writer ----

WriterBase::WriterBase(const Entity& parent, const TopicBase& topic, const Qos& qos, Batching batching) {
  // Cyclone 0.10 has no per-writer batching QoS: a writer takes the process-wide flag
  // (dds_write_set_batch, Internal/WriteBatch) when it is created. Every writer of this
  // layer is created under one mutex with the flag set to its own choice and reset
  // after, so the flag holds for that writer only (a config's Internal/WriteBatch is
  // therefore overridden: the project's other writers must send at once).
  static std::mutex mu;
  dds_entity_t h;
  {
    const std::lock_guard<std::mutex> lock(mu);
    dds_write_set_batch(batching == Batching::kOn);
    h = dds_create_writer(parent.handle(), topic.handle(), QosAccess::get(qos), nullptr);
    dds_write_set_batch(false);
  }
  check(h, "create writer on topic \"" + topic.name() + "\"");
  h_ = std::make_shared<const detail::Handle>(h, parent.lifetime(), topic.lifetime());
}

PublicationMatchedStatus WriterBase::publication_matched() const {
  dds_publication_matched_status_t s{};
  check_rc(dds_get_publication_matched_status(handle(), &s), "get publication matched status");
  return {s.total_count, s.total_count_change, s.current_count, s.current_count_change,
          s.last_subscription_handle};
}
DeadlineMissedStatus WriterBase::offered_deadline_missed() const {
  dds_offered_deadline_missed_status_t s{};
  check_rc(dds_get_offered_deadline_missed_status(handle(), &s),
           "get offered deadline missed status");
  return {s.total_count, s.total_count_change, s.last_instance_handle};
}
LivelinessLostStatus WriterBase::liveliness_lost() const {
  dds_liveliness_lost_status_t s{};
  check_rc(dds_get_liveliness_lost_status(handle(), &s), "get liveliness lost status");
  return {s.total_count, s.total_count_change};
}
ReturnCode WriterBase::assert_liveliness() const noexcept { return dds_assert_liveliness(handle()); }
void WriterBase::flush() const noexcept { dds_write_flush(handle()); }

ReturnCode WriterBase::write_raw(const void* sample) const noexcept {
  return dds_write(handle(), sample);
}
ReturnCode WriterBase::write_raw(const void* sample, Time source_ts) const noexcept {
  return dds_write_ts(handle(), sample, source_ts);
}
ReturnCode WriterBase::unregister_raw(const void* sample) const noexcept {
  return dds_unregister_instance(handle(), sample);
}
std::optional<PublicationInfo> WriterBase::matched_subscription(InstanceHandle ih) const {
  return endpoint_info(dds_get_matched_subscription_data(handle(), ih), ih);
}
std::vector<InstanceHandle> WriterBase::matched_subscriptions() const {
  for (;;) {
    const dds_return_t n = dds_get_matched_subscriptions(handle(), nullptr, 0);
    check_rc(n, "get matched subscriptions");
    std::vector<InstanceHandle> v(static_cast<std::size_t>(n));
    const dds_return_t m = dds_get_matched_subscriptions(handle(), v.data(), v.size());
    check_rc(m, "get matched subscriptions");
    if (m <= n) {  // the set may grow between the two calls: then ask again
      v.resize(static_cast<std::size_t>(m));
      return v;
    }
  }
}
int WriterBase::wait_for_readers(int n, Duration timeout) const {
  int count = 0;
  poll_until(timeout, [&] {
    count = static_cast<int>(publication_matched().current_count);
    return count >= n;
  });
  return count;
}

// ---- Reader ----

ReaderBase::ReaderBase(const Entity& parent, const TopicBase& topic, const Qos& qos) {
  const dds_entity_t h = dds_create_reader(parent.handle(), topic.handle(), QosAccess::get(qos), nullptr);
  check(h, "create reader on topic \"" + topic.name() + "\"");
  h_ = std::make_shared<const detail::Handle>(h, parent.lifetime(), topic.lifetime());
}

SubscriptionMatchedStatus ReaderBase::subscription_matched() const {
  dds_subscription_matched_status_t s{};
  check_rc(dds_get_subscription_matched_status(handle(), &s), "get subscription matched status");
  return {s.total_count, s.total_count_change, s.current_count, s.current_count_change,
          s.last_publication_handle};
}
LivelinessChangedStatus ReaderBase::liveliness_changed() const {
  dds_liveliness_changed_status_t s{};
  check_rc(dds_get_liveliness_changed_status(handle(), &s), "get liveliness changed status");
  return {s.alive_count, s.not_alive_count, s.alive_count_change, s.not_alive_count_change,
          s.last_publication_handle};
}
DeadlineMissedStatus ReaderBase::requested_deadline_missed() const {
  dds_requested_deadline_missed_status_t s{};
  check_rc(dds_get_requested_deadline_missed_status(handle(), &s),
           "get requested deadline missed status");
  return {s.total_count, s.total_count_change, s.last_instance_handle};
}
SampleLostStatus ReaderBase::sample_lost() const {
  dds_sample_lost_status_t s{};
  check_rc(dds_get_sample_lost_status(handle(), &s), "get sample lost status");
  return {s.total_count, s.total_count_change};
}
std::vector<InstanceHandle> ReaderBase::matched_publications() const {
  for (;;) {
    const dds_return_t n = dds_get_matched_publications(handle(), nullptr, 0);
    check_rc(n, "get matched publications");
    std::vector<InstanceHandle> v(static_cast<std::size_t>(n));
    const dds_return_t m = dds_get_matched_publications(handle(), v.data(), v.size());
    check_rc(m, "get matched publications");
    if (m <= n) {
      v.resize(static_cast<std::size_t>(m));
      return v;
    }
  }
}
std::optional<PublicationInfo> ReaderBase::matched_publication(InstanceHandle ih) const {
  return endpoint_info(dds_get_matched_publication_data(handle(), ih), ih);
}
int ReaderBase::wait_for_writers(int n, Duration timeout) const {
  int count = 0;
  poll_until(timeout, [&] {
    count = static_cast<int>(subscription_matched().current_count);
    return count >= n;
  });
  return count;
}

ReturnCode ReaderBase::take_raw(void* samples, std::size_t size, std::size_t n, SampleInfo* infos,
                                StateMask mask, bool take) const noexcept {
  n = std::min(n, kMaxBatch);
  if (n == 0) return 0;
  std::array<void*, kMaxBatch> ptrs{};
  auto* bytes = static_cast<unsigned char*>(samples);
  for (std::size_t i = 0; i < n; ++i) ptrs[i] = bytes + i * size;
  return take_or_read(handle(), ptrs.data(), infos, n, mask, take);
}

ReturnCode ReaderBase::loan_into(void** ptrs, SampleInfo* infos, std::size_t max, StateMask mask,
                                 bool take) const noexcept {
  max = std::min(max, kMaxBatch);
  if (max == 0) return 0;
  ptrs[0] = nullptr;  // NULL first pointer: Cyclone lends its own buffer
  return take_or_read(handle(), ptrs, infos, max, mask, take);
}

// ---- Conditions and waitsets ----

GuardCondition::GuardCondition(const Participant& participant) {
  const dds_entity_t h = dds_create_guardcondition(participant.handle());
  check(h, "create guard condition");
  h_ = std::make_shared<const detail::Handle>(h, participant.lifetime());
}
ReturnCode GuardCondition::trigger() const noexcept {
  return dds_set_guardcondition(handle(), true);
}
ReturnCode GuardCondition::reset() const noexcept {
  return dds_set_guardcondition(handle(), false);
}
bool GuardCondition::triggered() const noexcept {
  bool t = false;
  return dds_read_guardcondition(handle(), &t) == DDS_RETCODE_OK && t;
}

ReadCondition::ReadCondition(const ReaderBase& reader, StateMask mask) {
  const dds_entity_t h = dds_create_readcondition(reader.handle(), mask);
  check(h, "create read condition");
  h_ = std::make_shared<const detail::Handle>(h, reader.lifetime());
}

WaitSet::WaitSet(const Participant& participant) {
  const dds_entity_t h = dds_create_waitset(participant.handle());
  check(h, "create waitset");
  h_ = std::make_shared<const detail::Handle>(h, participant.lifetime());
}
void WaitSet::attach(const Entity& e, AttachToken token) {
  check_rc(dds_waitset_attach(handle(), e.handle(), token), "attach to waitset");
}
void WaitSet::detach(const Entity& e) {
  check_rc(dds_waitset_detach(handle(), e.handle()), "detach from waitset");
}
ReturnCode WaitSet::wait(std::span<AttachToken> triggered, Duration timeout) const noexcept {
  return dds_waitset_wait(handle(), triggered.data(), triggered.size(), to_dds(timeout));
}
ReturnCode WaitSet::wait(Duration timeout) const noexcept {
  return dds_waitset_wait(handle(), nullptr, 0, to_dds(timeout));
}

std::int64_t monotonic_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
}

}  // namespace cefc::dds
