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
//   - otherwise the view uses the PREDICTION of the held sample: with age a = now -
//     received periods without a new sample, p = p_held + v_held * min(a, predict_horizon)
//     * period_s (a = 0, a sample of this period: p_held exactly, no arithmetic), v =
//     v_held. It bridges missing samples, not delay: a delayed sample that arrives every
//     period has a = 0. predict_horizon = 0 switches the prediction off (the held sample
//     as is); beyond the horizon (silent_after > predict_horizon) the prediction of the
//     horizon is held until the neighbour is silent;
//   - silent follower: the robot acts as the chain's tail (eq. 13);
//   - silent predecessor: the robot holds its position and commands zero velocity.
// A neighbour that stops (killed, link cut) is silent at most min(alive_lease,
// silent_after) + 1 periods after its last heartbeat / sample.
// Samples always carry the neighbour's position and applied velocity as published.
#pragma once

#include <algorithm>
#include <cstdint>

#include "core/laws.hpp"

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
};

struct FallbackPolicy {
  /// Periods without a new sample before an alive neighbour is silent.
  std::int64_t silent_after = 50;
  /// Periods without a new sample bridged by the prediction; 0: no prediction.
  std::int64_t predict_horizon = 50;
  /// Periods without a sign of life (heartbeat, liveliness, sample) before the
  /// neighbour is gone (silent at once).
  std::int64_t alive_lease = 10;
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

/// The neighbour's position the view uses at `now` (the file comment's prediction);
/// period_s is the length of one step/period [s].
inline Vec2 predicted_position(const HeldSample& s, std::int64_t now, const FallbackPolicy& pol,
                               double period_s) {
  const std::int64_t age = std::min(now - s.received, pol.predict_horizon);
  if (age <= 0) return s.p;
  return s.p + s.v * (static_cast<double>(age) * period_s);
}

/// Builds robot i's view at step `now` (period_s: one step/period [s], for the
/// prediction). `follower` is nullptr for the chain's last robot. Returns the mode; in
/// kHold the caller commands zero velocity.
inline ViewMode build_view(const Vec2& p_self, const Vec2& offset, const Vec2& offset_follower,
                           const HeldSample& pred, const HeldSample* follower, std::int64_t now,
                           const FallbackPolicy& pol, double period_s, RobotView& view) {
  view.p_self = p_self;
  view.offset = offset;
  view.offset_follower = offset_follower;
  view.p_pred = pred.p;
  view.v_pred = pred.v;
  view.has_follower = false;
  if (is_silent(pred, now, pol)) return ViewMode::kHold;
  view.p_pred = predicted_position(pred, now, pol, period_s);
  if (follower == nullptr) return ViewMode::kNormal;
  if (is_silent(*follower, now, pol)) return ViewMode::kTail;
  view.has_follower = true;
  view.p_follower = predicted_position(*follower, now, pol, period_s);
  view.v_follower = follower->v;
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
