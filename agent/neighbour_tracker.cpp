#include "agent/neighbour_tracker.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "netem/delivery_queue.hpp"
#include "netem/link_receiver.hpp"
#include "netem/network.hpp"

namespace cefc::agent {

struct NeighbourTracker::Net {
  Net(const netem::NetworkConfig& config, int n) : network(config, n) {}
  netem::Network network;
};

struct NeighbourTracker::SlotNet {
  struct Queued {
    StateSample s;
    std::uint64_t epoch = 0;
  };
  std::unique_ptr<netem::LinkReceiver> rx;  // lockstep
  netem::DeliveryQueue<Queued> queue;       // realtime
};

namespace {

bool finite_state(const StateSample& s) {
  return std::isfinite(s.pose.x) && std::isfinite(s.pose.y) && std::isfinite(s.pose.theta) &&
         core::is_finite(s.v);
}

// Lockstep buffers hold a neighbour's next ticks (it may be one step ahead); reserved so
// the steady state does not allocate.
constexpr std::size_t kPendingReserve = 16;

template <class V>
auto first_at_or_after(V& pending, std::int64_t k) {
  return std::lower_bound(pending.begin(), pending.end(), k,
                          [](const StateSample& a, std::int64_t t) { return a.tick < t; });
}

}  // namespace

StateBounds state_bounds(const core::Scenario& sc) {
  double ref = 0.0;
  for (const auto& seg : sc.reference) ref = std::max({ref, std::abs(seg.v.x()), std::abs(seg.v.y())});
  const double v = std::isfinite(sc.limits.v_max)
                       ? StateBounds::kImplausibleFactor * std::max(sc.limits.v_max, ref)
                       : std::max(StateBounds::kNoLimitCeiling, StateBounds::kImplausibleFactor * ref);
  double extent = 0.0;
  for (const auto& p : sc.robots) extent = std::max({extent, std::abs(p.x), std::abs(p.y)});
  StateBounds b;
  b.speed = v;
  b.position = extent + sc.duration * v;
  return b;
}

bool StateBounds::contains(const StateSample& s) const {
  return std::abs(s.pose.x) <= position && std::abs(s.pose.y) <= position &&
         std::abs(s.v.x()) <= speed && std::abs(s.v.y()) <= speed;
}

NeighbourTracker::NeighbourTracker(const core::Scenario& sc, int self, TimeMode mode,
                                   DiagnosticsSink* sink)
    : self_(self), mode_(mode), fallback_(sc.fallback), bounds_(state_bounds(sc)), sink_(sink) {
  const int n = sc.n();
  if (self < 1 || self > n) {
    throw std::invalid_argument("robot = " + std::to_string(self) + " (must be in [1, " +
                                std::to_string(n) + "], the scenario's followers)");
  }
  pred_.id = self - 1;
  pred_.pending.reserve(kPendingReserve);
  if (self < n) {
    foll_ = std::make_unique<Slot>();
    foll_->id = self + 1;
    foll_->pending.reserve(kPendingReserve);
  }
  if (sc.network.empty()) return;
  if (sc.reading == core::Reading::kExact) {
    throw std::invalid_argument(
        "reading = exact with a network section (the exact reading uses no samples, so "
        "it cannot be impaired; use reading: delayed, or remove network)");
  }
  // Each directed link has its own stream seeded by (seed, from, to): owning only the
  // links into this robot draws exactly the simulator's decisions for them.
  net_ = std::make_unique<Net>(netem::network_config(sc), n);
  for (Slot* nb : {&pred_, foll_.get()}) {
    if (nb == nullptr) continue;
    nb->net = std::make_unique<SlotNet>();
    if (mode_ == TimeMode::kLockstep) {
      nb->net->rx = std::make_unique<netem::LinkReceiver>(net_->network, nb->id, self_, sc.dt);
    }
  }
}

NeighbourTracker::~NeighbourTracker() = default;

NeighbourTracker::Slot* NeighbourTracker::find(int robot_id) {
  if (robot_id == pred_.id) return &pred_;
  if (foll_ && robot_id == foll_->id) return foll_.get();
  return nullptr;
}

const NeighbourTracker::Slot* NeighbourTracker::find(int robot_id) const {
  return const_cast<NeighbourTracker*>(this)->find(robot_id);
}

std::uint64_t NeighbourTracker::pinned_writer(int robot_id) const {
  const Slot* nb = find(robot_id);
  return nb != nullptr && nb->pinned ? nb->writer : 0;
}

Intake NeighbourTracker::on_sample(const StateSample& s, std::int64_t now_period,
                                   double net_now_s) {
  Slot* nb = find(s.robot_id);
  if (nb == nullptr) {
    ++foreign_;
    return Intake::kForeign;
  }
  ++nb->c.received;
  if (s.partition != StateSample::kAnyPartition && s.partition != s.robot_id) {
    ++nb->c.wrong_partition;
    emit({EventKind::kWrongPartition, nb->id, s.partition});
    return Intake::kWrongPartition;
  }
  // Only the pinned writer's samples are used while it is live.
  if (nb->pinned && s.writer != nb->writer) {
    ++nb->c.foreign_writer;
    emit({EventKind::kForeignWriter, nb->id, static_cast<std::int64_t>(s.writer & 0x7fffffffffffffffULL)});
    return Intake::kForeignWriter;
  }
  if (!finite_state(s)) {
    ++nb->c.dropped_nonfinite;
    emit({EventKind::kDroppedNonFinite, nb->id});
    return Intake::kNonFinite;
  }
  if (!bounds_.contains(s)) {
    ++nb->c.implausible;
    emit({EventKind::kImplausible, nb->id, s.tick});
    return Intake::kImplausible;
  }
  // The first good sample pins its writer; after a loss the next one of a writer that
  // announced readiness as the robot is the restart, whose ticks start again: ordering
  // is per writer.
  if (!nb->pinned) {
    const bool restart = nb->ever_pinned && s.writer != nb->writer;  // not the same one back
    if (restart && !s.announced) {
      hold_unjudged(*nb, s.writer, now_period);
      return Intake::kForeignWriter;
    }
    if (s.writer == nb->unjudged_writer) nb->unjudged = 0;  // it announced after all: a restart
    nb->pinned = true;
    nb->writer = s.writer;
    nb->last_tick = -1;
    ++nb->epoch;
    if (restart) {
      ++nb->c.writer_restarts;
      emit({EventKind::kWriterRestart, nb->id});
    }
    nb->ever_pinned = true;
  }
  if (s.tick <= nb->last_tick) {
    ++nb->c.dropped_out_of_order;
    emit({EventKind::kDroppedOutOfOrder, nb->id, s.tick, nb->last_tick});
    return Intake::kOutOfOrder;
  }
  nb->last_tick = s.tick;
  nb->last_rx = now_period;
  nb->doubted = false;
  if (mode_ == TimeMode::kLockstep) {
    nb->last_stamp_ns = s.stamp_ns;
    const auto at = first_at_or_after(nb->pending, s.tick);
    if (at == nb->pending.end() || at->tick != s.tick) nb->pending.insert(at, s);
  } else if (net_) {
    // Through the model at the time the transport handed the sample over.
    nb->net->queue.push(SlotNet::Queued{s, nb->epoch},
                        net_->network.decide(nb->id, self_, net_now_s, netem::kStateSampleBytes));
  } else {
    hold(*nb, s, now_period);
  }
  return Intake::kAccepted;
}

void NeighbourTracker::hold(Slot& nb, const StateSample& s, std::int64_t now_period) {
  const std::int64_t alive = nb.held.alive;
  nb.held = core::HeldSample{s.pose.position(), s.v, s.tick, now_period, alive, s.relay};
  nb.last_stamp_ns = s.stamp_ns;
  if (nb.lost) {
    nb.lost = false;
    emit({EventKind::kWriterBack, nb.id});
  }
}

void NeighbourTracker::mark_lost(Slot& nb, const char* why) {
  nb.pinned = false;  // the next good sample's writer is the restart
  if (nb.lost) return;
  nb.lost = true;
  ++nb.c.writer_losses;
  nb.held.tick = -1;  // silent at once (core::is_silent)
  nb.held_epoch = ++nb.epoch;  // copies still in the network from before are stale
  emit({EventKind::kWriterLost, nb.id, 0, 0, why});
}

void NeighbourTracker::pin_writer(int robot_id, std::uint64_t writer) {
  Slot* nb = find(robot_id);
  if (nb == nullptr || nb->pinned) return;
  nb->pinned = true;
  nb->ever_pinned = true;
  nb->writer = writer;
  nb->last_tick = -1;
  ++nb->epoch;
}

void NeighbourTracker::on_writer_not_alive(int robot_id, std::uint64_t writer, std::int64_t now_period) {
  Slot* nb = find(robot_id);
  if (nb == nullptr || !nb->pinned || (writer != 0 && writer != nb->writer)) return;  // not the pinned one
  if (nb->last_rx != kNever && now_period - nb->last_rx < fallback_.alive_lease - 1) {
    nb->doubted = true;  // its own samples are the test: release() decides
    return;
  }
  mark_lost(*nb, "DDS liveliness lost");
}

void NeighbourTracker::on_writer_lost(int robot_id, const char* why, std::uint64_t writer) {
  Slot* nb = find(robot_id);
  if (nb == nullptr) return;
  if (writer != 0 && nb->pinned && writer != nb->writer) return;  // a forger left
  mark_lost(*nb, why);
}

void NeighbourTracker::count_dropped(Dropped kind, int robot_id, std::int64_t count) {
  Slot* nb = find(robot_id);
  if (kind == Dropped::kForeignPose || count <= 0) return;
  if (nb == nullptr || kind == Dropped::kForeignRobot) {
    foreign_ += count;
    return;
  }
  nb->c.received += count;
  if (kind == Dropped::kWrongPartition) {
    nb->c.wrong_partition += count;
    emit({EventKind::kWrongPartition, nb->id, StateSample::kAnyPartition});
  } else {
    nb->c.foreign_writer += count;
    emit({EventKind::kForeignWriter, nb->id, 0});
  }
}

bool NeighbourTracker::has_tick(std::int64_t k) const {
  const auto has = [k](const Slot& nb) {
    const auto at = first_at_or_after(nb.pending, k);
    return at != nb.pending.end() && at->tick == k;
  };
  return has(pred_) && (!foll_ || has(*foll_));
}

void NeighbourTracker::take_lockstep(std::int64_t k) {
  const auto take = [k](Slot& nb) {
    const auto at = first_at_or_after(nb.pending, k);
    if (at == nb.pending.end() || at->tick != k) return;  // caller broke has_tick(k)
    const core::HeldSample h{at->pose.position(), at->v, k, k, -1, at->relay};
    nb.pending.erase(nb.pending.begin(), at + 1);
    nb.held = nb.net && nb.net->rx ? nb.net->rx->on_step(k, h) : h;
  };
  take(pred_);
  if (foll_) take(*foll_);
}

// A restarted agent's first states may arrive before its readiness announcement: a
// stranger's samples after a loss are counted as foreign only once it stayed
// unannounced for kAnnouncementGracePeriods (or another stranger came).
void NeighbourTracker::hold_unjudged(Slot& nb, std::uint64_t writer, std::int64_t now_period) {
  if (nb.unjudged > 0 && nb.unjudged_writer != writer) judge(nb, kNever);
  if (nb.unjudged == 0) {
    nb.unjudged_writer = writer;
    nb.unjudged_since = now_period;
  }
  ++nb.unjudged;
  judge(nb, now_period);
}

void NeighbourTracker::judge(Slot& nb, std::int64_t now_period) {
  if (nb.unjudged == 0 || (now_period != kNever && now_period - nb.unjudged_since < kAnnouncementGracePeriods)) return;
  nb.c.foreign_writer += nb.unjudged;
  emit({EventKind::kForeignWriter, nb.id, static_cast<std::int64_t>(nb.unjudged_writer & 0x7fffffffffffffffULL)});
  nb.unjudged = 0;
}

void NeighbourTracker::release(std::int64_t now_period, double net_now_s) {
  const auto rel = [&](Slot& nb) {
    judge(nb, now_period);
    // A doubted loss (on_writer_not_alive) is believed once the samples stay away.
    if (nb.doubted && nb.pinned && now_period - nb.last_rx >= fallback_.alive_lease - 1) {
      nb.doubted = false;
      mark_lost(nb, "DDS liveliness lost and no sample of its writer since");
    }
    // Liveness (core/neighbours.hpp): the writer is alive in this period unless DDS
    // reported it lost or the sample-level network cuts the link (netem::is_cut, the
    // lockstep receiver's heartbeat model).
    if (!nb.lost && !(net_ && netem::is_cut(net_->network.spec_at(nb.id, self_, net_now_s)))) {
      nb.held.alive = now_period;
    }
    if (!net_ || nb.net->queue.empty()) return;
    // A late, reordered or duplicate copy of an older tick never replaces a newer one
    // (the lockstep receiver's freshest rule); a copy of an older writer epoch is stale.
    for (SlotNet::Queued& q : nb.net->queue.pop_ready(net_now_s)) {
      const bool newer =
          q.epoch > nb.held_epoch || (q.epoch == nb.held_epoch && q.s.tick > nb.held.tick);
      if (!newer) continue;
      nb.held_epoch = q.epoch;
      hold(nb, q.s, now_period);
    }
  };
  rel(pred_);
  if (foll_) rel(*foll_);
}

void NeighbourTracker::note_ages(std::int64_t now_ns, std::int64_t now_period, std::int64_t period_ns) {
  const auto age = [&](Slot& nb) {
    if (nb.held.tick < 0) return;
    const std::int64_t age_ns = now_ns - nb.last_stamp_ns;
    nb.c.max_age_ns = std::max(nb.c.max_age_ns, age_ns);
    const std::int64_t periods = (std::max<std::int64_t>(age_ns, 0) + period_ns / 2) / period_ns;
    nb.held.origin = now_period - periods;
  };
  age(pred_);
  if (foll_) age(*foll_);
}

bool NeighbourTracker::silent(Role r, std::int64_t now) const {
  return core::is_silent(slot(r).held, now, fallback_);
}

void NeighbourTracker::note_mode(core::ViewMode mode) {
  if (mode == last_mode_) return;
  if (mode == core::ViewMode::kHold) {
    ++pred_.c.stale_events;
    emit({EventKind::kHold, pred_.id});
  } else if (mode == core::ViewMode::kTail) {
    if (foll_) ++foll_->c.stale_events;
    emit({EventKind::kTail, foll_ ? foll_->id : -1});
  } else {
    emit({EventKind::kNormal});
  }
  last_mode_ = mode;
}

void NeighbourTracker::report(Summary& s) const {
  s.foreign_samples = foreign_;
  s.neighbours.clear();
  s.links.clear();
  const auto add = [&](const Slot& nb) {
    NeighbourCounters counted = nb.c;
    counted.foreign_writer += nb.unjudged;  // never announced: foreign
    s.neighbours.push_back({nb.id, counted});
    if (!net_) return;
    const netem::LinkCounters& c = net_->network.link(nb.id, self_).counters();
    LinkReport l{nb.id, self_, LinkCounters{c.sent, c.delivered, c.dropped, c.duplicated, c.reordered, c.delayed},
                 std::nullopt};
    if (mode_ == TimeMode::kRealtime) l.queued_at_exit = nb.net->queue.size();
    s.links.push_back(l);
  };
  add(pred_);
  if (foll_) add(*foll_);
}

}  // namespace cefc::agent
