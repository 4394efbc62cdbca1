// Simulator throughput in robot-steps per second (items_per_second), no trajectory
// recording, every diagnostic the law returns (e, E, q, V) and the streaming metrics.
//   BM_SimDelayed/n, BM_SimExact/n: the coupled law, n = 3, 100, 1000; q = 5 (the
//       paper's) for the delayed reading, q = 0.5 for the exact one: its solution grows
//       like q^n, so with q = 5 and n = 1000 every step overflows and is zeroed (counter
//       nonfinite_steps); the work per robot-step does not depend on q;
//   BM_SimDelayed{Baseline,Adaptive}/1000: the other two laws;
//   BM_SimDelayedPerRobot/n: the delayed reading on the per-robot core::compute_law path
//       (Simulator::FastPath::kNever), which the fast path replaces from n = 6 on;
//   BM_SimDelayedFast/3: the fast path forced at n = 3 (FastPath::kAlways).
// BM_BareLoop is the baseline of the same invocation: the delayed coupled law with
// per-axis saturation and integration as a bare structure-of-arrays loop (first robot
// and tail peeled, so the loop vectorises, with the same target_clones as the
// simulator's kernel), without diagnostics or metrics; report the simulator as a ratio
// to it.
#include <benchmark/benchmark.h>

#include <utility>
#include <vector>

#include "sim/simulator.hpp"

