// What a robot does with the neighbour samples it holds: the fallback policy shared by
// the in-process simulator (with a sample-level network) and the DDS agent, so both
// take the same decision from the same samples. It tells a lossy link from a dead
// neighbour (docs/fallback.md):
//
//   - ALIVE: the neighbour's writer was known alive within the last `alive_lease`
//     periods (HeldSample::alive: DDS liveliness in the realtime agent, the modelled
//     heartbeat of netem/link_receiver.hpp in lockstep; an arriving sample also counts);
//   - a neighbour is SILENT when nothing was ever held, when it is not alive (gone), or
//     when no new sample arrived within the last `silent_after` periods although alive;
//   - otherwise the view uses the PREDICTION of the held sample (predict): with age
//     a = min(now - received, predict_horizon) periods without a new sample, the held
//     state of neighbour j (p = p_j(t), v = v_j(t-1), t = its tick) is advanced a periods,
//     p += period_s * v_j(m) for m = t .. t + a - 1, with the velocity model
//       kReference (default): v_j(m) = r(m - j) + (v_held - r(t - 1 - j)), r(m) robot 0's
//         reference velocity at step_time(m, period_s) (0 for m < 0): the neighbour keeps
//         its velocity relative to the reference, whose changes reach robot j of a formed
//         chain j steps late (one step per hop in the delayed reading). Robot 0 (j = 0)
//         is predicted exactly: the same additions its integration does, bit for bit;
//       kConstant, or no reference known: v_j(m) = v_held;
//     the view's velocity is v_j(t + a - 1). a = 0 (a sample of this period): the held
//     sample exactly, no arithmetic. By default (FallbackPolicy::age = kArrival) it
//     bridges missing samples, not delay: a delayed sample that arrives every period has
//     a = 0. With kPublication, a = min(now - t', predict_horizon) and the sums start at
//     t' (t' = HeldSample::origin when known, realtime: the period of the sample's stamp;
//     else its tick, the publication step in the simulator and lockstep): every sample is
//     advanced over the delay it travelled too, which removes the lag v d a delay d puts
//     into each neighbour's position (the coupled law's leader bias q v d). predict_horizon = 0 switches the
//     prediction off; beyond the horizon (silent_after > predict_horizon) the prediction
//     of the horizon is held until the neighbour is silent. The meet law's relay
//     (HeldSample::relay): its common velocity c (relayed before the cap, so it changes
//     by the reference's change) with the same velocity model (kReference:
//     c(t + a - 1) = r(t + a - 1 - j) + (c_held - r(t - 1 - j))), its chain sums F and
//     B as held;
//   - silent follower: the robot acts as the chain's tail (eq. 13);
//   - silent predecessor: the robot holds its position and commands zero velocity.
// A neighbour that stops (killed, link cut) is silent at most min(alive_lease,
// silent_after) + 1 periods after its last heartbeat / sample.
// Samples always carry the neighbour's position, applied velocity and relay as published.
#pragma once

#include <algorithm>
#include <cstdint>

#include "core/laws.hpp"
#include "core/reference.hpp"

