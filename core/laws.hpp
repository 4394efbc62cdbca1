// The three formation-control laws of Kwon et al. (Appl. Sci. 2024), as pure functions
// of what one robot knows. All vectors are world frame; positions [m], velocities [m/s].
//
//   baseline, eq. (19):  v_i = v_{i-1} + k e_i
//   coupled,  eqs. (9), (12):  E_i = e_i - q e_{i+1}
//                              v_i = (v_{i-1} + q v_{i+1}) / (1 + q) + k E_i     (i < n)
//             eqs. (11), (13): E_n = e_n,  v_n = v_{n-1} + k e_n                 (tail)
//   adaptive, eq. (20):  the coupled law with q_i = k_d |e_{i+1}|
//   meet (docs/long_chains.md): E_i = (F_i - B_i) / 2, F_i = sum_{j=2..i} e_j,
//             B_i = sum_{j>i} e_j, v_i = clamp_{v_track}(c) + k E_i (per axis), with the
//             common velocity c = v_0 + k beta e_1. F, B and c are relayed hop by hop
//             (RobotView::pred_relay, follower_relay); the leader computes c, every robot
//             passes it on unclamped (so a lost c can be predicted from the reference's
//             change, core/neighbours.hpp) and applies the cap itself.
//   meet_delay (docs/long_chains.md, "Under delay"; docs/stability.md): the meet law with
//             its relays telescoped and compensated by their ages. A neighbour j's sample of
//             step t (p_j(t), v_j(t-1), relay of step t-1) is read as j's position at the
//             step of its relay, p_j(t) - dt v_j(t-1), advanced to now over the age + 1
//             steps with the common velocity w(m) = clamp_{v_track}(r(m-1) + u), r robot 0's
//             reference. Then F_i and B_i telescope: each depends on one end robot's
//             position only (p_1 or p_n at the step it entered the sum, advanced by w), and
//             E_i = (F_i - B_i) / 2. The leader relays u = k beta e_1 (not c = v_0 + u: every
//             robot adds r(now-1) itself, so a turn of the reference reaches every robot
//             in the same step), with beta = 1 / (2 + k T), T = (n - 1)(a_f + 1) dt the
//             relay's age along the chain estimated from the age a_f of the follower's
//             sample: the tail's response to the leader's delayed error then cancels
//             (docs/stability.md), whatever the delay. v_i = clamp(r(now-1) + u) + k E_i.
//
// with e_i = p_{i-1} + offset_i - p_i (eq. 7). Where the neighbour velocities come from
// (one step old over a network, or solved at one instant) is the caller's reading; see
// chain_solver.hpp for the exact one.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "core/formation.hpp"
#include "core/reference.hpp"
#include "core/types.hpp"

namespace cefc::core {

enum class LawKind : std::uint8_t { kBaseline, kCoupled, kAdaptive, kMeet, kMeetDelay };

/// Gains of a law. Plain struct; validate() once at the edge.
struct LawParams {
  LawKind kind = LawKind::kCoupled;
  double k = 1.0;   ///< error gain k (baseline: k_x = k_y = k) [1/s], > 0
  double q = 5.0;   ///< constant coupling ratio, eq. (9) [-], > 0 (coupled only)
  double kd = 50.0; ///< adaptive gain, q = k_d |e_{i+1}|, eq. (20) [1/m], > 0 (adaptive only)
  double beta = 1.0;    ///< meet: weight of the leader's error e_1 in c [-], > 0
                        ///< (meet_delay derives its own, meet_delay_beta)
  double vtrack = 0.8;  ///< meet, meet_delay: per-axis cap of the common velocity c [m/s], > 0
  /// meet_delay: beta = 1 / (2 + k T) from the relay's age along the chain (true, the
  /// default), or the fixed `beta` (false; docs/stability.md draws where that fails).
  bool schedule = true;