namespace {
using namespace cefc;

core::Scenario chain(int n, core::Reading reading, core::LawKind kind) {
  core::Scenario s;
  s.robots.assign(static_cast<size_t>(n) + 1, core::Pose2{});
  s.formation.assign(static_cast<size_t>(n), core::Link{1.0, 1.5707963267948966});
  for (int i = 1; i <= n; ++i) s.robots[i] = core::Pose2{-4.0 * i, 2.0, 0.0};
  s.law.kind = kind;
  s.law.q = reading == core::Reading::kExact ? 0.5 : 5.0;
  s.reading = reading;
  s.record_every = 0;
  s.duration = 1.0e6 / n * s.dt;  // about 10^6 robot-steps per run
  return s;
}

void BM_Sim(benchmark::State& state, core::Reading reading, core::LawKind kind,
            sim::Simulator::FastPath fast = sim::Simulator::FastPath::kAuto) {
  const int n = static_cast<int>(state.range(0));
  sim::Simulator sim(chain(n, reading, kind));
  sim.set_fast_path(fast);
  std::int64_t robot_steps = 0, nonfinite = 0;
  for (auto _ : state) {
    auto r = sim.run();
    benchmark::DoNotOptimize(r.metrics.leader_iae);
    robot_steps += r.steps * n;
    nonfinite = r.nonfinite_steps;
  }
  state.SetItemsProcessed(robot_steps);
  state.counters["nonfinite_steps"] = static_cast<double>(nonfinite);  // of the last run
}
void BM_SimDelayed(benchmark::State& s) { BM_Sim(s, core::Reading::kDelayed, core::LawKind::kCoupled); }
void BM_SimExact(benchmark::State& s) { BM_Sim(s, core::Reading::kExact, core::LawKind::kCoupled); }
void BM_SimDelayedBaseline(benchmark::State& s) {
  BM_Sim(s, core::Reading::kDelayed, core::LawKind::kBaseline);
}
void BM_SimDelayedAdaptive(benchmark::State& s) {
  BM_Sim(s, core::Reading::kDelayed, core::LawKind::kAdaptive);
}
void BM_SimDelayedPerRobot(benchmark::State& s) {
  BM_Sim(s, core::Reading::kDelayed, core::LawKind::kCoupled, sim::Simulator::FastPath::kNever);
}
void BM_SimDelayedFast(benchmark::State& s) {
  BM_Sim(s, core::Reading::kDelayed, core::LawKind::kCoupled, sim::Simulator::FastPath::kAlways);
}

// One step of the bare loop: robots 1..n of the delayed coupled law, v = (v_{i-1} +
// q v_{i+1}) / (1 + q) + k E_i, tail v_n = v_{n-1} + k e_n, clamped to [-1, 1] per axis,
// p(k+1) = p(k) + dt v into the second buffer. Offsets are arrays (offset 0 for robot 1).
inline double clamp1(double v) {
  const double t = v < -1.0 ? -1.0 : v;  // two unconditional selects: vectorises
  return t > 1.0 ? 1.0 : t;
}
__attribute__((target_clones("avx512f", "avx2", "default"))) void bare_step(
    const double* __restrict px, const double* __restrict py, const double* __restrict vx,
    const double* __restrict vy, const double* __restrict ox, const double* __restrict oy,
    double* __restrict pxn, double* __restrict pyn, double* __restrict nvx,
    double* __restrict nvy, int n, double q, double k, double dt) {
  const double inv = 1.0 / (1.0 + q);
  const auto coupled = [&](int i) {
    const double ex = px[i - 1] + ox[i] - px[i], ey = py[i - 1] + oy[i] - py[i];
    const double fx = px[i] + ox[i + 1] - px[i + 1], fy = py[i] + oy[i + 1] - py[i + 1];
    const double cx = clamp1((vx[i - 1] + q * vx[i + 1]) * inv + k * (ex - q * fx));
    const double cy = clamp1((vy[i - 1] + q * vy[i + 1]) * inv + k * (ey - q * fy));
    nvx[i] = cx, nvy[i] = cy;
    pxn[i] = px[i] + dt * cx, pyn[i] = py[i] + dt * cy;
  };
  if (n >= 2) coupled(1);
  for (int i = 2; i < n; ++i) coupled(i);
  const double ex = px[n - 1] + ox[n] - px[n], ey = py[n - 1] + oy[n] - py[n];
  const double cx = clamp1(vx[n - 1] + k * ex), cy = clamp1(vy[n - 1] + k * ey);
  nvx[n] = cx, nvy[n] = cy;
  pxn[n] = px[n] + dt * cx, pyn[n] = py[n] + dt * cy;
}

void BM_BareLoop(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const size_t m = static_cast<size_t>(n) + 1;
  std::vector<double> px(m), py(m), vx(m, 0.0), vy(m, 0.0), pxn(m), pyn(m), nvx(m), nvy(m);
  std::vector<double> ox(m, 0.0), oy(m, 1.0);
  oy[0] = oy[1] = 0.0;  // robot 1 tracks robot 0 itself
  for (size_t i = 0; i < m; ++i) px[i] = -4.0 * static_cast<double>(i), py[i] = 2.0;
  const double q = 5.0, k = 1.0, dt = 0.01;
  const std::int64_t steps = 1000000 / n;
  std::int64_t robot_steps = 0;
  for (auto _ : state) {
    for (std::int64_t s = 0; s < steps; ++s) {
      bare_step(px.data(), py.data(), vx.data(), vy.data(), ox.data(), oy.data(), pxn.data(),
                pyn.data(), nvx.data(), nvy.data(), n, q, k, dt);
      nvx[0] = 0.3, nvy[0] = 0.0;
      pxn[0] = px[0] + dt * nvx[0], pyn[0] = py[0] + dt * nvy[0];
      std::swap(px, pxn);
      std::swap(py, pyn);
      std::swap(vx, nvx);
      std::swap(vy, nvy);
    }
    benchmark::DoNotOptimize(px.data());
    robot_steps += steps * n;
  }
  state.SetItemsProcessed(robot_steps);
}
}  // namespace

BENCHMARK(BM_BareLoop)->Arg(3)->Arg(100)->Arg(1000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SimDelayed)->Arg(3)->Arg(100)->Arg(1000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SimDelayedBaseline)->Arg(1000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SimDelayedAdaptive)->Arg(1000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SimDelayedPerRobot)->Arg(3)->Arg(1000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SimDelayedFast)->Arg(3)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SimExact)->Arg(3)->Arg(100)->Arg(1000)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