namespace cefc::core {

/// A neighbour's state as the receiving robot holds it.
struct HeldSample {
  Vec2 p = Vec2::Zero();        ///< neighbour position when published [m]
  Vec2 v = Vec2::Zero();        ///< neighbour's applied velocity of the step before [m/s]
  std::int64_t tick = -1;       ///< step it was published at; -1: nothing held
  std::int64_t received = -1;   ///< step it arrived at (lockstep) or period index (realtime)
  /// Last step/period the neighbour's writer was known alive (heartbeat, liveliness);
  /// -1: no liveliness information, only the arrival (`received`) counts.
  std::int64_t alive = -1;
  Relay relay{};                ///< the meet law's relay published with it (zero otherwise)
  /// The step/period it was published at in the receiver's counting (realtime: the
  /// period its stamp falls in); -1: `tick` (lockstep and the simulator count alike).
  /// now - origin is the sample's age, which the meet_delay law compensates.
  std::int64_t origin = -1;
};

/// The sample's age at `now` in steps/periods: now - its publication step, in [0, cap].
inline std::int64_t sample_age(const HeldSample& s, std::int64_t now, std::int64_t cap) {
  const std::int64_t a = now - (s.origin >= 0 ? s.origin : s.tick);
  return std::clamp<std::int64_t>(a, 0, cap);
}

/// How a missing sample of an alive neighbour is predicted (file comment).
enum class PredictModel : std::uint8_t { kReference, kConstant };

/// From when the prediction counts a held sample's age (file comment): its arrival, or
/// its publication (HeldSample::origin, else its tick).
enum class PredictAge : std::uint8_t { kArrival, kPublication };

struct FallbackPolicy {
  /// Periods without a new sample before an alive neighbour is silent.
  std::int64_t silent_after = 50;
  /// Periods without a new sample bridged by the prediction; 0: no prediction.
  std::int64_t predict_horizon = 50;
  /// Periods without a sign of life (heartbeat, liveliness, sample) before the
  /// neighbour is gone (silent at once).
  std::int64_t alive_lease = 10;
  /// Velocity model of the prediction.
  PredictModel predict = PredictModel::kReference;
  /// kArrival: the prediction bridges missing samples only; kPublication: it also
  /// advances every sample by the delay it travelled.
  PredictAge age = PredictAge::kArrival;
};

enum class ViewMode : std::uint8_t {
  kNormal,        ///< predecessor and follower (if any) present
  kTail,          ///< follower silent: acting as the tail (eq. 13)
  kHold,          ///< predecessor silent: hold position, command zero
};

/// The last step/period the neighbour was known alive: its heartbeat or its last arrival.
inline std::int64_t last_alive(const HeldSample& s) { return std::max(s.alive, s.received); }

inline bool is_alive(const HeldSample& s, std::int64_t now, const FallbackPolicy& pol) {
  return now - last_alive(s) <= pol.alive_lease;
}

inline bool is_silent(const HeldSample& s, std::int64_t now, const FallbackPolicy& pol) {
  return s.tick < 0 || now - s.received > pol.silent_after || !is_alive(s, now, pol);
}

/// The step a held sample's prediction starts from: its tick (kArrival, and the
/// simulator's and lockstep's publication step), or its origin (realtime: the period of
/// its stamp) when counted from publication.
inline std::int64_t predict_start(const HeldSample& s, const FallbackPolicy& pol) {
  return pol.age == PredictAge::kPublication && s.origin >= 0 ? s.origin : s.tick;
}

/// The periods the prediction advances a held sample by at `now`, in [0, predict_horizon]:
/// since its arrival (kArrival) or since predict_start (kPublication).
inline std::int64_t predict_age(const HeldSample& s, std::int64_t now, const FallbackPolicy& pol) {
  const std::int64_t since = pol.age == PredictAge::kPublication ? predict_start(s, pol) : s.received;
  return std::clamp<std::int64_t>(now - since, 0, pol.predict_horizon);
}

/// The neighbour's position the view uses at `now` with the constant-velocity model
/// (the file comment's prediction); period_s is the length of one step/period [s].
inline Vec2 predicted_position(const HeldSample& s, std::int64_t now, const FallbackPolicy& pol,
                               double period_s) {
  const std::int64_t age = predict_age(s, now, pol);
  if (age <= 0) return s.p;
  return s.p + s.v * (static_cast<double>(age) * period_s);
}

/// A neighbour's predicted position [m], velocity [m/s] and relay (the meet law's).
struct Predicted {
  Vec2 p = Vec2::Zero();
  Vec2 v = Vec2::Zero();
  Relay relay;
};

/// The prediction of neighbour j's held sample at `now` (file comment). `reference`:
/// robot 0's profile, nullptr = unknown (constant velocity).
inline Predicted predict(const HeldSample& s, int j, std::int64_t now, const FallbackPolicy& pol,
                         double period_s, const ReferenceProfile* reference) {
  const std::int64_t age = predict_age(s, now, pol);
  if (age <= 0) return {s.p, s.v, s.relay};
  const std::int64_t t = predict_start(s, pol);
  if (reference == nullptr || pol.predict == PredictModel::kConstant) {
    return {predicted_position(s, now, pol, period_s), s.v, s.relay};
  }
  const auto r = [&](std::int64_t m) {
    return m < 0 ? Vec2(Vec2::Zero()) : reference->velocity(step_time(m, period_s));
  };
  const Vec2 r_held = r(t - 1 - j);
  const Vec2 dev = s.v - r_held;  // robot 0: exactly zero
  Predicted out{s.p, s.v, s.relay};
  for (std::int64_t m = t; m < t + age; ++m) {
    out.v = r(m - j) + dev;
    out.p += period_s * out.v;
  }
  // The meet law's common velocity c is a velocity relayed as v is: the same model.
  out.relay.c = r(t + age - 1 - j) + (s.relay.c - r_held);
  return out;
}

/// What build_view needs to know about the robot: its index i (1..n; i = 1 is the
/// meet law's leader, i -+ 1 the neighbours' hops for the prediction), the step length
/// period_s [s] and robot 0's reference profile (nullptr: unknown).
struct ViewContext {
  int self = 1;
  double period_s = 0.01;
  const ReferenceProfile* reference = nullptr;
  LawKind law = LawKind::kCoupled;  ///< meet_delay: the samples as held, with their ages
  int chain_n = 1;                  ///< n (meet_delay's leader)
};

/// The oldest age meet_delay advances a sample by (steps/periods): 100 s at dt = 10 ms; a
/// stamp further off (a clock that jumped) is read as this old.
constexpr std::int64_t kMaxSampleAge = 10000;

/// meet_delay's view of the held samples (neighbours not silent): each sample as held and
/// its age (core/laws.hpp advances it); robot 0 predicted to `now` exactly from the
/// reference by its age.
inline void age_view(const HeldSample& pred, const HeldSample* follower, std::int64_t now,
                     const FallbackPolicy& pol, const ViewContext& ctx, RobotView& view) {
  const std::int64_t cap = kMaxSampleAge;
  view.now = now;
  view.period_s = ctx.period_s;
  view.reference = ctx.reference;
  view.chain_n = ctx.chain_n;
  view.pred_age = sample_age(pred, now, cap);
  if (ctx.self == 1) {
    HeldSample p0 = pred;
    p0.received = p0.origin >= 0 ? p0.origin : p0.tick;
    FallbackPolicy exact = pol;
    exact.predict = PredictModel::kReference;
    exact.predict_horizon = cap;
    const Predicted pp = predict(p0, 0, now, exact, ctx.period_s, ctx.reference);
    view.p_pred = pp.p;
    view.v_pred = pp.v;
  }
  view.follower_age = follower != nullptr ? sample_age(*follower, now, cap) : 0;
}

/// Builds robot i's view at step `now`. `follower` is nullptr for the chain's last
/// robot. Returns the mode; in kHold the caller commands zero velocity.
inline ViewMode build_view(const Vec2& p_self, const Vec2& offset, const Vec2& offset_follower,
                           const HeldSample& pred, const HeldSample* follower, std::int64_t now,
                           const FallbackPolicy& pol, const ViewContext& ctx, RobotView& view) {
  view.p_self = p_self;
  view.offset = offset;
  view.offset_follower = offset_follower;
  view.p_pred = pred.p;
  view.v_pred = pred.v;
  view.is_leader = ctx.self == 1;
  view.pred_relay = pred.relay;
  view.follower_relay = Relay{};
  view.has_follower = false;
  if (is_silent(pred, now, pol)) return ViewMode::kHold;
  if (ctx.law == LawKind::kMeetDelay) {
    const HeldSample* f = follower != nullptr && !is_silent(*follower, now, pol) ? follower : nullptr;
    age_view(pred, f, now, pol, ctx, view);
    if (follower == nullptr) return ViewMode::kNormal;
    if (f == nullptr) return ViewMode::kTail;
    view.has_follower = true;
    view.p_follower = f->p;
    view.v_follower = f->v;
    view.follower_relay = f->relay;
    return ViewMode::kNormal;
  }
  const Predicted pp = predict(pred, ctx.self - 1, now, pol, ctx.period_s, ctx.reference);
  view.p_pred = pp.p;
  view.v_pred = pp.v;
  view.pred_relay = pp.relay;
  if (follower == nullptr) return ViewMode::kNormal;
  if (is_silent(*follower, now, pol)) return ViewMode::kTail;
  const Predicted pf = predict(*follower, ctx.self + 1, now, pol, ctx.period_s, ctx.reference);
  view.has_follower = true;
  view.p_follower = pf.p;
  view.v_follower = pf.v;
  view.follower_relay = pf.relay;
  return ViewMode::kNormal;
}

/// One robot's whole control step with the fallback: the law (or zero in kHold), then
/// the caller saturates. Returns the law status (kOk in kHold).
inline LawStatus control_step(const LawParams& law, ViewMode mode, const RobotView& view,
                              LawOutput& out) {
  if (mode == ViewMode::kHold) {
    out = LawOutput{};  // e is only meaningful once a predecessor sample was ever held
    return LawStatus::kOk;
  }
  return compute_law(law, view, out);
}

}  // namespace cefc::core
