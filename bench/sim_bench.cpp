// Simulator throughput in robot-steps per second (items_per_second), both readings,
// n = 3, 100, 1000, no trajectory recording, every diagnostic the law returns (e, E, q)
// and the streaming metrics. BM_BareLoop is the baseline of the same invocation: the
// coupled law written as a bare array loop without diagnostics or metrics; report
// the simulator as a ratio to it.
#include <benchmark/benchmark.h>

#include <vector>

#include "sim/simulator.hpp"

namespace {
using namespace cefc;

core::Scenario chain(int n, core::Reading reading) {
  core::Scenario s;
  s.robots.assign(static_cast<size_t>(n) + 1, core::Pose2{});
  s.formation.assign(static_cast<size_t>(n), core::Link{1.0, 1.5707963267948966});
  for (int i = 1; i <= n; ++i) s.robots[i] = core::Pose2{-4.0 * i, 2.0, 0.0};
  s.law.kind = core::LawKind::kCoupled;
  s.law.q = 5.0;
  s.reading = reading;
  s.record_every = 0;
  s.duration = 1.0e6 / n * s.dt;  // about 10^6 robot-steps per run
  return s;
}

void BM_Sim(benchmark::State& state, core::Reading reading) {
  const int n = static_cast<int>(state.range(0));
  sim::Simulator sim(chain(n, reading));
  std::int64_t robot_steps = 0;
  for (auto _ : state) {
    auto r = sim.run();
    benchmark::DoNotOptimize(r.metrics.leader_iae);
    robot_steps += r.steps * n;
  }
  state.SetItemsProcessed(robot_steps);
}
void BM_SimDelayed(benchmark::State& s) { BM_Sim(s, core::Reading::kDelayed); }
void BM_SimExact(benchmark::State& s) { BM_Sim(s, core::Reading::kExact); }

// Baseline: the delayed coupled law as a bare structure-of-arrays loop.
void BM_BareLoop(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const size_t m = static_cast<size_t>(n) + 1;
  std::vector<double> px(m), py(m), vx(m, 0.0), vy(m, 0.0), nvx(m), nvy(m);
  for (size_t i = 0; i < m; ++i) px[i] = -4.0 * static_cast<double>(i), py[i] = 2.0;
  const double q = 5.0, k = 1.0, dt = 0.01, ox = 0.0, oy = 1.0;
  const std::int64_t steps = 1000000 / n;
  std::int64_t robot_steps = 0;
  for (auto _ : state) {
    for (std::int64_t s = 0; s < steps; ++s) {
      for (size_t i = 1; i < m; ++i) {
        const double ex = px[i - 1] + (i > 1 ? ox : 0.0) - px[i], ey = py[i - 1] + (i > 1 ? oy : 0.0) - py[i];
        double cx, cy;
        if (i + 1 < m) {
          const double fx = px[i] + ox - px[i + 1], fy = py[i] + oy - py[i + 1];
          cx = (vx[i - 1] + q * vx[i + 1]) / (1 + q) + k * (ex - q * fx);
          cy = (vy[i - 1] + q * vy[i + 1]) / (1 + q) + k * (ey - q * fy);
        } else {
          cx = vx[i - 1] + k * ex;
          cy = vy[i - 1] + k * ey;
        }
        nvx[i] = cx < -1 ? -1 : (cx > 1 ? 1 : cx);
        nvy[i] = cy < -1 ? -1 : (cy > 1 ? 1 : cy);
      }
      nvx[0] = 0.3, nvy[0] = 0.0;
      for (size_t i = 0; i < m; ++i) px[i] += dt * nvx[i], py[i] += dt * nvy[i];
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
BENCHMARK(BM_SimExact)->Arg(3)->Arg(100)->Arg(1000)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
