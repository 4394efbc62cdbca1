// A small typed RAII layer over Cyclone DDS's C API (0.10.x). No C++ binding exists
// for the Debian package, so this is ours: move-only owners of entity handles, a QoS
// builder, typed writers and readers over idlc-generated C types, loans that return
// themselves, waitsets, and the status getters the agents need.
//
// Lifetimes. dds_delete(parent) deletes its children recursively, and deleting an
// already-deleted handle is an error, so an owner must never outlive its parent's
// handle. Here every entity holds a shared reference to the handles it was created
// from (writer -> publisher and topic -> participant -> domain). A handle is deleted
// when the last reference goes, always child first; destroying a Participant object
// while a Writer made from it is alive is therefore safe: the participant's DDS entity
// lives until the writer is gone. Nothing ever calls dds_delete on a parent with live
// C++ children, so no handle is deleted twice.
//
// Errors. Creating an entity throws std::runtime_error naming what was being created
// and dds_strretcode's text; invalid arguments throw std::invalid_argument. The data
// path (write, take, read, wait) never throws: it returns a ReturnCode (>= 0: success
// or a count; < 0: one of the kRet* codes, Cyclone's DDS_RETCODE_* values).
//
// C API. This header does not include <dds/dds.h>: its signatures use the small C++
// types below (ReturnCode, EntityHandle, SampleInfo, the status structs, StateMask),
// and the C API is called only in dds/*.cpp (dds/dds.cpp checks that every constant
// here equals Cyclone's). Generated types enter through TypeDescriptor (idl/).
//
// Network safety: a Participant always runs on an explicit config (make_config_xml in
// dds/config.hpp, loopback and unicast by default), never on Cyclone's defaults or on
// the CYCLONEDDS_URI environment variable.
#pragma once

#include <algorithm>
#include <array>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <iterator>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "dds/types.hpp"

namespace cefc::dds {

namespace detail {
/// Owns one entity handle and keeps the handles it was created from alive.
class Handle {
 public:
  Handle(EntityHandle h, std::shared_ptr<const void> parent,
         std::shared_ptr<const void> other = nullptr) noexcept
      : h_(h), parent_(std::move(parent)), other_(std::move(other)) {}
  ~Handle();
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  EntityHandle get() const noexcept { return h_; }

 private:
  EntityHandle h_;
  std::shared_ptr<const void> parent_;  // released after h_ is deleted
  std::shared_ptr<const void> other_;   // e.g. the topic of a reader or writer
};
using HandlePtr = std::shared_ptr<const Handle>;
}  // namespace detail

/// Base of every owner: move-only, holds a shared reference to its handle.
class Entity {
 public:
  Entity(const Entity&) = delete;
  Entity& operator=(const Entity&) = delete;
  Entity(Entity&&) noexcept = default;
  Entity& operator=(Entity&&) noexcept = default;
  ~Entity() = default;

  /// The raw handle (0 after a move), for C calls this layer does not wrap.
  EntityHandle handle() const noexcept { return h_ ? h_->get() : 0; }
  explicit operator bool() const noexcept { return static_cast<bool>(h_); }
  /// Shared lifetime of the handle, for entities created from this one.
  const detail::HandlePtr& lifetime() const noexcept { return h_; }
  /// Which statuses trigger this entity in a waitset.
  void set_status_mask(StatusMask mask) const;

 protected:
  Entity() = default;
  explicit Entity(detail::HandlePtr h) : h_(std::move(h)) {}
  detail::HandlePtr h_;
};

enum class Durability : std::uint8_t { kVolatile, kTransientLocal };

/// The history depth of the lockstep streams (Qos::lockstep): a neighbour may be a few
/// steps ahead.
inline constexpr std::int32_t kLockstepDepth = 16;
enum class Liveliness : std::uint8_t { kAutomatic, kManualByParticipant, kManualByTopic };

/// QoS builder; every setter returns *this. Copyable (dds_copy_qos). Cyclone copies a
/// QoS at entity creation, so a Qos may be reused or destroyed right after.
class Qos {
 public:
  Qos();
  Qos(const Qos& other);
  Qos& operator=(const Qos& other);
  Qos(Qos&&) noexcept;
  Qos& operator=(Qos&&) noexcept;
  ~Qos();

