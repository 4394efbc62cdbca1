// cefc::fleet::FollowerController: one robot's coupled-error formation law as a library,
// for a fleet manager that owns its own messaging, localisation and drive stack (the
// PX4 pattern: the daemon owns messages, parameters and the loop; the law is a library).
//
// Per control step k of robot i the caller
//   1. hands over the newest neighbour samples it holds, as core::HeldSample
//      (position p_j(k) and applied velocity v_j(k-1) of robot i-1 and, unless i is the
//      chain's last robot, of robot i+1; `tick` the step they were published at,
//      `received` the step they arrived at);
//   2. calls update(p_self, k) with its own position p_i(k) [m, world frame];
//   3. drives the robot with the returned world-frame velocity v_i(k) [m/s] and
//      publishes (p_i(k+1), v_i(k)) to its neighbours.
// update() is core::build_view + core::control_step + core::saturate, the arithmetic
// of cefc-agent and sim::Simulator: with samples of the current step it gives their
// rows bit for bit. Fallback (core/neighbours.hpp): a neighbour without a new sample for
// fallback.silent_after steps is silent; silent follower -> act as the tail (eq. 13),
// silent predecessor -> hold (zero velocity). A non-finite input gives status
// kNonFiniteInput and zero velocity; the caller decides what to do and warns.
// No DDS, no logging, no files: links cefc_core only.
#pragma once

#include <cstdint>

#include "core/laws.hpp"
#include "core/neighbours.hpp"
#include "core/saturation.hpp"

namespace cefc::fleet {

/// Plain configuration of one robot's controller; validate() once at the edge.
struct FollowerConfig {
  core::LawParams law;                          ///< baseline (eq. 19), coupled (eqs. 9-13), adaptive (eq. 20)
  core::Limits limits;                          ///< saturation of the commanded velocity
  core::FallbackPolicy fallback;                ///< silent-neighbour rule
  core::Vec2 offset = core::Vec2::Zero();       ///< own link offset L_i (cos psi_i, sin psi_i), eq. (6) [m]
  bool has_follower = true;                     ///< false for the chain's last robot
  core::Vec2 offset_follower = core::Vec2::Zero();///< follower's link offset [m]; used if has_follower
  /// Throws std::invalid_argument naming the field, the value and the allowed range.
  void validate() const;
};

/// What update() returns.
struct FollowerCommand {
  core::Vec2 v_world = core::Vec2::Zero();  ///< velocity to apply, after saturation [m/s]
  core::LawOutput law;                      ///< e_i, E_i, q_i, V_i of this step, unsaturated v
  core::ViewMode mode = core::ViewMode::kNormal;
  core::LawStatus status = core::LawStatus::kOk;
};

class FollowerController {
 public:
  /// Validates the config (throws std::invalid_argument).
  explicit FollowerController(const FollowerConfig& config);

  /// Newest sample of robot i-1 / i+1 (a sample with an older tick than the held one is
  /// ignored: out-of-order delivery never moves the view backwards).
  void on_predecessor(const core::HeldSample& s) { keep_newest(pred_, s); }
  void on_follower(const core::HeldSample& s) { keep_newest(follower_, s); }

  /// One control step at step (or period) index `now`. Never throws.
  FollowerCommand update(const core::Vec2& p_self, std::int64_t now) const;

  const FollowerConfig& config() const { return cfg_; }

 private:
  static void keep_newest(core::HeldSample& held, const core::HeldSample& s) {
    if (s.tick >= held.tick) held = s;
  }
  FollowerConfig cfg_;
  core::HeldSample pred_;
  core::HeldSample follower_;
};

}  // namespace cefc::fleet
