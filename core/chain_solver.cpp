#include "core/chain_solver.hpp"

namespace cefc::core {
namespace {

// Every operation below is the one of the first implementation (a pass for e, a
// backward pass for w, a forward sum, a finite check; tests/unit/core/chain_solver_test
// keeps it and compares bit for bit), with the passes fused and the law's constants
// hoisted; w is kept in out[i].v until the forward sum replaces it by v.

template <LawKind K>
LawStatus solve_coupled(const LawParams& law, const Vec2* p, const Vec2* offsets, const Vec2& v0,
                        LawOutput* out, int n) {
  const double k = law.k, q_const = law.q, kd = law.kd;
  // The tail, eqs. (11), (13): q = 0, E = e, V = 0.5 (1 / (1 + 0)) |E|^2, w = k e.
  Vec2 e_next = position_error(p[n - 1], offsets[n], p[n]);
  Vec2 w_next = k * e_next;
  {
    LawOutput& o = out[n];
    o.e = e_next;
    o.q = 0.0;
    o.E = e_next;
    o.V = 0.5 * (1.0 / (1.0 + 0.0)) * e_next.squaredNorm();
    o.v = w_next;
  }
  const double inv_const = 1.0 / (1.0 + q_const);
  const double half_inv_const = 0.5 * inv_const;
  const double qk_const = (1.0 + q_const) * k;
  for (int i = n - 1; i >= 1; --i) {
    const Vec2 e = position_error(p[i - 1], offsets[i], p[i]);
    double q, half_inv, qk;
    if constexpr (K == LawKind::kCoupled) {
      q = q_const;
      half_inv = half_inv_const;
      qk = qk_const;
    } else {  // coupling_ratio, eq. (20)
      q = kd * e_next.norm();
      half_inv = 0.5 * (1.0 / (1.0 + q));
      qk = (1.0 + q) * k;
    }
    LawOutput& o = out[i];
    o.e = e;
    o.q = q;
    o.E = e - q * e_next;                      // eq. (9)
    o.V = half_inv * o.E.squaredNorm();        // eq. (14)
    const Vec2 w = qk * o.E + q * w_next;      // w_i - q w_{i+1} = (1 + q) k E_i
    o.v = w;
    e_next = e;
    w_next = w;
  }
  Vec2 v_prev = v0;
  bool finite = true;
  for (int i = 1; i <= n; ++i) {
    const Vec2 v = v_prev + out[i].v;  // out[i].v holds w_i
    out[i].v = v;
    finite &= is_finite(v);
    v_prev = v;
  }
  return finite ? LawStatus::kOk : LawStatus::kNonFiniteInput;
}

LawStatus solve_baseline(const LawParams& law, const Vec2* p, const Vec2* offsets, const Vec2& v0,
                         LawOutput* out, int n) {
  const double k = law.k;
  Vec2 v_prev = v0;
  bool finite = true;
  for (int i = 1; i <= n; ++i) {  // eq. (19) in chain order
    LawOutput& o = out[i];
    o.e = position_error(p[i - 1], offsets[i], p[i]);
    o.E = o.e;
    o.q = 0.0;
    o.V = 0.5 * o.E.squaredNorm();
    o.v = v_prev + k * o.e;
    finite &= is_finite(o.v);
    v_prev = o.v;
  }
  return finite ? LawStatus::kOk : LawStatus::kNonFiniteInput;
}

// The meet law at one instant (docs/long_chains.md): no algebraic loop, the exact chain
// sums F_i, B_i and c from v0 = reference(t_k); the same arithmetic as compute_law's.
LawStatus solve_meet(const LawParams& law, const Vec2* p, const Vec2* offsets, const Vec2& v0,
                     LawOutput* out, int n) {
  for (int i = 1; i <= n; ++i) out[i].e = position_error(p[i - 1], offsets[i], p[i]);
  const Vec2 c = meet_common(law, v0, out[1].e);  // relayed as is, applied capped
  const Vec2 c_cap = meet_cap(law, c);
  Vec2 F = Vec2::Zero();
  for (int i = 1; i <= n; ++i) {
    if (i > 1) F = F + out[i].e;
    out[i].relay.c = c;
    out[i].relay.F = F;
  }
  Vec2 B = Vec2::Zero();
  bool finite = true;
  for (int i = n; i >= 1; --i) {
    LawOutput& o = out[i];
    o.relay.B = B;
    o.E = 0.5 * (o.relay.F - B);
    o.q = 0.0;
    o.v = c_cap + law.k * o.E;
    o.V = 0.5 * o.e.squaredNorm();
    finite &= is_finite(o.v);
    B = B + o.e;
  }
  return finite ? LawStatus::kOk : LawStatus::kNonFiniteInput;
}

}  // namespace

void ChainSolver::resize(int n_robots) { n_ = n_robots; }

LawStatus ChainSolver::solve(const LawParams& law, const Vec2* p, const Vec2* offsets,
                             const Vec2& v0, LawOutput* out) {
  const int n = n_;
  if (n < 1) return LawStatus::kOk;
  // With w_i = v_i - v_{i-1}, row i < n reads w_i - q_i w_{i+1} = (1 + q_i) k E_i and
  // row n reads w_n = k e_n: one backward pass for w, one forward sum for v. A Thomas
  // sweep on the rows as written loses about q^n * eps of relative accuracy (its pivots
  // 1 - |c'_i| shrink like q^-i) and divides by zero for long chains with q > 1.
  LawStatus s = LawStatus::kOk;
  switch (law.kind) {
    case LawKind::kBaseline: s = solve_baseline(law, p, offsets, v0, out, n); break;
    case LawKind::kCoupled: s = solve_coupled<LawKind::kCoupled>(law, p, offsets, v0, out, n); break;
    case LawKind::kAdaptive: s = solve_coupled<LawKind::kAdaptive>(law, p, offsets, v0, out, n); break;
    case LawKind::kMeet: s = solve_meet(law, p, offsets, v0, out, n); break;
    case LawKind::kMeetDelay: {
      // At one instant no relay is old: T = 0, beta = 1/2 (meet_delay_beta), the meet law's sums.
      LawParams meet = law;
      meet.kind = LawKind::kMeet;
      meet.beta = meet_delay_beta(law, 1, 0, 1.0);
      s = solve_meet(meet, p, offsets, v0, out, n);
      break;
    }
  }
  if (s != LawStatus::kOk) {
    for (int j = 1; j <= n; ++j) out[j] = LawOutput{};
  }
  return s;
}

}  // namespace cefc::core