  /// Reliable; a write blocks at most max_blocking when the history is full.
  Qos& reliable(Duration max_blocking = std::chrono::milliseconds(100));
  Qos& best_effort();
  /// Keep the last depth samples per instance; throws std::invalid_argument if depth < 1.
  Qos& keep_last(std::int32_t depth);
  Qos& keep_all();
  Qos& durability(Durability kind);
  /// Expected maximum period between samples of an instance; offered (writer) <= requested.
  Qos& deadline(Duration period);
  Qos& liveliness(Liveliness kind, Duration lease);
  /// RESOURCE_LIMITS of a reader's history: at most max_instances instances (keys) of
  /// at most max_samples_per_instance samples each (max_samples: their product). A
  /// sample beyond them is rejected by DDS (best effort: lost; reliable: refused until
  /// there is room). Throws std::invalid_argument unless both are >= 1.
  Qos& resource_limits(std::int32_t max_instances, std::int32_t max_samples_per_instance);
  /// Partition names (publisher or subscriber QoS; patterns * ? allowed on either side).
  Qos& partitions(const std::vector<std::string>& names);

  /// Lockstep streams: reliable (1 s max blocking), keep-last kLockstepDepth, volatile.
  static Qos lockstep();
  /// Realtime state: best-effort, keep-last 1, volatile, deadline = 2 periods.
  static Qos realtime(Duration period);

 private:
  friend struct QosAccess;  // dds/dds.cpp: the dds_qos_t behind it
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// A domain participant on an explicit Cyclone config.
///
/// One Cyclone domain per domain id per process: the first Participant on a domain
/// creates it with dds_create_domain(domain_id, config_xml), later ones share it and
/// must pass the same XML (std::invalid_argument otherwise); the domain is deleted with
/// its last participant. An empty config_xml means make_config_xml({.domain_id =
/// domain_id}) (loopback only). An XML whose Domain Id names another domain throws
/// std::invalid_argument, because Cyclone would silently fall back to its defaults.
class Participant : public Entity {
 public:
  explicit Participant(int domain_id, const std::string& config_xml = {});
  int domain_id() const noexcept { return domain_id_; }
  /// The participant's GUID (its first 12 bytes prefix the GUIDs of its endpoints).
  Guid guid() const;

 private:
  int domain_id_ = -1;
};

/// Publisher in the given partitions (empty: the default partition "").
class Publisher : public Entity {
 public:
  explicit Publisher(const Participant& participant,
                     const std::vector<std::string>& partitions = {}, const Qos& qos = {});
};

/// Subscriber in the given partitions (empty: the default partition "").
class Subscriber : public Entity {
 public:
  explicit Subscriber(const Participant& participant,
                      const std::vector<std::string>& partitions = {}, const Qos& qos = {});
};

/// Maps a sample type to its generated descriptor and default topic name. Specialized
/// in idl/wire.hpp (wire types) and idl/adapter.hpp (plain structs):
///   static TypeDescriptor descriptor();
///   static constexpr const char* kTopicName;
template <class T>
struct TopicTraits;

class TopicBase : public Entity {
 public:
  const std::string& name() const noexcept { return name_; }

 protected:
  TopicBase(const Participant& participant, TypeDescriptor descriptor,
            std::string name, const Qos& qos);

