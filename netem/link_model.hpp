// The impairment of one directed link, with the semantics of the kernel's
// net/sched/sch_netem.c netem_enqueue(), per packet, in this order:
//   1. duplicate (correlated draw) and loss (random / 4-state / Gilbert-Elliott):
//      copies = 1 + dup - loss; 0 copies = dropped (a packet both duplicated and lost is
//      sent once). With `ecn` a loss marks the packet (flag ce) instead.
//   2. corrupt (correlated draw; only a flag here, the payload is not touched)
//   3. queue limit: packets still queued (release time > now) >= limit -> drop (both
//      copies when duplicated)
//   4. the duplicate re-enters with duplication off: its own loss, corrupt, limit,
//      reorder and delay draws (before the original's reorder/delay, as the kernel)
//   5. reorder or delay: normal delay if gap == 0, or counter < gap-1, or the correlated
//      draw > reorder; otherwise sent at once and counter = 0. Delay =
//      tabledist(mu, sigma): uniform (rnd % 2sigma) + mu - sigma without a table, else
//      mu + sigma * table[rnd % 4096] / 8192 with the kernel's rounding.
//      With `rate`: send = max(now + delay, last queued packet's send) + transmit time,
//      transmit = (len + overhead, in cells of cell_size + cell_overhead) * 1e9 / rate.
// Time is integer nanoseconds inside, as in the kernel. Every draw comes from one
// xoshiro256** stream per link (the kernel has one prandom state per qdisc), with its
// own correlation state for delay, loss, duplicate, reorder and corrupt.
//
// Where this differs from the kernel (see netem/README.md): a negative delay is released
// at `now` (the kernel keeps the negative send time, which only changes the order among
// packets that are all already due); the 4-state model's sums p13+p14 and p31+p32 are
// not wrapped at 32 bits; the initial correlation state comes from the seeded stream, not
// from the kernel's entropy pool.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <queue>
#include <vector>

#include "netem/random.hpp"
#include "netem/spec.hpp"

namespace cefc::netem {

/// One copy of a packet that will be delivered.
struct Delivery {
  std::int64_t release_ns = 0;  ///< absolute release time [ns], >= now
  double release_s = 0.0;       ///< the same [s]
  double delay_s = 0.0;         ///< release - now [s], >= 0
  bool delayed = false;         ///< release > now
  bool reordered = false;       ///< sent at once by the reorder rule
  bool duplicated = false;      ///< this is the duplicate copy
  bool corrupted = false;       ///< the corrupt draw fired
  bool ce = false;              ///< lost but ECN-marked instead of dropped (`ecn`)
};

/// The fate of one offered packet: 0 deliveries = dropped, 1, or 2 (with a duplicate).
/// Deliveries are listed in the order the kernel would enqueue them (duplicate first).
struct Decision {
  std::array<Delivery, 2> items{};
  std::size_t count = 0;
  bool dropped() const { return count == 0; }
  std::size_t size() const { return count; }
  const Delivery& operator[](std::size_t i) const { return items[i]; }
  const Delivery* begin() const { return items.data(); }
  const Delivery* end() const { return items.data() + count; }
};

/// Per-link counters. delivered = sent + duplicated - dropped.
struct LinkCounters {
  std::uint64_t sent = 0;         ///< packets offered (decide calls)
  std::uint64_t delivered = 0;    ///< copies that will be released
  std::uint64_t dropped = 0;      ///< copies lost (loss or queue limit)
  std::uint64_t limit_drops = 0;  ///< of which by the queue limit
  std::uint64_t duplicated = 0;   ///< extra copies created
  std::uint64_t reordered = 0;    ///< copies sent at once by the reorder rule
  std::uint64_t delayed = 0;      ///< copies released after now
  std::uint64_t corrupted = 0;
  std::uint64_t ce_marked = 0;
};

class LinkModel {
 public:
  /// The stream is derived from (seed, from, to): same arguments, same decisions.
  LinkModel(const Spec& spec, std::uint64_t seed, int from, int to);

  /// Decides the fate of a packet of `packet_bytes` offered at `now_s` [s]. Time should
  /// be non-decreasing; an earlier (or non-finite) time is taken as the latest seen.
  /// Never throws.
  Decision decide(double now_s, std::size_t packet_bytes);
  /// The same with integer nanoseconds.
  Decision decide_ns(std::int64_t now_ns, std::size_t packet_bytes);

  /// Switches to another spec like `tc qdisc change`: keeps the stream, the queued
  /// packets and the counters; resets the reorder counter, the loss model's state and
  /// the correlation state (as netem_change does).
  void set_spec(const Spec& spec);

  const Spec& spec() const { return spec_; }
  const LinkCounters& counters() const { return counters_; }
  int from() const { return from_; }
  int to() const { return to_; }

 private:
  bool loss_event();
  bool loss_four_state();
  bool loss_gilbert_elliott();
  std::int64_t tabledist();
  std::int64_t packet_time_ns(std::size_t len) const;
  void prune(std::int64_t now_ns);
  /// The queue-limit check and reorder/delay of one copy (steps 3 and 5).
  void enqueue(std::int64_t now_ns, std::size_t bytes, Delivery d, Decision& out,
               bool check_limit);
  void reset_state();

  Spec spec_;
  const std::vector<std::int16_t>* table_ = nullptr;
  int from_ = 0, to_ = 0;
  Xoshiro256ss rng_;
  CorrelatedRandom delay_cor_, loss_cor_, dup_cor_, reorder_cor_, corrupt_cor_;
  int clg_state_ = 1;
  std::uint32_t counter_ = 0;
  std::priority_queue<std::int64_t, std::vector<std::int64_t>, std::greater<>> queued_;
  std::int64_t last_release_ns_ = 0;  // max release among queued packets (if any)
  std::int64_t last_now_ns_ = INT64_MIN;
  LinkCounters counters_;
};

}  // namespace cefc::netem
