// Sample-level delivery: a per-link queue of samples ordered by release time, used by the
// in-process simulator and by each DDS agent's receive path. Two clocks, one per queue:
//  - seconds (realtime mode): push(sample, decision), pop_ready(now_s);
//  - steps (lockstep mode): push_step(sample, decision, k, dt), pop_ready_step(k).
//
// The lockstep rule, shared by sim and agent through delay_steps(): a sample published
// at step k with impairment delay d [s] is first usable at step
//   k + delay_steps(d, dt),  delay_steps(d, dt) = max(0, ceil(d / dt - 1e-9)),
// i.e. at the first step boundary at or after its arrival time (a sample that arrives
// between two steps is read at the next one; d = 0 is read in the same step; the 1e-9
// guards an exact multiple such as 40 ms / 20 ms against rounding up to 3 steps).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <utility>
#include <vector>

#include "netem/link_model.hpp"
#include "netem/network.hpp"

namespace cefc::netem {

/// Whole control steps of a delay: max(0, ceil(delay_s / dt - 1e-9)). dt > 0.
inline std::int64_t delay_steps(double delay_s, double dt) {
  const double s = std::ceil(delay_s / dt - 1e-9);
  return s > 0.0 ? static_cast<std::int64_t>(s) : 0;
}

template <class T>
class DeliveryQueue {
 public:
  struct Item {
    T sample;
    double release_s = 0.0;
    std::int64_t release_step = 0;  ///< 0 for every item of a seconds-clock queue
    std::uint64_t seq = 0;          ///< push order, breaks ties
    bool reordered = false;
    bool duplicated = false;
  };

  /// Seconds clock: enqueues every copy of `decision` (none when dropped).
  void push(const T& sample, const Decision& decision) {
    use_clock(Clock::kSeconds);
    for (const Delivery& d : decision) add(sample, d, 0);
  }
  /// Seconds clock: applies `model` at now_s and enqueues. Returns the decision.
  Decision push(LinkModel& model, const T& sample, double now_s, std::size_t bytes) {
    const Decision d = model.decide(now_s, bytes);
    push(sample, d);
    return d;
  }

  /// Steps clock: `decision` was taken at step k (now = k dt); each copy is released at
  /// step k + delay_steps(copy.delay_s, dt).
  void push_step(const T& sample, const Decision& decision, std::int64_t k, double dt) {
    use_clock(Clock::kSteps);
    for (const Delivery& d : decision) add(sample, d, k + delay_steps(d.delay_s, dt));
  }
  /// Steps clock: applies `model` at t = k dt and enqueues. Returns the decision.
  Decision push_step(LinkModel& model, const T& sample, std::int64_t k, double dt,
                     std::size_t bytes) {
    const Decision d = model.decide(static_cast<double>(k) * dt, bytes);
    push_step(sample, d, k, dt);
    return d;
  }

  /// Seconds clock: the samples with release_s <= now_s, in release order.
  std::vector<T> pop_ready(double now_s) {
    return pop_while([now_s](const Item& it) { return it.release_s <= now_s; });
  }
  /// Steps clock: the samples with release_step <= k, in release order (step, then
  /// release time, then push order).
  std::vector<T> pop_ready_step(std::int64_t k) {
    return pop_while([k](const Item& it) { return it.release_step <= k; });
  }

  std::size_t size() const { return heap_.size(); }
  bool empty() const { return heap_.empty(); }
  /// The next item to be released (queue not empty).
  const Item& top() const { return heap_.front(); }

 private:
  enum class Clock { kUnset, kSeconds, kSteps };
  struct Later {
    bool operator()(const Item& a, const Item& b) const {
      if (a.release_step != b.release_step) return a.release_step > b.release_step;
      if (a.release_s != b.release_s) return a.release_s > b.release_s;
      return a.seq > b.seq;
    }
  };

  void use_clock(Clock c) {
    if (clock_ == Clock::kUnset) clock_ = c;
    if (clock_ != c) throw std::logic_error("DeliveryQueue: seconds and steps clocks mixed");
  }

  void add(const T& sample, const Delivery& d, std::int64_t step) {
    heap_.push_back(Item{sample, d.release_s, step, seq_++, d.reordered, d.duplicated});
    std::push_heap(heap_.begin(), heap_.end(), Later{});
  }

  template <class Ready>
  std::vector<T> pop_while(Ready ready) {
    std::vector<T> out;
    while (!heap_.empty() && ready(heap_.front())) {
      std::pop_heap(heap_.begin(), heap_.end(), Later{});
      out.push_back(std::move(heap_.back().sample));
      heap_.pop_back();
    }
    return out;
  }

  std::vector<Item> heap_;
  std::uint64_t seq_ = 0;
  Clock clock_ = Clock::kUnset;
};

/// The lockstep reading of one directed link, shared by sim and agent so that both hold
/// the same sample at every step: at step k the sender's sample (published at k) goes
/// through the network at t_k = k dt, then every copy released by step k is taken and the
/// receiver keeps the freshest by publication step (a late, reordered or duplicate copy
/// of an older step never replaces a newer one). Nothing held yet: std::nullopt.
template <class T>
class LockstepReceiver {
 public:
  LockstepReceiver(int from, int to) : from_(from), to_(to) {}

  /// One call per step k (k increasing) with the sample published at k.
  const std::optional<T>& step(Network& net, std::int64_t k, double dt, const T& published,
                               std::size_t bytes) {
    const Decision d = net.decide(from_, to_, static_cast<double>(k) * dt, bytes);
    queue_.push_step(Stamped{k, published}, d, k, dt);
    for (Stamped& s : queue_.pop_ready_step(k)) {
      if (s.k > held_k_) {
        held_k_ = s.k;
        held_ = std::move(s.sample);
      }
    }
    return held_;
  }

  /// Publication step of the held sample, -1 when none.
  std::int64_t held_step() const { return held_k_; }
  const std::optional<T>& held() const { return held_; }

 private:
  struct Stamped {
    std::int64_t k;
    T sample;
  };
  int from_, to_;
  DeliveryQueue<Stamped> queue_;
  std::optional<T> held_;
  std::int64_t held_k_ = -1;
};

}  // namespace cefc::netem
