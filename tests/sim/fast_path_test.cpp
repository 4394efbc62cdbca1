// The simulator's vectorised delayed-reading kernel (sim/delayed_kernel.hpp) against the
// per-robot core::compute_law path (Simulator::set_fast_path kAlways vs kNever): every recorded
// value and every metric must be equal bit for bit (memcmp of the doubles), for each
// law kind, both saturations, saturation active and inactive, chain lengths around the
// vector widths, and runs with non-finite law outputs.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "sim/simulator.hpp"

namespace cefc::sim {
namespace {

// Every value the sink sees, flattened: per step k, t, then per robot i = 0..n the pose
// (x, y, theta), the applied v and the law output (v, e, E, q, V).
struct FlatRecorder : StepSink {
  std::vector<double> values;
  int n = 0;
  void on_step(const StepView& s) override {
    n = s.n;
    values.push_back(static_cast<double>(s.k));
    values.push_back(s.t);
    for (int i = 0; i <= s.n; ++i) {
      const auto& o = s.law[i];
      for (double x : {s.poses[i].x, s.poses[i].y, s.poses[i].theta, s.v_applied[i].x(),
                       s.v_applied[i].y(), o.v.x(), o.v.y(), o.e.x(), o.e.y(), o.E.x(), o.E.y(),
                       o.q, o.V}) {
        values.push_back(x);
      }
    }
  }
};
constexpr int kPerRobot = 13;
const char* const kField[kPerRobot] = {"x", "y", "theta", "v_applied.x", "v_applied.y", "v.x",
                                       "v.y", "e.x", "e.y", "E.x", "E.y", "q", "V"};

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// Where two recordings first differ ("" when they are bitwise equal).
std::string first_difference(const FlatRecorder& a, const FlatRecorder& b) {
  if (a.values.size() != b.values.size()) {
    return "sizes " + std::to_string(a.values.size()) + " vs " + std::to_string(b.values.size());
  }
  // (Two empty recordings are equal; memcmp of their null data() would be undefined.)
  if (a.values.empty() ||
      std::memcmp(a.values.data(), b.values.data(), a.values.size() * sizeof(double)) == 0) {
    return "";
  }
  const size_t row = 2 + static_cast<size_t>(a.n + 1) * kPerRobot;
  for (size_t j = 0; j < a.values.size(); ++j) {
    if (same_bits(a.values[j], b.values[j])) continue;
    std::ostringstream s;
    s.precision(17);
    const size_t step = j / row, in_row = j % row;
    s << "step row " << step;
    if (in_row < 2) {
      s << (in_row == 0 ? " k" : " t");
    } else {
      s << " robot " << (in_row - 2) / kPerRobot << " " << kField[(in_row - 2) % kPerRobot];
    }
    s << ": fast " << a.values[j] << " vs per-robot " << b.values[j];
    return s.str();
  }
  return "";
}

void expect_same(const std::vector<double>& a, const std::vector<double>& b, const char* what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_TRUE(same_bits(a[i], b[i])) << what << "[" << i << "]: " << a[i] << " vs " << b[i];
  }
}
void expect_same(const std::optional<double>& a, const std::optional<double>& b, const char* what) {
  ASSERT_EQ(a.has_value(), b.has_value()) << what;
  if (a) {
    EXPECT_TRUE(same_bits(*a, *b)) << what << ": " << *a << " vs " << *b;
  }
}
void expect_same(double a, double b, const char* what) {
  EXPECT_TRUE(same_bits(a, b)) << what << ": " << a << " vs " << b;
}

void expect_same_result(const RunResult& a, const RunResult& b) {
  EXPECT_EQ(a.steps, b.steps);
  EXPECT_EQ(a.nonfinite_steps, b.nonfinite_steps);
  EXPECT_EQ(a.hold_steps, b.hold_steps);
  EXPECT_EQ(a.tail_steps, b.tail_steps);
  EXPECT_EQ(a.interrupted, b.interrupted);
  const auto& m = a.metrics;
  const auto& r = b.metrics;
  expect_same(m.formation_time_s, r.formation_time_s, "formation_time_s");
  expect_same(m.leader_iae, r.leader_iae, "leader_iae");
  expect_same(m.leader_rms, r.leader_rms, "leader_rms");
  expect_same(m.max_error, r.max_error, "max_error");
  expect_same(m.final_error, r.final_error, "final_error");
  expect_same(m.string_ratio, r.string_ratio, "string_ratio");
  expect_same(m.string_amplification, r.string_amplification, "string_amplification");
  expect_same(m.V_initial, r.V_initial, "V_initial");
  expect_same(m.V_final, r.V_final, "V_final");
  expect_same(m.V_max_increase, r.V_max_increase, "V_max_increase");
  EXPECT_EQ(m.steps, r.steps);
  EXPECT_EQ(m.finite, r.finite);
  EXPECT_EQ(m.converged, r.converged);
}

struct Runs {
  RunResult fast, slow;
  FlatRecorder fast_rec, slow_rec;
};

// Runs the scenario on both paths with the given record interval.
Runs run_both(core::Scenario s, int record_every) {
  s.record_every = record_every;
  Runs r;
  Simulator fast(s);
  Simulator slow(s);
  fast.set_fast_path(Simulator::FastPath::kAlways);
  slow.set_fast_path(Simulator::FastPath::kNever);
  r.fast = fast.run(&r.fast_rec);
  r.slow = slow.run(&r.slow_rec);
  return r;
}

// A chain of n robots scattered around a line, random links, a reference that turns
// every 0.7 s; v_max as given (infinity: no saturation).
core::Scenario random_scenario(std::uint64_t seed, int n, core::LawKind kind,
                               core::SaturationKind sat, double v_max, std::int64_t steps) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0), u_L(0.3, 2.0), u_psi(-3.1, 3.1);
  core::Scenario s;
  s.robots.assign(static_cast<size_t>(n) + 1, core::Pose2{});
  s.robots[0] = core::Pose2{u(rng), u(rng), 0.0};
  for (int i = 1; i <= n; ++i) {
    s.robots[i] = core::Pose2{-1.5 * i + 2.0 * u(rng), 3.0 * u(rng), 0.5 * u(rng)};
  }
  s.formation.clear();
  for (int i = 2; i <= n; ++i) s.formation.push_back(core::Link{u_L(rng), u_psi(rng)});
  s.reference.clear();
  for (int j = 1; j <= 6; ++j) s.reference.push_back({0.7 * j, core::Vec2(0.5 * u(rng), 0.5 * u(rng))});
  s.reference.push_back({std::numeric_limits<double>::infinity(), core::Vec2(0.3, -0.1)});
  s.law.kind = kind;
  s.law.k = 0.5 + u(rng) * 0.4;
  s.law.q = 3.0 + u(rng);
  s.law.kd = 20.0 + 10.0 * u(rng);
  s.limits.v_max = v_max;
  s.limits.saturation = sat;
  s.dt = 0.02;
  s.duration = static_cast<double>(steps) * s.dt;
  s.threshold = 0.3;
  return s;
}

