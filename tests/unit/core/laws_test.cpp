// Unit tests of core/laws.hpp: eqs. (7), (9), (12), (13), (19), (20) against
// hand-checked numbers, Theorem 1 (E = Q e) against an Eigen-built Q, the
// non-finite-input contract, and the parameter checks.
#include "core/laws.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "test_chains.hpp"

namespace cefc::core {
namespace {

constexpr double kTol = 1e-12;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

LawParams coupled(double k, double q) {
  LawParams p;
  p.kind = LawKind::kCoupled;
  p.k = k;
  p.q = q;
  return p;
}

// The robot of the hand examples: predecessor at the origin with zero offset (robot 1,
// the leader), own position (-1, 0.5), follower at (-2, 1) with offset (0, 1).
RobotView hand_view() {
  RobotView in;
  in.p_pred = Vec2(0.0, 0.0);
  in.offset = Vec2(0.0, 0.0);
  in.p_self = Vec2(-1.0, 0.5);
  in.v_pred = Vec2(0.3, 0.0);
  in.has_follower = true;
  in.p_follower = Vec2(-2.0, 1.0);
  in.offset_follower = Vec2(0.0, 1.0);
  in.v_follower = Vec2(0.6, -0.6);
  return in;
}

void expect_vec(const Vec2& actual, double x, double y, double tol = kTol) {
  EXPECT_NEAR(actual.x(), x, tol);
  EXPECT_NEAR(actual.y(), y, tol);
}

void expect_zero_output(const LawOutput& out) {
  EXPECT_EQ(out.v, Vec2::Zero());
  EXPECT_EQ(out.e, Vec2::Zero());
  EXPECT_EQ(out.E, Vec2::Zero());
  EXPECT_EQ(out.q, 0.0);
  EXPECT_EQ(out.V, 0.0);
}

TEST(PositionError, Eq7IsPredecessorPlusOffsetMinusSelf) {
  // e = p_pred + offset - p_self = (1, 2) + (0, 1) - (0.5, 2.5) = (0.5, 0.5).
  expect_vec(position_error(Vec2(1.0, 2.0), Vec2(0.0, 1.0), Vec2(0.5, 2.5)), 0.5, 0.5);
}

TEST(PositionError, Eq6DesiredPositionFromLinkOffset) {
  // Link L = 2, psi = pi/6: offset = (2 cos 30deg, 2 sin 30deg) = (sqrt(3), 1).
  // Predecessor at (1, 1), robot at the desired point (1 + sqrt(3), 2): e = 0.
  const Link link{2.0, std::numbers::pi / 6.0};
  expect_vec(link.offset(), std::sqrt(3.0), 1.0);
  expect_vec(position_error(Vec2(1.0, 1.0), link.offset(), Vec2(1.0 + std::sqrt(3.0), 2.0)), 0.0,
             0.0);
}

TEST(CoupledLaw, Eq9CoupledErrorAndEq12Velocity) {
  LawOutput out;
  ASSERT_EQ(compute_law(coupled(2.0, 5.0), hand_view(), out), LawStatus::kOk);
  // e_1 = (0, 0) + (0, 0) - (-1, 0.5) = (1, -0.5).
  expect_vec(out.e, 1.0, -0.5);
  // e_2 = p_1 + offset_2 - p_2 = (-1, 0.5) + (0, 1) - (-2, 1) = (1, 0.5);
  // E_1 = e_1 - q e_2 = (1 - 5, -0.5 - 2.5) = (-4, -3).
  expect_vec(out.E, -4.0, -3.0);
  EXPECT_EQ(out.q, 5.0);
  // X = (0.3 + 5 * 0.6) / 6 = 0.55, Y = (0 + 5 * -0.6) / 6 = -0.5;
  // v = (0.55 + 2 * -4, -0.5 + 2 * -3) = (-7.45, -6.5).
  expect_vec(out.v, -7.45, -6.5);
  // V_1 = 1/2 |E_1|^2 / (1 + q) = 0.5 * 25 / 6, eq. (14).
  EXPECT_NEAR(out.V, 12.5 / 6.0, kTol);
}

TEST(CoupledLaw, Eq13TailUsesOnlyThePredecessor) {
  RobotView in = hand_view();
  in.has_follower = false;
  LawOutput out;
  ASSERT_EQ(compute_law(coupled(2.0, 5.0), in, out), LawStatus::kOk);
  // Tail: E_n = e_n = (1, -0.5), q = 0, v = v_pred + k e = (0.3 + 2, 0 - 1) = (2.3, -1).
  expect_vec(out.e, 1.0, -0.5);
  expect_vec(out.E, 1.0, -0.5);
  EXPECT_EQ(out.q, 0.0);
  expect_vec(out.v, 2.3, -1.0);
  // V_n = 1/2 |e_n|^2 = 0.5 * 1.25 (q = 0 at the tail).
  EXPECT_NEAR(out.V, 0.625, kTol);
}

TEST(BaselineLaw, Eq19IgnoresTheFollower) {
  LawParams law;
  law.kind = LawKind::kBaseline;
  law.k = 2.0;
  LawOutput out;
  ASSERT_EQ(compute_law(law, hand_view(), out), LawStatus::kOk);
  // v = v_pred + k e = (0.3, 0) + 2 (1, -0.5) = (2.3, -1); E reported as e, q = 0.
  expect_vec(out.v, 2.3, -1.0);
  expect_vec(out.E, 1.0, -0.5);
  EXPECT_EQ(out.q, 0.0);
}

TEST(AdaptiveLaw, Eq20CouplingIsKdTimesFollowerDistance) {
  LawParams law;
  law.kind = LawKind::kAdaptive;
  law.kd = 50.0;
  // |e_{i+1}| = |(0.03, 0.04)| = 0.05, q = 50 * 0.05 = 2.5.
  EXPECT_NEAR(coupling_ratio(law, true, Vec2(0.03, 0.04)), 2.5, kTol);
  // The tail has no follower: q = 0.
  EXPECT_EQ(coupling_ratio(law, false, Vec2(0.03, 0.04)), 0.0);
  // Constant coupling and baseline do not look at the error.
  EXPECT_EQ(coupling_ratio(coupled(1.0, 5.0), true, Vec2(0.03, 0.04)), 5.0);
  law.kind = LawKind::kBaseline;
  EXPECT_EQ(coupling_ratio(law, true, Vec2(0.03, 0.04)), 0.0);
}

TEST(AdaptiveLaw, Eq20InsideEq12) {
  LawParams law;
  law.kind = LawKind::kAdaptive;
  law.k = 1.0;
  law.kd = 50.0;
  RobotView in;
  in.p_pred = Vec2(1.0, 0.0);
  in.p_self = Vec2(0.0, 0.0);
  in.v_pred = Vec2(0.7, 0.0);
  in.has_follower = true;
  in.p_follower = Vec2(-0.03, -0.04);
  in.v_follower = Vec2(0.0, 0.7);
  LawOutput out;
  ASSERT_EQ(compute_law(law, in, out), LawStatus::kOk);
  // e_i = (1, 0); e_{i+1} = (0, 0) - (-0.03, -0.04) = (0.03, 0.04), q = 50 * 0.05 = 2.5.
  EXPECT_NEAR(out.q, 2.5, kTol);
  // E = (1 - 2.5 * 0.03, 0 - 2.5 * 0.04) = (0.925, -0.1).
  expect_vec(out.E, 0.925, -0.1);
  // X = 0.7 / 3.5 = 0.2, Y = 2.5 * 0.7 / 3.5 = 0.5; v = (0.2 + 0.925, 0.5 - 0.1).
  expect_vec(out.v, 1.125, 0.4);
}

TEST(AdaptiveLaw, FollowerInPlaceGivesTheBaselineStep) {
  LawParams law;
  law.kind = LawKind::kAdaptive;
  law.k = 2.0;
  RobotView in = hand_view();
  in.p_follower = in.p_self + in.offset_follower;  // e_{i+1} = 0, so q = 0
  LawOutput out;
  ASSERT_EQ(compute_law(law, in, out), LawStatus::kOk);
  // q = 0: v = v_pred + k e = (0.3 + 2, -1) whatever the follower's velocity.
  EXPECT_EQ(out.q, 0.0);
  expect_vec(out.v, 2.3, -1.0);
}

TEST(ComputeLaw, NonFiniteInputIsRejectedWithZeroedOutput) {
  struct Case {
    const char* name;
    LawKind kind;
    void (*spoil)(RobotView&);
  };
  const std::vector<Case> cases = {
      {"p_self NaN", LawKind::kCoupled, [](RobotView& v) { v.p_self.x() = kNaN; }},
      {"p_pred inf", LawKind::kBaseline, [](RobotView& v) { v.p_pred.y() = kInf; }},
      {"v_pred NaN", LawKind::kCoupled, [](RobotView& v) { v.v_pred.x() = kNaN; }},
      {"offset NaN", LawKind::kAdaptive, [](RobotView& v) { v.offset.y() = kNaN; }},
      {"v_follower inf", LawKind::kCoupled, [](RobotView& v) { v.v_follower.x() = kInf; }},
      {"p_follower NaN", LawKind::kAdaptive, [](RobotView& v) { v.p_follower.x() = kNaN; }},
      {"p_follower inf", LawKind::kAdaptive, [](RobotView& v) { v.p_follower.y() = -kInf; }},
      {"offset_follower NaN", LawKind::kCoupled,
       [](RobotView& v) { v.offset_follower.x() = kNaN; }},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.name);
    LawParams law = coupled(2.0, 5.0);
    law.kind = c.kind;
    RobotView in = hand_view();
    c.spoil(in);
    LawOutput out;
    out.v = Vec2(9.0, 9.0);  // stale content must be overwritten
    out.q = 9.0;
    EXPECT_EQ(compute_law(law, in, out), LawStatus::kNonFiniteInput);
    expect_zero_output(out);
  }
}

// Theorem 1: the coupled errors of the chain are E = Q e with Q upper bidiagonal,
// 1 on the diagonal and -q_i on the super-diagonal (row n: E_n = e_n).
TEST(Theorem1, CoupledErrorIsQTimesErrorForEveryRobot) {
  std::mt19937_64 rng(20240611);
  for (const LawKind kind : {LawKind::kCoupled, LawKind::kAdaptive}) {
    for (int trial = 0; trial < 40; ++trial) {
      const int n = 1 + trial % 12;
      const auto c = test::random_chain(rng, n);
      LawParams law = coupled(1.3, 0.5 + 0.4 * trial);
      law.kind = kind;
      law.kd = 3.0;
      SCOPED_TRACE("kind " + std::string(to_string(kind)) + " n " + std::to_string(n));

      std::vector<LawOutput> out(static_cast<size_t>(n) + 1);
      for (int i = 1; i <= n; ++i) {
        const auto u = static_cast<size_t>(i);
        ASSERT_EQ(compute_law(law, test::view_of(c, i), out[u]), LawStatus::kOk);
      }

      // e from eq. (7) and Q from the q each robot used (constant: all equal to law.q).
      Eigen::MatrixXd e(n, 2), Q = Eigen::MatrixXd::Identity(n, n);
      for (int i = 1; i <= n; ++i) {
        const auto u = static_cast<size_t>(i);
        e.row(i - 1) = position_error(c.p[u - 1], c.offsets[u], c.p[u]).transpose();
        if (i < n) {
          const double q_expected =
              kind == LawKind::kCoupled
                  ? law.q
                  : law.kd * position_error(c.p[u], c.offsets[u + 1], c.p[u + 1]).norm();
          EXPECT_NEAR(out[u].q, q_expected, kTol * (1.0 + q_expected));
          Q(i - 1, i) = -out[u].q;
        } else {
          EXPECT_EQ(out[u].q, 0.0);
        }
      }
      const Eigen::MatrixXd E_expected = Q * e;
      for (int i = 1; i <= n; ++i) {
        const auto u = static_cast<size_t>(i);
        const double scale = 1.0 + E_expected.row(i - 1).norm();
        EXPECT_NEAR(out[u].E.x(), E_expected(i - 1, 0), kTol * scale) << "robot " << i;
        EXPECT_NEAR(out[u].E.y(), E_expected(i - 1, 1), kTol * scale) << "robot " << i;
        EXPECT_NEAR(out[u].e.x(), e(i - 1, 0), kTol) << "robot " << i;
        EXPECT_NEAR(out[u].e.y(), e(i - 1, 1), kTol) << "robot " << i;
      }

      // Q is invertible: det Q = product of the diagonal = 1, and Q^{-1} is the upper
      // triangle with (Q^{-1})_{ij} = prod_{m=i}^{j-1} q_m, so E = 0 <=> e = 0.
      EXPECT_NEAR(Q.determinant(), 1.0, kTol);
      Eigen::MatrixXd Qinv = Eigen::MatrixXd::Identity(n, n);
      for (int i = 0; i < n; ++i) {
        for (int j = i + 1; j < n; ++j) Qinv(i, j) = Qinv(i, j - 1) * -Q(j - 1, j);
      }
      EXPECT_LT((Q * Qinv - Eigen::MatrixXd::Identity(n, n)).cwiseAbs().maxCoeff(),
                kTol * (1.0 + Qinv.cwiseAbs().maxCoeff()));
    }
  }
}

TEST(LawParams, ValidateNamesTheField) {
  auto message = [](const LawParams& p) {
    try {
      p.validate();
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("(no throw)");
  };
  LawParams p = coupled(1.0, 5.0);
  EXPECT_NO_THROW(p.validate());
  p.q = 0.0;
  EXPECT_NE(message(p).find("law.q = 0"), std::string::npos) << message(p);
  p.q = -2.5;
  EXPECT_NE(message(p).find("law.q = -2.5"), std::string::npos) << message(p);
  p.q = kNaN;
  EXPECT_NE(message(p).find("law.q"), std::string::npos) << message(p);
  p.q = 5.0;
  p.k = 0.0;
  EXPECT_NE(message(p).find("law.k = 0"), std::string::npos) << message(p);
  p.k = kInf;
  EXPECT_NE(message(p).find("law.k"), std::string::npos) << message(p);
  p.k = 1.0;
  p.kind = LawKind::kAdaptive;
  p.kd = -1.0;
  EXPECT_NE(message(p).find("law.kd = -1"), std::string::npos) << message(p);
  // q is not used by the adaptive law and kd not by the coupled one.
  p.kd = 50.0;
  p.q = -1.0;
  EXPECT_NO_THROW(p.validate());
  p.kind = LawKind::kCoupled;
  p.q = 5.0;
  p.kd = -1.0;
  EXPECT_NO_THROW(p.validate());
}

TEST(LawKind, NamesRoundTrip) {
  for (const LawKind k : {LawKind::kBaseline, LawKind::kCoupled, LawKind::kAdaptive}) {
    EXPECT_EQ(law_kind_from_string(to_string(k)), k);
  }
  EXPECT_STREQ(to_string(LawKind::kAdaptive), "adaptive");
  try {
    law_kind_from_string("pid");
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("pid"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace cefc::core
