// The simulator's fast path: one step of the delayed reading (README, "Discrete
// semantics") for the whole chain on structure-of-arrays state, with the ideal plant and
// no network. It is the arithmetic of core::compute_law + core::saturate +
// MetricsAccumulator::add_robot + Simulator::integrate, operation for operation in the
// same order for every robot, so its results are bit-identical to the per-robot path
// (agent::ChainFollower::step on fresh samples, Simulator::step_followers;
// tests/sim/fast_path_test.cpp checks it). The per-robot loop has no branches, so the
// compiler vectorises it; the kernels are compiled for AVX-512, AVX2 and baseline x86-64
// and picked at load time (GCC target_clones).
//
// Internal to cefc_sim.
#pragma once

#include <cstdint>

#include "core/laws.hpp"
#include "core/saturation.hpp"

namespace cefc::sim::detail {

/// Arrays indexed by robot 0..n (size n + 1). Inputs are read, outputs written for
/// robots 1..n only (index 0 is the caller's).
struct DelayedArrays {
  const double* px;     ///< p(k)
  const double* py;
  const double* vxp;    ///< applied v(k-1), robot 0's included
  const double* vyp;
  const double* ox;     ///< link offsets (FormationChain::offsets)
  const double* oy;
  double* pxn;          ///< out: p(k+1) = p(k) + dt v(k)
  double* pyn;
  double* vx;           ///< out: applied (saturated) v(k)
  double* vy;
  double* max2;         ///< in/out: MetricsAccumulator::max2_data()
  double* final2;       ///< out: MetricsAccumulator::final2_data()
  double* V;            ///< out: V_i (scratch for the in-order sum)
  // Diagnostics, written only by the storing kernel (recorded steps): LawOutput's fields.
  double* ex;
  double* ey;
  double* Ex;
  double* Ey;
  double* q;
  double* vux;          ///< velocity before saturation
  double* vuy;
};

/// The law's and the run's constants, prepared once per run by delayed_params().
struct DelayedParams {
  double k, q, kd;
  double inv;       ///< compute_law's 1 / (1 + q) for the constant q
  double half_inv;  ///< its 0.5 * inv, the first product of V_i
  double vmax, neg_vmax, vmax2;
  double dt;
  double thr2;      ///< completion threshold squared (MetricsAccumulator::threshold2)
};
DelayedParams delayed_params(const core::LawParams& law, const core::Limits& limits, double dt,
                             double thr2);

struct DelayedTotals {
  double V = 0.0;              ///< sum of V_i over i = 1..n, in that order
  bool violation = false;      ///< some follower i >= 2 with !(|e_i|^2 < thr2)
  std::int64_t nonfinite = 0;  ///< robots whose law output was non-finite (zeroed)
};

using DelayedKernel = DelayedTotals (*)(const DelayedArrays& a, const DelayedParams& p, int n);

/// The kernel for a law kind and a saturation kind; `store` writes the diagnostics.
DelayedKernel delayed_kernel(core::LawKind kind, core::SaturationKind sat, bool store);

}  // namespace cefc::sim::detail
