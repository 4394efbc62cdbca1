// Unit tests of core/chain_solver.hpp: the exact reading of eqs. (12)-(13) against a
// hand-solved 2-robot chain, a dense Eigen solve of the same linear system, each
// robot's own law equation (compute_law with the solved neighbour velocities), and the
// baseline in chain order.
#include "core/chain_solver.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "test_chains.hpp"

namespace cefc::core {
namespace {

constexpr double kTol = 1e-12;

LawParams make_law(LawKind kind, double k, double q, double kd) {
  LawParams p;
  p.kind = kind;
  p.k = k;
  p.q = q;
  p.kd = kd;
  return p;
}

std::vector<LawOutput> solve(const LawParams& law, const test::RandomChain& c,
                             LawStatus* status = nullptr) {
  const int n = static_cast<int>(c.p.size()) - 1;
  ChainSolver solver(n);
  std::vector<LawOutput> out(static_cast<size_t>(n) + 1);
  const LawStatus s = solver.solve(law, c.p.data(), c.offsets.data(), c.v0, out.data());
  if (status != nullptr) *status = s;
  return out;
}

// The same linear system written densely, rows from eqs. (12)-(13) with the q each
// robot uses (eq. 9 / 20), v_0 moved to the right-hand side:
//   row i < n:  v_i - v_{i-1} / (1 + q_i) - q_i v_{i+1} / (1 + q_i) = k E_i
//   row n:      v_n - v_{n-1} = k e_n
Eigen::MatrixXd dense_solve(const LawParams& law, const test::RandomChain& c) {
  const int n = static_cast<int>(c.p.size()) - 1;
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n, n), b(n, 2);
  std::vector<Vec2> e(static_cast<size_t>(n) + 2, Vec2::Zero());
  for (int i = 1; i <= n; ++i) {
    const auto u = static_cast<size_t>(i);
    e[u] = position_error(c.p[u - 1], c.offsets[u], c.p[u]);
  }
  for (int i = 1; i <= n; ++i) {
    const auto u = static_cast<size_t>(i);
    const int r = i - 1;
    A(r, r) = 1.0;
    Vec2 rhs;
    double lower = 1.0;
    if (i < n) {
      const double q = law.kind == LawKind::kAdaptive ? law.kd * e[u + 1].norm() : law.q;
      lower = 1.0 / (1.0 + q);
      A(r, r + 1) = -q / (1.0 + q);
      rhs = law.k * (e[u] - q * e[u + 1]);
    } else {
      rhs = law.k * e[u];
    }
    if (i == 1) {
      rhs += lower * c.v0;
    } else {
      A(r, r - 1) = -lower;
    }
    b.row(r) = rhs.transpose();
  }
  return A.partialPivLu().solve(b);
}

TEST(ChainSolver, TwoRobotsByHand) {
  // p_0 = (0, 0), p_1 = (-1, 0): e_1 = (1, 0). Offset_2 = (0, 1), p_2 = (-1, 0.8):
  // e_2 = (-1, 1) - (-1, 0.8) = (0, 0.2). q = 5, k = 1, v_0 = (0.3, 0).
  test::RandomChain c;
  c.p = {Vec2(0.0, 0.0), Vec2(-1.0, 0.0), Vec2(-1.0, 0.8)};
  c.offsets = {Vec2::Zero(), Vec2::Zero(), Vec2(0.0, 1.0)};
  c.v0 = Vec2(0.3, 0.0);
  LawStatus status;
  const auto out = solve(make_law(LawKind::kCoupled, 1.0, 5.0, 50.0), c, &status);
  ASSERT_EQ(status, LawStatus::kOk);
  // With w_i = v_i - v_{i-1}, the rows read w_1 - q w_2 = (1 + q) k E_1 and w_2 = k e_2,
  // so w_1 = k ((1 + q) e_1 - q^2 e_2) = (6, 0) - 25 (0, 0.2) = (6, -5):
  // v_1 = (0.3, 0) + (6, -5) = (6.3, -5), v_2 = v_1 + e_2 = (6.3, -4.8).
  EXPECT_NEAR(out[1].v.x(), 6.3, kTol);
  EXPECT_NEAR(out[1].v.y(), -5.0, kTol);
  EXPECT_NEAR(out[2].v.x(), 6.3, kTol);
  EXPECT_NEAR(out[2].v.y(), -4.8, kTol);
  // Check against eq. (12) itself: E_1 = (1, 0) - 5 (0, 0.2) = (1, -1);
  // (v_0 + 5 v_2) / 6 + E_1 = ((0.3 + 31.5) / 6, -24 / 6) + (1, -1) = (6.3, -5).
  EXPECT_NEAR(out[1].E.x(), 1.0, kTol);
  EXPECT_NEAR(out[1].E.y(), -1.0, kTol);
  EXPECT_EQ(out[1].q, 5.0);
  EXPECT_EQ(out[2].q, 0.0);
}

TEST(ChainSolver, SingleRobotIsTheTail) {
  test::RandomChain c;
  c.p = {Vec2(1.0, 2.0), Vec2(0.0, 0.0)};
  c.offsets = {Vec2::Zero(), Vec2::Zero()};
  c.v0 = Vec2(0.5, -0.5);
  const auto out = solve(make_law(LawKind::kCoupled, 2.0, 5.0, 50.0), c);
  // n = 1: v_1 = v_0 + k e_1 = (0.5, -0.5) + 2 (1, 2) = (2.5, 3.5).
  EXPECT_NEAR(out[1].v.x(), 2.5, kTol);
  EXPECT_NEAR(out[1].v.y(), 3.5, kTol);
}

// Draws the coupling so the system stays well conditioned: the exact solution carries
// q^{n-i+1} e_n (see IllConditionedChainsStayFiniteAndExact), so for long chains the
// comparison with a dense LU is only meaningful for q <= 1.
double draw_q(std::mt19937_64& rng, int n) {
  const double q_hi = n <= 4 ? 20.0 : (n <= 8 ? 5.0 : 1.0);
  return std::uniform_real_distribution<double>(0.05, q_hi)(rng);
}

TEST(ChainSolver, MatchesDenseSolveAndEveryRobotsOwnLaw) {
  std::mt19937_64 rng(7);
  for (const LawKind kind : {LawKind::kCoupled, LawKind::kAdaptive}) {
    for (int n = 1; n <= 50; ++n) {
      for (int rep = 0; rep < 4; ++rep) {
        const auto c = test::random_chain(rng, n);
        const double q = draw_q(rng, n);
        // Adaptive: errors are O(1..10) m, so kd = q / 10 gives q_i of the same order.
        const LawParams law = make_law(kind, std::uniform_real_distribution<double>(0.5, 2.0)(rng),
                                       q, q / 10.0 / (n <= 8 ? 1.0 : 4.0));
        SCOPED_TRACE(std::string(to_string(kind)) + " n " + std::to_string(n) + " q " +
                     std::to_string(q) + " rep " + std::to_string(rep));
        LawStatus status;
        const auto out = solve(law, c, &status);
        ASSERT_EQ(status, LawStatus::kOk);
        const Eigen::MatrixXd v_dense = dense_solve(law, c);
        const double scale = v_dense.cwiseAbs().maxCoeff();
        for (int i = 1; i <= n; ++i) {
          const auto u = static_cast<size_t>(i);
          EXPECT_NEAR(out[u].v.x(), v_dense(i - 1, 0), 1e-10 * scale) << "robot " << i;
          EXPECT_NEAR(out[u].v.y(), v_dense(i - 1, 1), 1e-10 * scale) << "robot " << i;
        }
        // Each robot's own law, eq. (12) / (13), evaluated by compute_law with the solved
        // neighbour velocities, gives back its solved velocity.
        for (int i = 1; i <= n; ++i) {
          const auto u = static_cast<size_t>(i);
          RobotView in = test::view_of(c, i);
          in.v_pred = i == 1 ? c.v0 : out[u - 1].v;
          if (in.has_follower) in.v_follower = out[u + 1].v;
          LawOutput own;
          ASSERT_EQ(compute_law(law, in, own), LawStatus::kOk);
          EXPECT_LE((own.v - out[u].v).norm(), kTol * std::max(1.0, scale)) << "robot " << i;
          EXPECT_NEAR((own.E - out[u].E).norm(), 0.0, kTol * (1.0 + own.E.norm()));
          EXPECT_NEAR(own.q, out[u].q, kTol * (1.0 + own.q));
          // V_i = 1/2 |E_i|^2 / (1 + q_i), eq. (14), as the per-robot law reports it.
          EXPECT_NEAR(out[u].V, 0.5 * out[u].E.squaredNorm() / (1.0 + out[u].q),
                      kTol * (1.0 + out[u].V));
          EXPECT_NEAR(own.V, out[u].V, kTol * (1.0 + own.V));
        }
      }
    }
  }
}

// For q > 1 the exact reading is ill conditioned: with w_i = v_i - v_{i-1} the rows are
// w_i - q w_{i+1} = (1 + q) k E_i, w_n = k e_n, whose solution for constant q is
//   w_i = k ((1 + q) e_i - q^{n-i+1} e_n)   (i < n),   w_n = k e_n.
// The system is non-singular (det = (1 + q)^{-(n-1)}), so the solver must return it.
TEST(ChainSolver, IllConditionedChainsStayFiniteAndExact) {
  std::mt19937_64 rng(11);
  for (const double q : {5.0, 20.0, 50.0}) {
    for (const int n : {8, 12, 20, 40}) {
      SCOPED_TRACE("q " + std::to_string(q) + " n " + std::to_string(n));
      const auto c = test::random_chain(rng, n);
      const double k = 1.5;
      LawStatus status;
      const auto out = solve(make_law(LawKind::kCoupled, k, q, 50.0), c, &status);
      ASSERT_EQ(status, LawStatus::kOk);
      const Vec2 e_n = out[static_cast<size_t>(n)].e;
      Vec2 v = c.v0;
      for (int i = 1; i <= n; ++i) {
        const auto u = static_cast<size_t>(i);
        const Vec2 w = i < n ? Vec2(k * ((1.0 + q) * out[u].e - std::pow(q, n - i + 1) * e_n))
                             : Vec2(k * e_n);
        v += w;
        const double scale = k * std::pow(q, n) * (1.0 + e_n.norm());
        EXPECT_LE((out[u].v - v).norm(), 1e-12 * scale) << "robot " << i;
      }
    }
  }
}

TEST(ChainSolver, BaselineIsEq19InChainOrder) {
  std::mt19937_64 rng(3);
  for (int n = 1; n <= 20; ++n) {
    const auto c = test::random_chain(rng, n);
    const LawParams law = make_law(LawKind::kBaseline, 0.8, 5.0, 50.0);
    const auto out = solve(law, c);
    Vec2 v_prev = c.v0;
    for (int i = 1; i <= n; ++i) {
      const auto u = static_cast<size_t>(i);
      // v_i = v_{i-1} + k e_i, robot by robot from v_0.
      const Vec2 e = position_error(c.p[u - 1], c.offsets[u], c.p[u]);
      const Vec2 v = v_prev + law.k * e;
      EXPECT_NEAR(out[u].v.x(), v.x(), kTol);
      EXPECT_NEAR(out[u].v.y(), v.y(), kTol);
      EXPECT_EQ(out[u].E, out[u].e);
      EXPECT_EQ(out[u].q, 0.0);
      v_prev = v;
    }
  }
}

TEST(ChainSolver, NonFiniteInputZeroesRobots1ToN) {
  std::mt19937_64 rng(5);
  for (const LawKind kind : {LawKind::kBaseline, LawKind::kCoupled, LawKind::kAdaptive}) {
    auto c = test::random_chain(rng, 4);
    c.p[2].y() = std::numeric_limits<double>::quiet_NaN();
    ChainSolver solver(4);
    std::vector<LawOutput> out(5);
    out[0].v = Vec2(7.0, 7.0);  // robot 0's slot is not the solver's
    EXPECT_EQ(solver.solve(make_law(kind, 1.0, 5.0, 50.0), c.p.data(), c.offsets.data(), c.v0,
                           out.data()),
              LawStatus::kNonFiniteInput);
    EXPECT_EQ(out[0].v, Vec2(7.0, 7.0));
    for (size_t i = 1; i <= 4; ++i) {
      EXPECT_EQ(out[i].v, Vec2::Zero());
      EXPECT_EQ(out[i].e, Vec2::Zero());
      EXPECT_EQ(out[i].E, Vec2::Zero());
      EXPECT_EQ(out[i].q, 0.0);
    }
  }
}

// The solver as first written (one pass for e, a backward pass for w, a forward sum,
// a finite check), kept verbatim: the solver's loops were fused and specialised per law
// for speed, and its results must stay the same bit for bit.
LawStatus reference_solve(const LawParams& law, const Vec2* p, const Vec2* offsets,
                          const Vec2& v0, LawOutput* out, int n) {
  std::vector<Vec2> w_(static_cast<size_t>(n) + 1, Vec2::Zero());
  for (int i = 1; i <= n; ++i) out[i].e = position_error(p[i - 1], offsets[i], p[i]);
  if (law.kind == LawKind::kBaseline) {
    Vec2 v_prev = v0;
    for (int i = 1; i <= n; ++i) {
      out[i].E = out[i].e;
      out[i].q = 0.0;
      out[i].V = 0.5 * out[i].E.squaredNorm();
      out[i].v = v_prev + law.k * out[i].e;
      v_prev = out[i].v;
    }
  } else {
    for (int i = n; i >= 1; --i) {
      const bool tail = (i == n);
      const double q = tail ? 0.0 : coupling_ratio(law, true, out[i + 1].e);
      out[i].q = q;
      out[i].E = tail ? out[i].e : Vec2(out[i].e - q * out[i + 1].e);
      out[i].V = 0.5 * (1.0 / (1.0 + q)) * out[i].E.squaredNorm();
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

bool same_bits(const LawOutput& a, const LawOutput& b) {
  const double x[] = {a.v.x(), a.v.y(), a.e.x(), a.e.y(), a.E.x(), a.E.y(), a.q, a.V};
  const double y[] = {b.v.x(), b.v.y(), b.e.x(), b.e.y(), b.E.x(), b.E.y(), b.q, b.V};
  return std::memcmp(x, y, sizeof x) == 0;
}

TEST(ChainSolver, BitIdenticalToTheFirstImplementation) {
  std::mt19937_64 rng(13);
  int nonfinite = 0;
  for (const LawKind kind : {LawKind::kBaseline, LawKind::kCoupled, LawKind::kAdaptive}) {
    for (const int n : {1, 2, 3, 4, 7, 17, 50, 1000}) {
      for (int rep = 0; rep < 6; ++rep) {
        auto c = test::random_chain(rng, n);
        LawParams law = make_law(kind, std::uniform_real_distribution<double>(0.3, 2.0)(rng),
                                 draw_q(rng, std::min(n, 8)), 0.5);
        if (rep == 4) law.kd = 1e307, law.q = 1e307;  // q overflows the chain: non-finite
        if (rep == 5) c.p[static_cast<size_t>(n / 2)].x() = std::numeric_limits<double>::infinity();
        SCOPED_TRACE(std::string(to_string(kind)) + " n " + std::to_string(n) + " rep " +
                     std::to_string(rep));
        const auto m = static_cast<size_t>(n) + 1;
        std::vector<LawOutput> a(m), b(m);
        ChainSolver solver(n);
        const LawStatus sa = solver.solve(law, c.p.data(), c.offsets.data(), c.v0, a.data());
        const LawStatus sb = reference_solve(law, c.p.data(), c.offsets.data(), c.v0, b.data(), n);
        ASSERT_EQ(sa, sb);
        nonfinite += sa != LawStatus::kOk;
        for (size_t i = 1; i < m; ++i) ASSERT_TRUE(same_bits(a[i], b[i])) << "robot " << i;
        // A second solve with the same solver (its scratch reused) gives the same.
        ASSERT_EQ(solver.solve(law, c.p.data(), c.offsets.data(), c.v0, a.data()), sb);
        for (size_t i = 1; i < m; ++i) ASSERT_TRUE(same_bits(a[i], b[i])) << "robot " << i;
      }
    }
  }
  EXPECT_GT(nonfinite, 10);  // the non-finite cases are exercised
}

TEST(ChainSolver, ResizeReusesTheSolver) {
  std::mt19937_64 rng(9);
  ChainSolver solver;
  for (const int n : {3, 10, 2}) {
    solver.resize(n);
    const auto c = test::random_chain(rng, n);
    std::vector<LawOutput> out(static_cast<size_t>(n) + 1);
    const LawParams law = make_law(LawKind::kCoupled, 1.0, 0.7, 50.0);
    ASSERT_EQ(solver.solve(law, c.p.data(), c.offsets.data(), c.v0, out.data()), LawStatus::kOk);
    const Eigen::MatrixXd v_dense = dense_solve(law, c);
    for (int i = 1; i <= n; ++i) {
      EXPECT_NEAR(out[static_cast<size_t>(i)].v.x(), v_dense(i - 1, 0), 1e-10);
    }
  }
}

}  // namespace
}  // namespace cefc::core
