// Theorem 2 as a property of the exact reading (chain_solver.hpp): constant q, no
// saturation, p_i(k+1) = p_i(k) + dt v_i(k). Since e_i(k+1) = e_i(k) + dt (v_{i-1} - v_i)
// and every robot satisfies its own law at step k,
//   E_i(k+1) = (1 - (1 + q) k dt) E_i(k)   (i < n),   E_n(k+1) = (1 - k dt) E_n(k),
// so V of eq. (14) never grows and E, e (= Q^{-1} E, Theorem 1) go to zero.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "core/chain_solver.hpp"
#include "core/metrics.hpp"
#include "test_chains.hpp"

namespace cefc::core {
namespace {

struct Draw {
  int n;
  double q, k;
};

// n in 2..8, q in [0.5, 20], k in [0.5, 2]. The leader's transient excursion is about
// q^{n-1} |e_n(0)| (it carries the q^{n-i+1} e_n term of the exact solution), and
// positions of that size cannot resolve 1e-6 in double; q^{n-1} <= 1e6 keeps it
// below ~1e7 m, where one ulp is 2e-9 m.
Draw draw(std::mt19937_64& rng) {
  std::uniform_int_distribution<int> u_n(2, 8);
  std::uniform_real_distribution<double> u_q(0.5, 20.0), u_k(0.5, 2.0);
  Draw d{};
  do {
    d.n = u_n(rng);
    d.q = u_q(rng);
  } while (std::pow(d.q, d.n - 1) > 1e6);
  d.k = u_k(rng);
  return d;
}

TEST(Theorem2, ExactReadingVDecreasesAndErrorsVanish) {
  std::mt19937_64 rng(2024);
  constexpr double kDt = 1e-3;
  for (int trial = 0; trial < 100; ++trial) {
    const Draw d = draw(rng);
    auto c = test::random_chain(rng, d.n);
    SCOPED_TRACE("trial " + std::to_string(trial) + " n " + std::to_string(d.n) + " q " +
                 std::to_string(d.q) + " k " + std::to_string(d.k));
    LawParams law;
    law.kind = LawKind::kCoupled;
    law.q = d.q;
    law.k = d.k;
    ChainSolver solver(d.n);
    const auto N = static_cast<size_t>(d.n);
    std::vector<LawOutput> out(N + 1);

    ASSERT_EQ(solver.solve(law, c.p.data(), c.offsets.data(), c.v0, out.data()), LawStatus::kOk);
    std::vector<Vec2> E0(N + 1);
    double E0_max = 0.0;
    for (size_t i = 1; i <= N; ++i) {
      E0[i] = out[i].E;
      E0_max = std::max(E0_max, E0[i].norm());
    }
    // The slowest mode decays as (1 - k dt)^k ~ exp(-k t); e_1 carries q^{n-1} E_n.
    const double amplification = std::pow(d.q, d.n - 1) + 1.0;
    const double duration = std::log(amplification * (1.0 + E0_max) / 1e-7) / d.k;
    const auto steps = static_cast<std::int64_t>(std::ceil(duration / kDt));

    const double rho = 1.0 - (1.0 + d.q) * d.k * kDt;  // per-step factor of E_i, i < n
    const double rho_tail = 1.0 - d.k * kDt;           // per-step factor of E_n
    double V_prev = lyapunov_V(out.data(), d.n);
    const double V0 = V_prev;
    // Positions of size P_max carry a rounding error of eps P_max, and E_i is a
    // difference of positions with weights up to 1 + q: below that floor a relative
    // check cannot hold, so the closed form gets an absolute floor of 1e3 times it.
    constexpr double kEps = std::numeric_limits<double>::epsilon();
    double worst_increase = -1.0, P_max = 0.0;
    for (std::int64_t step = 0; step < steps; ++step) {
      c.p[0] += kDt * c.v0;
      for (size_t i = 1; i <= N; ++i) c.p[i] += kDt * out[i].v;
      ASSERT_EQ(solver.solve(law, c.p.data(), c.offsets.data(), c.v0, out.data()),
                LawStatus::kOk);
      const double V = lyapunov_V(out.data(), d.n);
      for (size_t i = 0; i <= N; ++i) P_max = std::max(P_max, c.p[i].cwiseAbs().maxCoeff());
      worst_increase = std::max(worst_increase, (V - V_prev) / V0);
      V_prev = V;
      for (size_t i = 1; i <= N; ++i) {
        const double decay = std::pow(i < N ? rho : rho_tail, static_cast<double>(step + 1));
        const Vec2 predicted = decay * E0[i];
        // E_i(k) = (1 - (1 + q) k dt)^k E_i(0), E_n(k) = (1 - k dt)^k E_n(0): 1e-9 relative.
        const double rounding_floor = 1e3 * (1.0 + d.q) * kEps * P_max;
        ASSERT_LE((out[i].E - predicted).norm(), 1e-9 * predicted.norm() + rounding_floor)
            << "robot " << i << " step " << step + 1 << " |predicted| " << predicted.norm();
      }
    }
    // V never grows: (V(k+1) - V(k)) / V(0) stays at rounding level.
    EXPECT_LE(worst_increase, 1e-12);
    double E_end = 0.0, e_end = 0.0;
    for (size_t i = 1; i <= N; ++i) {
      E_end = std::max(E_end, out[i].E.norm());
      e_end = std::max(e_end, out[i].e.norm());
    }
    EXPECT_LT(E_end, 1e-6);
    EXPECT_LT(e_end, 1e-6);
  }
}

}  // namespace
}  // namespace cefc::core
