// Lower bounds on the formation completion time, from the initial poses, the links, the
// reference profile and the velocity limit alone (any law, any gains; the completion
// threshold is ignored, i.e. the bounds are for threshold -> 0).
//
// Notation: robot i starts at p_i(0); S_i = sum_{j=2..i} offset_j (S_1 = 0) is robot i's
// place relative to robot 1 in the formed chain; r_i = p_i(0) - S_i. A velocity |v| is
// measured in the saturation's norm: per axis ||v||_inf <= v_max, or ||v||_2 <= v_max. A
// robot that moves at most v_max in that norm reaches a point at distance d (same norm)
// no sooner than d / v_max.
//
// 1. Leader on the reference (T_ref). If robot 1 must be at robot 0's position p_0(t)
//    (the reference, piecewise constant velocity) the formed chain at time T is
//    p_0(T) + S_i, so follower i cannot be in place before
//        T_i = min { T >= 0 : || p_0(T) + S_i - p_i(0) || <= v_max T },
//    and T_ref = max_{i >= 2} T_i. p_0 is piecewise linear: T_i is found by a scan with
//    bisection refinement (to 1e-9 s) over [0, horizon]; empty (never) when no T in the
//    horizon satisfies it (a reference as fast as v_max).
// 2. Chain free to meet (T_free). The formed chain may be anywhere: robot 1 at any c.
//    Follower i needs || c + S_i - p_i(0) || / v_max, robot 1 || c - p_1(0) || / v_max, so
//        T_free = min_c max_{i >= 1} || c - r_i || / v_max,
//    the radius of the smallest ball of the norm that holds every r_i, over v_max:
//    per axis max over x, y of (max_i r_i - min_i r_i) / 2 / v_max (separable); norm the
//    smallest enclosing circle (Welzl, expected O(n)). Robot 1 is included because the
//    formation constrains it relative to the followers. T_free <= T_ref always.
// For n = 1 (no follower) both bounds are 0. Units: seconds; inputs in m, m/s.
#pragma once

#include <optional>
#include <vector>

#include "core/formation.hpp"
#include "core/reference.hpp"
#include "core/saturation.hpp"
#include "core/scenario.hpp"

namespace cefc::core {

struct FormationBounds {
  std::optional<double> leader_on_reference_s;  ///< T_ref; empty: unreachable in the horizon
  double chain_free_s = 0.0;                    ///< T_free
};

/// p0[i], i = 0..n: initial positions (p0[0] = robot 0); offsets[i] from FormationChain.
/// Throws std::invalid_argument when the sizes differ or v_max is not > 0.
FormationBounds formation_bounds(const std::vector<Vec2>& p0, const std::vector<Vec2>& offsets,
                                 const ReferenceProfile& reference, const Limits& limits,
                                 double horizon_s = 1e6);

/// The bounds of a scenario (its robots, formation, reference and limits).
FormationBounds formation_bounds(const Scenario& scenario);

/// formation_time / bound when the run converged and both are finite and the bound > 0;
/// empty otherwise.
std::optional<double> bound_ratio(bool converged, const std::optional<double>& formation_time,
                                  const std::optional<double>& bound);

/// Distance in the saturation's norm (per axis: max(|x|, |y|); norm: Euclidean).
double limit_norm(const Vec2& v, SaturationKind kind);

/// Radius of the smallest enclosing circle of the points (0 for fewer than two).
double enclosing_circle_radius(std::vector<Vec2> points);

}  // namespace cefc::core