 private:
  std::string name_;
};

template <class T>
class Topic : public TopicBase {
 public:
  explicit Topic(const Participant& participant, const Qos& qos = {},
                 std::string name = TopicTraits<T>::kTopicName)
      : TopicBase(participant, TopicTraits<T>::descriptor(), std::move(name), qos) {}
};

/// What an endpoint knows of a matched remote endpoint (a reader of a writer, from
/// DCPSPublication; a writer of a reader, from DCPSSubscription).
struct PublicationInfo {
  InstanceHandle handle = 0;                ///< the matched endpoint's instance handle
  Guid guid{};                              ///< its GUID
  Guid participant_guid{};
  InstanceHandle participant_handle = 0;    ///< its participant, as seen locally
  std::string topic_name;
  std::string type_name;
  std::vector<std::string> partitions;      ///< of its publisher or subscriber
};

/// kOn: the writer's writes wait in its packet until flush(), so several samples for
/// one reader go out in one datagram (Cyclone's write batching, Internal/WriteBatch,
/// for this writer only: every writer is created under one mutex with the flag set to
/// its own choice). kOff: every write is sent at once.
enum class Batching : std::uint8_t { kOff, kOn };

/// Untyped writer operations.
class WriterBase : public Entity {
 public:
  PublicationMatchedStatus publication_matched() const;
  DeadlineMissedStatus offered_deadline_missed() const;
  LivelinessLostStatus liveliness_lost() const;
  /// Instance handles of the matched readers.
  std::vector<InstanceHandle> matched_subscriptions() const;
  /// The matched reader's description, or nullopt if ih is not a matched reader.
  std::optional<PublicationInfo> matched_subscription(InstanceHandle ih) const;
  /// Polls (1 ms) until at least n readers are matched or timeout passes; returns the
  /// last matched count.
  int wait_for_readers(int n, Duration timeout) const;
  /// For MANUAL_BY_* liveliness: asserts this writer is alive.
  ReturnCode assert_liveliness() const noexcept;
  /// Sends what a batching writer (Batching::kOn) has queued (dds_write_flush); a
  /// no-op for the others, whose writes are sent at once.
  void flush() const noexcept;

 protected:
  WriterBase(const Entity& parent, const TopicBase& topic, const Qos& qos, Batching batching);
  /// dds_write / dds_write_ts / dds_unregister_instance of one sample of the topic's type.
  ReturnCode write_raw(const void* sample) const noexcept;
  ReturnCode write_raw(const void* sample, Time source_ts) const noexcept;
  ReturnCode unregister_raw(const void* sample) const noexcept;
};

template <class T>
class Writer : public WriterBase {
 public:
  Writer(const Publisher& publisher, const Topic<T>& topic, const Qos& qos = {},
         Batching batching = Batching::kOff)
      : WriterBase(publisher, topic, qos, batching) {}
  /// Writer in the participant's implicit publisher (default partition).
  Writer(const Participant& participant, const Topic<T>& topic, const Qos& qos = {},
         Batching batching = Batching::kOff)
      : WriterBase(participant, topic, qos, batching) {}

  /// kRetOk, or the error (e.g. kRetTimeout when reliable and blocked).
  ReturnCode write(const T& sample) const noexcept { return write_raw(&sample); }
  /// With an explicit source timestamp [ns].
  ReturnCode write(const T& sample, Time source_ts) const noexcept {
    return write_raw(&sample, source_ts);
  }
  /// Unregisters the sample's instance (readers see kNotAliveNoWriters).
  ReturnCode unregister(const T& sample) const noexcept { return unregister_raw(&sample); }
};


class ReaderBase;

namespace detail {
/// dds_return_loan of n samples lent by reader.
void return_loan(EntityHandle reader, void** ptrs, std::int32_t n) noexcept;
}  // namespace detail

/// Samples on loan from a reader; returns the loan when destroyed. Move-only.
/// Iterate with `for (const auto& [sample, info] : loan)`; check info.valid_data.
template <class T>
class Loan {
 public:
  struct Item {
    const T& sample;
    const SampleInfo& info;
  };
  class iterator {
   public:
    using iterator_category = std::forward_iterator_tag;
    using value_type = Item;
    using difference_type = std::ptrdiff_t;
    iterator(const Loan* l, std::size_t i) : l_(l), i_(i) {}
    Item operator*() const { return {(*l_)[i_], l_->info(i_)}; }
    iterator& operator++() {
      ++i_;
      return *this;
    }
    bool operator==(const iterator& o) const { return i_ == o.i_; }