std::string name(core::LawKind kind, core::SaturationKind sat, double v_max, int n) {
  std::ostringstream s;
  s << core::to_string(kind) << (sat == core::SaturationKind::kNorm ? " norm" : " per-axis")
    << " v_max " << v_max << " n " << n;
  return s.str();
}

void check(const core::Scenario& s, const std::string& label) {
  for (int every : {1, 3, 0}) {
    SCOPED_TRACE(label + " record_every " + std::to_string(every));
    const Runs r = run_both(s, every);
    const std::string diff = first_difference(r.fast_rec, r.slow_rec);
    EXPECT_EQ(diff, "");
    expect_same_result(r.fast, r.slow);
    EXPECT_EQ(r.fast_rec.values.empty(), every == 0);
  }
}

TEST(FastPath, EveryLawSaturationAndChainLengthIsBitIdentical) {
  const core::LawKind kinds[] = {core::LawKind::kBaseline, core::LawKind::kCoupled,
                                 core::LawKind::kAdaptive};
  const core::SaturationKind sats[] = {core::SaturationKind::kPerAxis, core::SaturationKind::kNorm};
  // v_max 0.4: saturation active most of the run; infinity: never.
  const double vmaxes[] = {0.4, std::numeric_limits<double>::infinity()};
  std::uint64_t seed = 1;
  for (int n : {1, 2, 3, 4, 9, 10, 17, 1000}) {
    const std::int64_t steps = n >= 1000 ? 150 : 400;
    for (auto kind : kinds) {
      for (auto sat : sats) {
        for (double v_max : vmaxes) {
          check(random_scenario(seed++, n, kind, sat, v_max, steps), name(kind, sat, v_max, n));
        }
      }
    }
  }
}

