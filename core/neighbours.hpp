// What a robot does with the neighbour samples it holds: the fallback policy shared by
// the in-process simulator (with a sample-level network) and the DDS agent, so both
// take the same decision from the same samples.
//
//   - a neighbour is SILENT when no new sample from it arrived within the last
//     `silent_after` control periods (or it never sent one);
//   - silent follower: the robot acts as the chain's tail (eq. 13);
//   - silent predecessor: the robot holds its position and commands zero velocity.
// Samples always carry the neighbour's position and applied velocity as published.
#pragma once

#include <cstdint>

#include "core/laws.hpp"

namespace cefc::core {

/// A neighbour's state as the receiving robot holds it.
struct HeldSample {
  Vec2 p = Vec2::Zero();        ///< neighbour position when published [m]
  Vec2 v = Vec2::Zero();        ///< neighbour's applied velocity of the step before [m/s]
  std::int64_t tick = -1;       ///< step it was published at; -1: nothing held
  std::int64_t received = -1;   ///< step it arrived at (lockstep) or period index (realtime)
};

struct FallbackPolicy {
  std::int64_t silent_after = 3;  ///< periods without a new sample before a neighbour is silent
};

enum class ViewMode : std::uint8_t {
  kNormal,        ///< predecessor and follower (if any) present
  kTail,          ///< follower silent: acting as the tail (eq. 13)
  kHold,          ///< predecessor silent: hold position, command zero
};

inline bool is_silent(const HeldSample& s, std::int64_t now, const FallbackPolicy& pol) {
  return s.tick < 0 || now - s.received > pol.silent_after;
}

/// Builds robot i's view at step `now`. `follower` is nullptr for the chain's last
/// robot. Returns the mode; in kHold the caller commands zero velocity.
inline ViewMode build_view(const Vec2& p_self, const Vec2& offset, const Vec2& offset_follower,
                           const HeldSample& pred, const HeldSample* follower, std::int64_t now,
                           const FallbackPolicy& pol, RobotView& view) {
  view.p_self = p_self;
  view.offset = offset;
  view.offset_follower = offset_follower;
  view.p_pred = pred.p;
  view.v_pred = pred.v;
  view.has_follower = false;
  if (is_silent(pred, now, pol)) return ViewMode::kHold;
  if (follower == nullptr) return ViewMode::kNormal;
  if (is_silent(*follower, now, pol)) return ViewMode::kTail;
  view.has_follower = true;
  view.p_follower = follower->p;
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
