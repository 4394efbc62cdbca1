#include "core/chain_solver.hpp"

namespace cefc::core {

void ChainSolver::resize(int n_robots) {
  n_ = n_robots;
  cprime_.assign(static_cast<size_t>(n_robots) + 1, 0.0);
  dprime_.assign(static_cast<size_t>(n_robots) + 1, Vec2::Zero());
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
    // Forward sweep. For row i: lower a = -1/(1+q_i) (tail: -1), diagonal 1,
    // upper c = -q_i/(1+q_i) (tail: 0), right-hand side k E_i.
    Vec2 d_prev = Vec2::Zero();
    double c_prev = 0.0;
    for (int i = 1; i <= n; ++i) {
      const bool tail = (i == n);
      const double q = tail ? 0.0 : coupling_ratio(law, true, out[i + 1].e);
      out[i].q = q;
      out[i].E = tail ? out[i].e : Vec2(out[i].e - q * out[i + 1].e);
      const double a = tail ? -1.0 : -1.0 / (1.0 + q);
      out[i].V = 0.5 * -a * out[i].E.squaredNorm();  // eq. (14), -a = 1/(1+q)
      const double c = tail ? 0.0 : -q / (1.0 + q);
      Vec2 d = law.k * out[i].E;
      double denom = 1.0;
      if (i == 1) {
        d -= a * v0;  // v_0 is known: move it to the right-hand side
      } else {
        denom = 1.0 - a * c_prev;
        d -= a * d_prev;
      }
      cprime_[i] = c / denom;
      dprime_[i] = d / denom;
      c_prev = cprime_[i];
      d_prev = dprime_[i];
    }
    // Back substitution.
    out[n].v = dprime_[n];
    for (int i = n - 1; i >= 1; --i) out[i].v = dprime_[i] - cprime_[i] * out[i + 1].v;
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
