// The chain-wide "exact" reading of the coupled law: at one instant, with every
// position known, eqs. (12)-(13) for all robots form a tridiagonal linear system in
// the velocities v_1..v_n (v_0 = the reference velocity is known):
//
//   -a_i v_{i-1} + v_i - b_i v_{i+1} = k E_i,  a_i = 1/(1+q_i), b_i = q_i/(1+q_i)  (i < n)
//   -v_{n-1} + v_n = k e_n                                                        (i = n)
//
// solved in O(n) in the velocity differences w_i = v_i - v_{i-1}, in which the system is
// upper bidiagonal (w_i - q_i w_{i+1} = (1 + q_i) k E_i, w_n = k e_n): non-singular, no
// division, relative accuracy ~eps even where the solution grows like q^n (q > 1).
// The baseline's exact reading is eq. (19) in chain order.
#pragma once

#include "core/laws.hpp"

namespace cefc::core {

class ChainSolver {
 public:
  explicit ChainSolver(int n_robots = 0) { resize(n_robots); }
  void resize(int n_robots);

  /// p[0..n] positions (p[0] = robot 0), offsets[0..n] from FormationChain, v0 the
  /// reference velocity. Writes out[1..n] (out[0] untouched): velocity before
  /// saturation, e, E, q. Returns kNonFiniteInput (outputs zeroed) on bad input.
  LawStatus solve(const LawParams& law, const Vec2* p, const Vec2* offsets, const Vec2& v0,
                  LawOutput* out);

 private:
  int n_ = 0;
};

}  // namespace cefc::core
