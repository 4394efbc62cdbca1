// Admission: which samples may enter a reader's history at all, decided on Cyclone's
// receive path before a sample is stored (a topic filter, dds_set_topic_filter_extended;
// Cyclone evaluates it before it makes an instance for a new key and before the
// resource limits). So a sample for a robot id the reader has no business with costs no
// instance and no memory (300 000 forged keys once grew an agent to 310 MB), and a flood
// from a second writer of a pinned robot cannot push the pinned writer's samples out of a
// keep-last history (the reader would see the robot fall silent and re-pin the flood).
//
// Rule, per sample (its key id and its writer's publication handle):
//   1. id not one of the reader's ids                 -> dropped, counted (foreign_ids)
//   2. id has a pinned writer and this is another one -> dropped, counted per (writer,
//      id) (take_drops; the caller classifies each writer: its partition says whether it
//      spoke for another robot or was a second writer of this one)
//   3. otherwise                                      -> admitted (the caller's own checks
//      follow when it takes the sample).
// Invalid samples (dispose, unregister) carry no data and are not filtered by Cyclone.
//
//   Admission gate({1, 3});                       // robot ids the reader may see
//   StateTopic topic(participant);                // the reader's own topic entity
//   gate.attach(topic, state_key());              // before the reader is created
//   StateReader reader(sub, topic, qos);
//   gate.pin(1, writer);  ...  for (auto d : gate.take_drops()) classify(d);
//
// The gate must outlive the reader (Cyclone calls it until the reader is deleted); a
// topic with a gate must have no writer (Cyclone would filter the writes too). Thread
// safety: admit() runs on Cyclone's receive threads under the reader's lock, the rest on
// the caller's; one mutex of its own, under which nothing calls DDS.
#pragma once

#include <cstdint>
#include <mutex>
#include <vector>

#include "dds/types.hpp"

namespace cefc::dds {

class TopicBase;

/// The key id of one sample of a topic's wire type (idl/keys.hpp supplies one per
/// type), -1 when the key is no id at all.
using KeyOf = int (*)(const void* sample) noexcept;

class Admission {
 public:
  /// Different writers whose drops are counted apart; the others share the entry of
  /// writer 0.
  static constexpr std::size_t kMaxDropWriters = 16;

  /// ids: the key ids the reader may see. Throws std::invalid_argument for a negative id.
  explicit Admission(std::vector<int> ids);
  Admission(const Admission&) = delete;
  Admission& operator=(const Admission&) = delete;

  /// Makes this gate `topic`'s filter, reading each sample's key with `key`. Call before
  /// the reader is created on `topic`; once per gate. Throws std::runtime_error when
  /// Cyclone refuses.
  void attach(const TopicBase& topic, KeyOf key);

  /// From now on only `writer`'s samples of `id` are admitted (0: any writer's).
  void pin(int id, InstanceHandle writer);
  void unpin(int id) { pin(id, 0); }
  InstanceHandle pinned(int id) const;
  const std::vector<int>& ids() const { return ids_; }

  /// The rule above; counts what it drops.
  bool admit(int id, InstanceHandle writer) noexcept;
  /// The filter Cyclone calls: admit(key(sample), writer).
  bool admit_sample(const void* sample, InstanceHandle writer) noexcept;

  struct Drop {
    InstanceHandle writer = 0;  ///< 0: one of the writers beyond kMaxDropWriters
    int id = -1;
    std::int64_t count = 0;
  };
  /// Rule-2 drops since the last call, per (writer, id).
  std::vector<Drop> take_drops();
  /// Rule-1 drops since the last call.
  std::int64_t take_foreign_ids();

 private:
  mutable std::mutex mu_;
  std::vector<int> ids_;
  std::vector<InstanceHandle> pin_;  // [index of the id in ids_]
  std::vector<Drop> drops_;          // since the last take_drops
  std::vector<InstanceHandle> drop_writers_;  // the writers counted apart, <= kMaxDropWriters
  std::int64_t foreign_ids_ = 0;
  KeyOf key_ = nullptr;
};

/// gate.attach(topic, key), then `topic`: a reader's own topic in its initializer,
///   reader_(sub_, gated(gate_, topic_, state_key()), qos)   (gate_, topic_ declared first)
template <class TopicT>
TopicT& gated(Admission& gate, TopicT& topic, KeyOf key) {
  gate.attach(topic, key);
  return topic;
}

}  // namespace cefc::dds