   private:
    const Loan* l_;
    std::size_t i_;
  };

  Loan(Loan&& o) noexcept
      : reader_(std::move(o.reader_)), ptrs_(o.ptrs_), infos_(o.infos_), rc_(o.rc_) {
    o.rc_ = 0;
  }
  Loan& operator=(Loan&& o) noexcept {
    if (this != &o) {
      release();
      reader_ = std::move(o.reader_);
      ptrs_ = o.ptrs_;
      infos_ = o.infos_;
      rc_ = o.rc_;
      o.rc_ = 0;
    }
    return *this;
  }
  Loan(const Loan&) = delete;
  Loan& operator=(const Loan&) = delete;
  ~Loan() { release(); }

  /// Number of samples (0 on error; see status()).
  std::size_t size() const noexcept { return rc_ > 0 ? static_cast<std::size_t>(rc_) : 0; }
  bool empty() const noexcept { return size() == 0; }
  /// The take/read result: the count, or a negative ReturnCode.
  ReturnCode status() const noexcept { return rc_; }
  const T& operator[](std::size_t i) const noexcept { return *static_cast<const T*>(ptrs_[i]); }
  const SampleInfo& info(std::size_t i) const noexcept { return infos_[i]; }
  iterator begin() const { return {this, 0}; }
  iterator end() const { return {this, size()}; }

 private:
  friend class ReaderBase;
  Loan() = default;
  void release() noexcept {
    if (rc_ > 0 && reader_) detail::return_loan(reader_->get(), ptrs_.data(), rc_);
    rc_ = 0;
  }
  detail::HandlePtr reader_;
  std::array<void*, kMaxBatch> ptrs_{};
  std::array<SampleInfo, kMaxBatch> infos_{};
  ReturnCode rc_ = 0;
};

/// Untyped reader operations.
class ReaderBase : public Entity {
 public:
  SubscriptionMatchedStatus subscription_matched() const;
  LivelinessChangedStatus liveliness_changed() const;
  DeadlineMissedStatus requested_deadline_missed() const;
  SampleLostStatus sample_lost() const;
  /// Instance handles of the matched writers (dds_get_matched_publications).
  std::vector<InstanceHandle> matched_publications() const;
  /// The matched writer's description, or nullopt if ih is not a matched writer.
  std::optional<PublicationInfo> matched_publication(InstanceHandle ih) const;
  /// Polls (1 ms) until at least n writers are matched or timeout passes; returns the
  /// last matched count.
  int wait_for_writers(int n, Duration timeout) const;

 protected:
  ReaderBase(const Entity& parent, const TopicBase& topic, const Qos& qos);
  // Raw take/read into caller buffers; at most kMaxBatch samples.
  ReturnCode take_raw(void* samples, std::size_t size, std::size_t n, SampleInfo* infos,
                      StateMask mask, bool take) const noexcept;
  template <class T>
  Loan<T> loan_raw(std::size_t max, StateMask mask, bool take) const noexcept {
    Loan<T> l;
    l.reader_ = h_;
    l.rc_ = loan_into(l.ptrs_.data(), l.infos_.data(), max, mask, take);
    return l;
  }
  /// The take loop every reader of the project goes through: takes loans of up to
  /// `batch` (<= kMaxBatch) samples of wire type T and calls visit(sample, info) on each
  /// (invalid samples too: check info.valid_data), until a loan comes back short (the
  /// reader is drained: no empty take after it) or a take fails. Returns the number of
  /// samples visited, or the failed take's negative ReturnCode when it failed before any
  /// sample. An exception from visit returns the loan and propagates.
  template <class T, class Visit>
  ReturnCode take_each_of(Visit& visit, StateMask mask, std::size_t batch) const {
    batch = std::clamp<std::size_t>(batch, 1, kMaxBatch);
    ReturnCode total = 0;
    for (;;) {
      const Loan<T> loan = loan_raw<T>(batch, mask, true);
      if (loan.status() < 0) return total > 0 ? total : loan.status();
      for (const auto& [sample, info] : loan) visit(sample, info);
      total += loan.status();
      if (loan.size() < batch) return total;
    }
  }

