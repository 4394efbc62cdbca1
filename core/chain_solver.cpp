#include "core/chain_solver.hpp"

namespace cefc::core {

void ChainSolver::resize(int n_robots) {
  n_ = n_robots;
  w_.assign(static_cast<size_t>(n_robots) + 1, Vec2::Zero());
}

LawStatus ChainSolver::solve(const LawParams& law, const Vec2* p, const Vec2* offsets,
                             const Vec2& v0, LawOutput* out) {
  const int n = n_;
  for (int i = 1; i <= n; ++i) out[i].e = position_error(p[i - 1], offsets[i], p[i]);

  if (law.kind == LawKind::kBaseline) {
    Vec2 v_prev = v0;
    for (int i = 1; i <= n; ++i) {  // eq. (19) in chain order
      out[i].E = out[i].e;
      out[i].q = 0.0;
      out[i].V = 0.5 * out[i].E.squaredNorm();
      out[i].v = v_prev + law.k * out[i].e;
      v_prev = out[i].v;
    }
  } else {
    // With w_i = v_i - v_{i-1}, row i < n reads w_i - q_i w_{i+1} = (1 + q_i) k E_i and
    // row n reads w_n = k e_n: one backward pass for w, one forward sum for v. A Thomas
    // sweep on the rows as written loses about q^n * eps of relative accuracy (its pivots
    // 1 - |c'_i| shrink like q^-i) and divides by zero for long chains with q > 1.
    for (int i = n; i >= 1; --i) {
      const bool tail = (i == n);
      const double q = tail ? 0.0 : coupling_ratio(law, true, out[i + 1].e);
      out[i].q = q;
      out[i].E = tail ? out[i].e : Vec2(out[i].e - q * out[i + 1].e);  // eqs. (9), (11)
      out[i].V = 0.5 * (1.0 / (1.0 + q)) * out[i].E.squaredNorm();       // eq. (14)
      w_[i] = tail ? Vec2(law.k * out[i].e) : Vec2((1.0 + q) * law.k * out[i].E + q * w_[i + 1]);
    }
    Vec2 v_prev = v0;
    for (int i = 1; i <= n; ++i) {
      out[i].v = v_prev + w_[i];
      v_prev = out[i].v;
    }
  }
  for (int i = 1; i <= n; ++i) {
    if (!is_finite(out[i].v)) {
      for (int j = 1; j <= n; ++j) out[j] = LawOutput{};
      return LawStatus::kNonFiniteInput;
    }
  }
  return LawStatus::kOk;
}

}  // namespace cefc::core