TEST(FastPath, SaturationIsReallyActiveAndInactive) {
  // The scenarios above do exercise both sides of each saturation's select.
  for (auto sat : {core::SaturationKind::kPerAxis, core::SaturationKind::kNorm}) {
    core::Scenario s = random_scenario(5, 17, core::LawKind::kCoupled, sat, 0.4, 400);
    const Runs r = run_both(s, 1);
    int clipped = 0, unclipped = 0;
    const auto& v = r.fast_rec.values;
    const size_t row = 2 + 18 * kPerRobot;
    for (size_t k = 0; k * row < v.size(); ++k) {
      for (size_t i = 1; i <= 17; ++i) {
        const double* f = &v[k * row + 2 + i * kPerRobot];
        (f[3] == f[5] && f[4] == f[6] ? unclipped : clipped)++;
      }
    }
    EXPECT_GT(clipped, 100);
    EXPECT_GT(unclipped, 100);
  }
}

TEST(FastPath, NonFiniteLawOutputsAreZeroedAndCountedTheSameWay) {
  // Adaptive law with k_d so large that q = k_d |e_{i+1}| overflows to infinity for
  // some robots only (the kernel zeroes those lanes); coupled law with k so large that
  // k E overflows; positions so large that e overflows; |E|^2 overflowing with a finite
  // v (V infinite, the output kept).
  for (int n : {2, 3, 17, 1000}) {
    SCOPED_TRACE("n " + std::to_string(n));
    core::Scenario a = random_scenario(11, n, core::LawKind::kAdaptive, core::SaturationKind::kPerAxis, 0.4, 60);
    a.law.kd = 1e308;  // |e_f| > 1 overflows q
    for (int i = 1; i <= n; i += 2) a.robots[i].x *= 1e-9;
    a.robots[n].x = -1.0;
    check(a, "adaptive kd 1e308");

    core::Scenario c = random_scenario(12, n, core::LawKind::kCoupled, core::SaturationKind::kNorm, 1.0, 60);
    c.law.k = 1e306;
    check(c, "coupled k 1e306");

    core::Scenario p = random_scenario(13, n, core::LawKind::kBaseline, core::SaturationKind::kPerAxis, 1.0, 60);
    p.robots[n / 2 + 1].x = 1.7e308;
    p.robots[n / 2].x = -1.7e308;
    check(p, "positions 1.7e308");

    core::Scenario v = random_scenario(14, n, core::LawKind::kCoupled, core::SaturationKind::kPerAxis, 1.0, 60);
    v.law.q = 1e-300;  // E ~ e, v ~ v_pred + k e, but |E|^2 of a 1e200 error overflows
    v.robots[1].x = 1e200;
    check(v, "V overflow");
  }
  // The scenarios above do produce non-finite outputs on the fast path.
  core::Scenario a = random_scenario(11, 17, core::LawKind::kAdaptive, core::SaturationKind::kPerAxis, 0.4, 60);
  a.law.kd = 1e308;
  for (int i = 1; i <= 17; i += 2) a.robots[i].x *= 1e-9;
  Simulator sa(a);
  sa.set_fast_path(Simulator::FastPath::kAlways);
  const auto r = sa.run();
  EXPECT_GT(r.nonfinite_steps, 0);
  EXPECT_LT(r.nonfinite_steps, r.steps * 17);  // some lanes only
  core::Scenario v = random_scenario(14, 17, core::LawKind::kCoupled, core::SaturationKind::kPerAxis, 1.0, 60);
  v.law.q = 1e-300;
  v.robots[1].x = 1e200;
  Simulator sv(v);
  sv.set_fast_path(Simulator::FastPath::kAlways);
  const auto rv = sv.run();
  EXPECT_FALSE(rv.metrics.finite);
}

TEST(FastPath, InterruptedRunStopsAtTheSameStep) {
  // request_stop() from the sink: both paths stop after the same step.
  struct Stopper : StepSink {
    Simulator* sim = nullptr;
    int seen = 0;
    void on_step(const StepView&) override {
      if (++seen == 5) sim->request_stop();
    }
  };
  core::Scenario s = random_scenario(21, 9, core::LawKind::kCoupled, core::SaturationKind::kPerAxis, 0.4, 100);
  s.record_every = 1;
  Stopper a, b;
  Simulator fast(s), slow(s);
  fast.set_fast_path(Simulator::FastPath::kAlways);
  slow.set_fast_path(Simulator::FastPath::kNever);
  a.sim = &fast;
  b.sim = &slow;
  const auto ra = fast.run(&a);
  const auto rb = slow.run(&b);
  EXPECT_TRUE(ra.interrupted);
  expect_same_result(ra, rb);
  EXPECT_EQ(ra.steps, 5);
}

}  // namespace
}  // namespace cefc::sim