 private:
  ReturnCode loan_into(void** ptrs, SampleInfo* infos, std::size_t max, StateMask mask,
                       bool take) const noexcept;
};

template <class T>
class Reader : public ReaderBase {
 public:
  Reader(const Subscriber& subscriber, const Topic<T>& topic, const Qos& qos = {})
      : ReaderBase(subscriber, topic, qos) {}
  /// Reader in the participant's implicit subscriber (default partition).
  Reader(const Participant& participant, const Topic<T>& topic, const Qos& qos = {})
      : ReaderBase(participant, topic, qos) {}

  /// Takes up to min(samples.size(), infos.size(), kMaxBatch) samples into the caller's
  /// buffer; returns the count or a negative ReturnCode.
  ReturnCode take(std::span<T> samples, std::span<SampleInfo> infos,
                  StateMask mask = kAnyState) const noexcept {
    return take_raw(samples.data(), sizeof(T), std::min(samples.size(), infos.size()),
                    infos.data(), mask, true);
  }
  /// Like take, but leaves the samples in the reader (marked read).
  ReturnCode read(std::span<T> samples, std::span<SampleInfo> infos,
                  StateMask mask = kAnyState) const noexcept {
    return take_raw(samples.data(), sizeof(T), std::min(samples.size(), infos.size()),
                    infos.data(), mask, false);
  }
  /// Takes up to max (<= kMaxBatch) samples on loan, without copying.
  Loan<T> take_loan(std::size_t max = kMaxBatch, StateMask mask = kAnyState) const noexcept {
    return loan_raw<T>(max, mask, true);
  }
  Loan<T> read_loan(std::size_t max = kMaxBatch, StateMask mask = kAnyState) const noexcept {
    return loan_raw<T>(max, mask, false);
  }
  /// Takes everything the reader holds and calls visit(const T&, const SampleInfo&) on
  /// each sample (ReaderBase::take_each_of: loans of `batch`, stops once drained).
  template <class Visit>
  ReturnCode take_each(Visit&& visit, StateMask mask = kAnyState,
                       std::size_t batch = kTakeBatch) const {
    return take_each_of<T>(visit, mask, batch);
  }
};

/// Triggered by hand (e.g. to wake a waiting loop on shutdown). trigger() takes a lock:
/// call it from a normal thread (a sigwait thread), not from inside a signal handler.
class GuardCondition : public Entity {
 public:
  explicit GuardCondition(const Participant& participant);
  ReturnCode trigger() const noexcept;
  ReturnCode reset() const noexcept;
  bool triggered() const noexcept;
};

/// Triggers while the reader holds samples matching mask (default: not-read samples).
class ReadCondition : public Entity {
 public:
  explicit ReadCondition(const ReaderBase& reader,
                         StateMask mask = kNotReadSample | kAnyViewState | kAnyInstanceState);
};

/// Blocks a thread until one of the attached entities triggers. Attaching a reader or
/// writer itself triggers on its enabled statuses (set_status_mask); attach a
/// ReadCondition to wait for data.
class WaitSet : public Entity {
 public:
  explicit WaitSet(const Participant& participant);
  /// token comes back from wait() when e triggers. Throws on error (setup time).
  void attach(const Entity& e, AttachToken token);
  void detach(const Entity& e);
  /// Waits up to timeout; returns the number of triggered entities (0: timeout) with
  /// their tokens in the first entries of triggered, or a negative ReturnCode.
  ReturnCode wait(std::span<AttachToken> triggered, Duration timeout) const noexcept;
  ReturnCode wait(Duration timeout) const noexcept;
};

/// CLOCK_MONOTONIC now [ns]: the stamp_ns of every message.
std::int64_t monotonic_ns() noexcept;

}  // namespace cefc::dds
