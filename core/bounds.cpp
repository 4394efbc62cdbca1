#include "core/bounds.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

namespace cefc::core {
namespace {

// Robot 0's position at time t from the piecewise-constant reference (continuous time).
Vec2 reference_position(const Vec2& p0, const ReferenceProfile& ref, double t) {
  Vec2 p = p0;
  double start = 0.0;
  for (const auto& s : ref.segments()) {
    const double end = std::min(s.until, t);
    if (end > start) p += (end - start) * s.v;
    start = s.until;
    if (start >= t) return p;
  }
  if (t > start && !ref.segments().empty()) p += (t - start) * ref.segments().back().v;
  return p;
}

struct Circle {
  Vec2 c = Vec2::Zero();
  double r = -1.0;
  bool holds(const Vec2& p) const { return (p - c).norm() <= r * (1.0 + 1e-12) + 1e-12; }
};
Circle circle2(const Vec2& a, const Vec2& b) { return {(a + b) / 2.0, (a - b).norm() / 2.0}; }
Circle circle3(const Vec2& a, const Vec2& b, const Vec2& c) {
  const double bx = b.x() - a.x(), by = b.y() - a.y(), cx = c.x() - a.x(), cy = c.y() - a.y();
  const double d = 2.0 * (bx * cy - by * cx);
  if (std::abs(d) < 1e-300) {  // collinear: the widest pair
    Circle best = circle2(a, b);
    for (const Circle& k : {circle2(a, c), circle2(b, c)}) best = k.r > best.r ? k : best;
    return best;
  }
  const double b2 = bx * bx + by * by, c2 = cx * cx + cy * cy;
  const Vec2 u((cy * b2 - by * c2) / d, (bx * c2 - cx * b2) / d);
  return {a + u, u.norm()};
}

}  // namespace

double limit_norm(const Vec2& v, SaturationKind kind) {
  return kind == SaturationKind::kPerAxis ? std::max(std::abs(v.x()), std::abs(v.y())) : v.norm();
}

double enclosing_circle_radius(std::vector<Vec2> pts) {
  if (pts.size() < 2) return 0.0;
  std::mt19937_64 rng(12345);  // Welzl's expected O(n) needs a random order; fixed seed
  std::shuffle(pts.begin(), pts.end(), rng);
  Circle c{pts[0], 0.0};
  for (size_t i = 1; i < pts.size(); ++i) {
    if (c.holds(pts[i])) continue;
    c = {pts[i], 0.0};
    for (size_t j = 0; j < i; ++j) {
      if (c.holds(pts[j])) continue;
      c = circle2(pts[i], pts[j]);
      for (size_t k = 0; k < j; ++k) {
        if (!c.holds(pts[k])) c = circle3(pts[i], pts[j], pts[k]);
      }
    }
  }
  return c.r;
}

FormationBounds formation_bounds(const std::vector<Vec2>& p0, const std::vector<Vec2>& offsets,
                                 const ReferenceProfile& reference, const Limits& limits,
                                 double horizon_s) {
  if (p0.size() != offsets.size() || p0.empty()) {
    throw std::invalid_argument("bounds: positions (" + std::to_string(p0.size()) +
                                ") and offsets (" + std::to_string(offsets.size()) +
                                ") must have the same size n + 1 >= 1");
  }
  if (!(limits.v_max > 0.0)) {
    throw std::invalid_argument("limits.v_max = " + std::to_string(limits.v_max) + " (must be > 0)");
  }
  const int n = static_cast<int>(p0.size()) - 1;
  FormationBounds b;
  if (n < 2) {
    b.leader_on_reference_s = 0.0;
    return b;
  }
  const double vmax = limits.v_max;
  const auto kind = limits.saturation;
  // r_i = p_i(0) - S_i, i = 1..n.
  std::vector<Vec2> r(static_cast<size_t>(n) + 1, Vec2::Zero()), S(r.size(), Vec2::Zero());
  for (int i = 2; i <= n; ++i) S[i] = S[i - 1] + offsets[i];
  for (int i = 1; i <= n; ++i) r[i] = p0[i] - S[i];

  // 2. Chain free to meet.
  if (std::isinf(vmax)) {
    b.chain_free_s = 0.0;
  } else if (kind == SaturationKind::kPerAxis) {
    double lo_x = r[1].x(), hi_x = lo_x, lo_y = r[1].y(), hi_y = lo_y;
    for (int i = 2; i <= n; ++i) {
      lo_x = std::min(lo_x, r[i].x()), hi_x = std::max(hi_x, r[i].x());
      lo_y = std::min(lo_y, r[i].y()), hi_y = std::max(hi_y, r[i].y());
    }
    b.chain_free_s = std::max(hi_x - lo_x, hi_y - lo_y) / 2.0 / vmax;
  } else {
    b.chain_free_s = enclosing_circle_radius({r.begin() + 1, r.end()}) / vmax;
  }

  // 1. Leader on the reference: per follower, the start of the last interval of
  // [0, horizon] on which g_i(T) = ||p_0(T) + S_i - p_i(0)|| - v_max T <= 0. g_i is convex
  // on every segment of the reference (a norm of an affine function minus a linear one),
  // so on a segment [a, c] with g(c) <= 0 the set {g <= 0} is [l, c]: bisect for l.
  std::vector<double> knots{0.0};
  for (const auto& s : reference.segments()) {
    if (s.until > 0.0 && s.until < horizon_s && std::isfinite(s.until)) knots.push_back(s.until);
  }
  knots.push_back(horizon_s);
  double t_ref = 0.0;
  for (int i = 2; i <= n; ++i) {
    const auto g = [&](double t) {
      return limit_norm(reference_position(p0[0], reference, t) + S[i] - p0[i], kind) - vmax * t;
    };
    if (!(g(horizon_s) <= 0.0)) return b;  // unreachable: leader_on_reference_s stays empty
    double ti = 0.0;
    for (size_t j = knots.size() - 1; j >= 1; --j) {
      const double a = knots[j - 1], c = knots[j];
      if (g(a) <= 0.0) continue;  // the interval extends to the previous segment
      double lo = a, hi = c;      // g(lo) > 0 >= g(hi)
      while (hi - lo > 1e-9 * std::max(1.0, hi)) {
        const double mid = 0.5 * (lo + hi);
        (g(mid) <= 0.0 ? hi : lo) = mid;
      }
      ti = hi;
      break;
    }
    t_ref = std::max(t_ref, ti);
  }
  b.leader_on_reference_s = t_ref;
  return b;
}

FormationBounds formation_bounds(const Scenario& sc) {
  const FormationChain chain(sc.n(), sc.formation);
  std::vector<Vec2> p;
  for (const auto& r : sc.robots) p.push_back(r.position());
  return formation_bounds(p, chain.offsets(), ReferenceProfile(sc.reference), sc.limits);
}

std::optional<double> bound_ratio(bool converged, const std::optional<double>& formation_time,
                                  const std::optional<double>& bound) {
  if (!converged || !formation_time || !bound || !std::isfinite(*formation_time) ||
      !std::isfinite(*bound) || !(*bound > 0.0)) {
    return std::nullopt;
  }
  return *formation_time / *bound;
}

}  // namespace cefc::core