  /// Throws std::invalid_argument naming the field, the value and the allowed range.
  void validate() const;
};

const char* to_string(LawKind kind);
/// Parses "baseline" | "coupled" | "adaptive" | "meet" | "meet_delay"; throws
/// std::invalid_argument otherwise.
LawKind law_kind_from_string(const char* name);

/// True for the laws that relay chain sums (meet, meet_delay).
inline bool relays(LawKind kind) { return kind == LawKind::kMeet || kind == LawKind::kMeetDelay; }

/// The chain sums of the meet laws that a robot passes to its neighbours (zero for the
/// other laws): c goes down the chain, F down, B up.
struct Relay {
  Vec2 c = Vec2::Zero();  ///< meet: common velocity v_0 + k beta e_1, computed by the leader,
                          ///< before the cap (meet_cap) [m/s]; meet_delay: the leader's
                          ///< u = k beta e_1 alone (each robot adds the reference)
  Vec2 F = Vec2::Zero();  ///< F_i = sum_{j=2..i} e_j [m]
  Vec2 B = Vec2::Zero();  ///< B_i = sum_{j>i} e_j [m]
};

/// What robot i knows at one control step (world frame).
struct RobotView {
  Vec2 p_self = Vec2::Zero();        ///< own position [m]
  Vec2 p_pred = Vec2::Zero();        ///< predecessor (i-1) position [m]
  Vec2 v_pred = Vec2::Zero();        ///< predecessor velocity [m/s]
  Vec2 offset = Vec2::Zero();        ///< own link offset, eq. (6) [m]
  bool has_follower = false;         ///< false: robot i acts as the tail (eq. 13)
  Vec2 p_follower = Vec2::Zero();    ///< follower (i+1) position [m]
  Vec2 v_follower = Vec2::Zero();    ///< follower velocity [m/s]
  Vec2 offset_follower = Vec2::Zero();///< follower's link offset [m]
  // The meet law only:
  bool is_leader = false;            ///< robot 1: computes c from v_pred (robot 0) and e_1
  Relay pred_relay;                  ///< predecessor's relay (its c and F)
  Relay follower_relay;              ///< follower's relay (its B)
  // The meet_delay law only (p_pred, v_pred, p_follower, v_follower as held, not predicted;
  // the leader's p_pred, v_pred: robot 0 at `now`, exactly, from the reference):
  std::int64_t now = 0;              ///< this step
  std::int64_t pred_age = 0;         ///< now - the step of the predecessor's sample (>= 0)
  std::int64_t follower_age = 0;     ///< now - the step of the follower's sample (>= 0)
  int chain_n = 1;                   ///< n, the chain's followers (the leader's beta)
  double period_s = 0.01;            ///< one step [s]
  const ReferenceProfile* reference = nullptr;  ///< robot 0's profile (required)
};

/// The law's result: the unsaturated velocity and its diagnostics.
struct LawOutput {
  Vec2 v = Vec2::Zero();  ///< commanded velocity before saturation [m/s]
  Vec2 e = Vec2::Zero();  ///< own position error e_i, eq. (7) [m]
  Vec2 E = Vec2::Zero();  ///< coupled error E_i, eq. (9) / (11) [m] (baseline: e_i)
  double q = 0.0;         ///< coupling ratio used (0 for the baseline and the tail) [-]
  double V = 0.0;         ///< V_i = 1/2 |E_i|^2 / (1 + q), Theorem 2's eq. (14) [m^2]
                          ///< (meet: 1/2 |e_i|^2)
  Relay relay;            ///< what this robot passes on (meet law only)
};

enum class LawStatus : std::uint8_t { kOk, kNonFiniteInput };

/// Coupling ratio robot i uses, given its follower's error (eqs. 9, 20); 0 at the tail.
inline double coupling_ratio(const LawParams& law, bool has_follower, const Vec2& e_follower) {
  if (!has_follower) return 0.0;
  switch (law.kind) {
    case LawKind::kCoupled: return law.q;
    case LawKind::kAdaptive: return law.kd * e_follower.norm();
    case LawKind::kBaseline:
    case LawKind::kMeet:
    case LawKind::kMeetDelay: break;
  }
  return 0.0;
}

/// The meet law's common velocity as relayed: v_0 + k beta e_1 (not capped).
inline Vec2 meet_common(const LawParams& law, const Vec2& v0, const Vec2& e1) {
  return v0 + law.k * law.beta * e1;
}

/// The common velocity a meet robot applies: c clamped per axis to +-v_track.
inline Vec2 meet_cap(const LawParams& law, const Vec2& c) {
  return {std::clamp(c.x(), -law.vtrack, law.vtrack), std::clamp(c.y(), -law.vtrack, law.vtrack)};
}

/// meet_delay's weight of e_1 for a chain of n whose relays are `age` steps old per
/// hop (plus the step each hop takes): beta = 1 / (2 + k T), T = (n - 1)(age + 1) dt.
/// With law.schedule false: law.beta.
inline double meet_delay_beta(const LawParams& law, int n, std::int64_t age, double dt) {
  if (!law.schedule) return law.beta;
  const double T = static_cast<double>(n - 1) * static_cast<double>(age + 1) * dt;
  return 1.0 / (2.0 + law.k * T);
}

/// The meet_delay step (file comment): fills e, E, v (before saturation), V and the relay.
void meet_delay_law(const LawParams& law, const RobotView& in, LawOutput& out);

/// One robot's control step. Never throws; with a non-finite input it returns
/// kNonFiniteInput and leaves `out` zero, and the caller picks the fallback.
inline LawStatus compute_law(const LawParams& law, const RobotView& in, LawOutput& out) {
  out.e = position_error(in.p_pred, in.offset, in.p_self);
  if (law.kind == LawKind::kMeetDelay) {
    meet_delay_law(law, in, out);
  } else if (law.kind == LawKind::kMeet) {
    Relay& r = out.relay;
    r.c = in.is_leader ? meet_common(law, in.v_pred, out.e) : in.pred_relay.c;
    r.F = in.is_leader ? Vec2::Zero() : Vec2(in.pred_relay.F + out.e);
    r.B = in.has_follower
              ? Vec2(in.follower_relay.B + position_error(in.p_self, in.offset_follower, in.p_follower))
              : Vec2::Zero();
    out.E = 0.5 * (r.F - r.B);
    out.q = 0.0;
    out.v = meet_cap(law, r.c) + law.k * out.E;
    out.V = 0.5 * out.e.squaredNorm();
  } else if (law.kind == LawKind::kBaseline || !in.has_follower) {
    // eq. (19), or the tail eqs. (11), (13): E_n = e_n, v_n = v_{n-1} + k e_n.
    out.E = out.e;
    out.q = 0.0;
    out.v = in.v_pred + law.k * out.e;
    out.V = 0.5 * out.E.squaredNorm();
  } else {
    const Vec2 e_f = position_error(in.p_self, in.offset_follower, in.p_follower);
    const double q = coupling_ratio(law, true, e_f);
    const double inv = 1.0 / (1.0 + q);
    out.q = q;
    out.E = out.e - q * e_f;                                           // eq. (9)
    out.v = (in.v_pred + q * in.v_follower) * inv + law.k * out.E;     // eq. (12)
    out.V = 0.5 * inv * out.E.squaredNorm();                           // eq. (14)
  }
  if (!is_finite(out.v) || !std::isfinite(out.q)) {
    out = LawOutput{};
    return LawStatus::kNonFiniteInput;
  }
  return LawStatus::kOk;
}

}  // namespace cefc::core
