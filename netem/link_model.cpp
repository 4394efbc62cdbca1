#include "netem/link_model.hpp"

#include <algorithm>
#include <cmath>

#include "netem/dist_tables.hpp"

namespace cefc::netem {

namespace {
// The kernel's state numbering (sch_netem.c).
constexpr int kTxInGap = 1, kTxInBurst = 2, kLostInBurst = 3, kLostInGap = 4;
constexpr int kGood = 1, kBad = 2;
}  // namespace

LinkModel::LinkModel(const Spec& spec, std::uint64_t seed, int from, int to)
    : from_(from), to_(to), rng_(link_stream_seed(seed, from, to)) {
  set_spec(spec);
}

void LinkModel::set_spec(const Spec& spec) {
  spec_ = spec;
  table_ = &distribution_table(spec_.distribution);
  reset_state();
}

void LinkModel::reset_state() {
  // init_crandom: last is a fresh random number (here from the seeded stream).
  auto init = [this](CorrelatedRandom& c, std::uint32_t rho) {
    c.rho = rho;
    c.last = rng_.next_u32();
  };
  init(delay_cor_, spec_.delay_corr);
  init(loss_cor_, spec_.loss_corr);
  init(dup_cor_, spec_.dup_corr);
  init(reorder_cor_, spec_.reorder_corr);
  init(corrupt_cor_, spec_.corrupt_corr);
  clg_state_ = spec_.loss_model == LossModel::kGilbertElliott ? kGood : kTxInGap;
  counter_ = 0;
}

Decision LinkModel::decide(double now_s, std::size_t packet_bytes) {
  // A non-finite time is treated as "no time has passed" rather than undefined rounding.
  const std::int64_t now_ns = std::isfinite(now_s) ? std::llround(now_s * 1e9) : last_now_ns_;
  return decide_ns(now_ns, packet_bytes);
}

void LinkModel::prune(std::int64_t now_ns) {
  // A packet whose send time has come has left the queue (netem_dequeue: time <= now).
  while (!queued_.empty() && queued_.top() <= now_ns) queued_.pop();
}

bool LinkModel::loss_four_state() {
  const auto& g = spec_.four_state;
  const std::uint64_t rnd = rng_.next_u32();
  switch (clg_state_) {
    case kTxInGap:
      if (rnd < g.p14) {
        clg_state_ = kLostInGap;
        return true;
      }
      if (rnd < static_cast<std::uint64_t>(g.p13) + g.p14) {
        clg_state_ = kLostInBurst;
        return true;
      }
      return false;
    case kTxInBurst:
      if (rnd < g.p23) {
        clg_state_ = kLostInBurst;
        return true;
      }
      return false;
    case kLostInBurst:
      if (rnd < g.p32) {
        clg_state_ = kTxInBurst;
      } else if (rnd < static_cast<std::uint64_t>(g.p31) + g.p32) {
        clg_state_ = kTxInGap;
      } else {
        return true;
      }
      return false;
    default:  // kLostInGap
      clg_state_ = kTxInGap;
      return false;
  }
}

bool LinkModel::loss_gilbert_elliott() {
  const auto& ge = spec_.gilbert_elliott;
  // The move is drawn first; the loss draw uses the state the packet started in.
  if (clg_state_ == kGood) {
    if (rng_.next_u32() < ge.p) clg_state_ = kBad;
    return rng_.next_u32() < ge.k1;
  }
  if (rng_.next_u32() < ge.r) clg_state_ = kGood;
  return rng_.next_u32() > ge.h;
}

bool LinkModel::loss_event() {
  switch (spec_.loss_model) {
    case LossModel::kRandom:
      return spec_.loss != 0 && spec_.loss >= loss_cor_.next(rng_);
    case LossModel::kFourState:
      return loss_four_state();
    case LossModel::kGilbertElliott:
      return loss_gilbert_elliott();
  }
  return false;
}

std::int64_t LinkModel::tabledist() {
  const std::int64_t mu = spec_.latency_ns;
  const auto sigma = static_cast<std::int32_t>(spec_.jitter_ns);
  if (sigma == 0) return mu;
  const std::uint32_t rnd = delay_cor_.next(rng_);
  if (table_->empty()) {
    const std::uint32_t span = 2U * static_cast<std::uint32_t>(sigma);
    return (static_cast<std::int64_t>(rnd % span) + mu) - sigma;
  }
  const std::int64_t t = (*table_)[rnd % table_->size()];
  // sigma * t / 8192 split as the kernel does, rounding the remainder half away from 0.
  std::int64_t x = (sigma % kDistScale) * t;
  x += x >= 0 ? kDistScale / 2 : -kDistScale / 2;
  return x / kDistScale + (sigma / kDistScale) * t + mu;
}

std::int64_t LinkModel::packet_time_ns(std::size_t len_bytes) const {
  std::int64_t len = static_cast<std::int64_t>(len_bytes) + spec_.packet_overhead;
  if (len < 0) len = 0;
  if (spec_.cell_size != 0) {
    const std::int64_t cs = spec_.cell_size;
    std::int64_t cells = len / cs;
    if (len > cells * cs) ++cells;  // extra cell for the remainder
    len = cells * (cs + spec_.cell_overhead);
  }
  // len * 1e9 / rate in 128 bits: a 64 kB packet times 1e9 would not overflow 64 bits,
  // but a large cell overhead could.
  __extension__ typedef unsigned __int128 U128;
  const U128 num = static_cast<U128>(static_cast<std::uint64_t>(len)) * 1000000000U;
  return static_cast<std::int64_t>(num / spec_.rate_bytes_per_s);
}

void LinkModel::enqueue(std::int64_t now_ns, std::size_t bytes, Delivery d, Decision& out,
                        bool check_limit) {
  if (check_limit && queued_.size() >= spec_.limit) {
    ++counters_.dropped;
    ++counters_.limit_drops;
    return;
  }
  std::int64_t release = now_ns;
  if (spec_.gap == 0 || counter_ < spec_.gap - 1 ||
      spec_.reorder < reorder_cor_.next(rng_)) {
    std::int64_t delay = tabledist();
    std::int64_t t = now_ns;
    if (spec_.rate_bytes_per_s != 0) {
      if (!queued_.empty()) {
        // The last queued packet is the reference point: subtract its time bonus.
        delay -= last_release_ns_ - now_ns;
        delay = std::max<std::int64_t>(0, delay);
        t = last_release_ns_;
      }
      delay += packet_time_ns(bytes);
    }
    release = std::max(now_ns, t + delay);
    ++counter_;
  } else {
    d.reordered = true;
    counter_ = 0;
    ++counters_.reordered;
  }
  d.release_ns = release;
  d.release_s = static_cast<double>(release) * 1e-9;
  d.delay_s = static_cast<double>(release - now_ns) * 1e-9;
  d.delayed = release > now_ns;
  if (d.delayed) ++counters_.delayed;
  if (queued_.empty() || release > last_release_ns_) last_release_ns_ = release;
  queued_.push(release);
  ++counters_.delivered;
  if (d.corrupted) ++counters_.corrupted;
  if (d.ce) ++counters_.ce_marked;
  out.items[out.count++] = d;
}

Decision LinkModel::decide_ns(std::int64_t now_ns, std::size_t packet_bytes) {
  // Time must not run backwards: an earlier now is taken as the latest one seen.
  now_ns = std::max(now_ns, last_now_ns_);
  last_now_ns_ = now_ns;
  prune(now_ns);
  ++counters_.sent;
  Decision out;

  int count = 1;
  if (spec_.duplicate != 0 && spec_.duplicate >= dup_cor_.next(rng_)) ++count;
  Delivery original;
  if (loss_event()) {
    if (spec_.ecn) original.ce = true;
    else --count;
  }
  if (count == 0) {
    ++counters_.dropped;
    return out;
  }
  original.corrupted = spec_.corrupt != 0 && spec_.corrupt >= corrupt_cor_.next(rng_);

  if (queued_.size() >= spec_.limit) {
    // The original and its clone are both dropped.
    if (count > 1) ++counters_.duplicated;
    counters_.dropped += static_cast<std::uint64_t>(count);
    counters_.limit_drops += static_cast<std::uint64_t>(count);
    return out;
  }

  if (count > 1) {
    ++counters_.duplicated;
    // The clone re-enters netem with duplication off (tc_depth > 0): own loss draw...
    Delivery dup;
    dup.duplicated = true;
    bool lost = false;
    if (loss_event()) {
      if (spec_.ecn) dup.ce = true;
      else lost = true;
    }
    if (lost) {
      ++counters_.dropped;
    } else {
      dup.corrupted = spec_.corrupt != 0 && spec_.corrupt >= corrupt_cor_.next(rng_);
      enqueue(now_ns, packet_bytes, dup, out, true);
    }
  }
  // The original's reorder/delay (its limit check was above).
  enqueue(now_ns, packet_bytes, original, out, false);
  return out;
}

}  // namespace cefc::netem
