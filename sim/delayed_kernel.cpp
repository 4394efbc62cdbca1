// The delayed-reading kernels (delayed_kernel.hpp). Every line below mirrors one line of
// core::compute_law (laws.hpp), core::saturate (saturation.hpp),
// MetricsAccumulator::add_robot (metrics.hpp) or Simulator::integrate, with the same
// operands in the same order, so each lane computes what the scalar path computes:
// IEEE add, mul, div and sqrt are correctly rounded in vector registers as in scalar
// ones. This file is compiled with -ffp-contract=off (no FMA contraction; cefc_options)
// and -fno-math-errno (sqrt without the errno branch, so that it vectorises; the value
// is the same correctly rounded root).
//
// Branches of the scalar code become selects: both sides are computed and one is kept,
// which changes no kept value. Non-finite law outputs are zeroed lane by lane and
// counted, as compute_law's kNonFiniteInput and the simulator's count do.
//
// The step's V is summed over i = 1..n in order in a separate scalar loop, as
// MetricsAccumulator::add_robot sums it: the lockstep test compares V bit for bit.
#include "sim/delayed_kernel.hpp"

#include <cfloat>
#include <cmath>

namespace cefc::sim::detail {
namespace {

using core::LawKind;
using core::SaturationKind;

inline bool finite(double x) { return std::fabs(x) <= DBL_MAX; }  // false for NaN, inf

/// Robot i's step. kFollower: robot i has a follower (i < n); otherwise it is the tail.
/// kFollowerMetric: i >= 2, so |e_i| counts for the completion time. Adds robot i's
/// violation flag and non-finite flag to `violation` and `bad`.
template <LawKind K, SaturationKind S, bool kFollower, bool kFollowerMetric, bool kStore>
[[gnu::always_inline]] inline void robot(
    int i, int& violation, int& bad, const DelayedParams& c, const double* __restrict px, const double* __restrict py,
    const double* __restrict vxp, const double* __restrict vyp, const double* __restrict ox,
    const double* __restrict oy, double* __restrict pxn, double* __restrict pyn,
    double* __restrict vxo, double* __restrict vyo, double* __restrict max2,
    double* __restrict final2, double* __restrict Vo, double* __restrict exo,
    double* __restrict eyo, double* __restrict Exo, double* __restrict Eyo,
    double* __restrict qo, double* __restrict vuxo, double* __restrict vuyo) {
  // compute_law: e = position_error(p_pred, offset, p_self) = p_pred + offset - p_self
  const double ex = (px[i - 1] + ox[i]) - px[i];
  const double ey = (py[i - 1] + oy[i]) - py[i];
  double Ex, Ey, q, vx, vy, V;
  if constexpr (K == LawKind::kBaseline || !kFollower) {
    // E = e, q = 0, v = v_pred + k e, V = 0.5 |E|^2
    Ex = ex;
    Ey = ey;
    q = 0.0;
    vx = vxp[i - 1] + c.k * ex;
    vy = vyp[i - 1] + c.k * ey;
    V = 0.5 * (Ex * Ex + Ey * Ey);
  } else {
    // e_f = position_error(p_self, offset_follower, p_follower)
    const double fx = (px[i] + ox[i + 1]) - px[i + 1];
    const double fy = (py[i] + oy[i + 1]) - py[i + 1];
    double inv, half_inv;
    if constexpr (K == LawKind::kCoupled) {
      q = c.q;
      inv = c.inv;
      half_inv = c.half_inv;
    } else {  // coupling_ratio: kd * e_f.norm() = kd * sqrt(squaredNorm)
      q = c.kd * std::sqrt(fx * fx + fy * fy);
      inv = 1.0 / (1.0 + q);
      half_inv = 0.5 * inv;
    }
    Ex = ex - q * fx;  // E = e - q e_f
    Ey = ey - q * fy;
    vx = (vxp[i - 1] + q * vxp[i + 1]) * inv + c.k * Ex;  // (v_pred + q v_f) inv + k E
    vy = (vyp[i - 1] + q * vyp[i + 1]) * inv + c.k * Ey;
    V = half_inv * (Ex * Ex + Ey * Ey);  // 0.5 * inv * |E|^2
  }
  // compute_law's non-finite check on v and q: the output is zeroed (LawOutput{}).
  bool ok = finite(vx) & finite(vy);
  if constexpr (K == LawKind::kAdaptive && kFollower) ok = ok & finite(q);
  const bool z = !ok;
  vx = z ? 0.0 : vx;
  vy = z ? 0.0 : vy;
  V = z ? 0.0 : V;
  // core::saturate on the (possibly zeroed) v
  double sx, sy;
  if constexpr (S == SaturationKind::kPerAxis) {
    // std::clamp(v, -v_max, v_max) = min(max(v, lo), hi) for non-NaN v (v is finite here)
    const double tx = vx < c.neg_vmax ? c.neg_vmax : vx;
    const double ty = vy < c.neg_vmax ? c.neg_vmax : vy;
    sx = c.vmax < tx ? c.vmax : tx;
    sy = c.vmax < ty ? c.vmax : ty;
  } else {
    // n2 <= v_max^2 ? v : v * (v_max / sqrt(n2))
    const double n2 = vx * vx + vy * vy;
    const double s = c.vmax / std::sqrt(n2);
    const bool keep = n2 <= c.vmax2;
    sx = keep ? vx : vx * s;
    sy = keep ? vy : vy * s;
  }
  vxo[i] = sx;
  vyo[i] = sy;
  // Simulator::integrate, ideal plant: p += dt v
  pxn[i] = px[i] + c.dt * sx;
  pyn[i] = py[i] + c.dt * sy;
  // MetricsAccumulator::add_robot on the law output (zeroed e when bad)
  const double e2 = z ? 0.0 : ex * ex + ey * ey;
  const double mx = max2[i];
  max2[i] = e2 > mx ? e2 : mx;
  final2[i] = e2;
  Vo[i] = V;
  if constexpr (kStore) {
    exo[i] = z ? 0.0 : ex;
    eyo[i] = z ? 0.0 : ey;
    Exo[i] = z ? 0.0 : Ex;
    Eyo[i] = z ? 0.0 : Ey;
    qo[i] = z ? 0.0 : q;
    vuxo[i] = vx;
    vuyo[i] = vy;
  }
  if constexpr (kFollowerMetric) violation |= !(e2 < c.thr2);  // NaN counts as a violation
  bad += z;
}

template <LawKind K, SaturationKind S, bool kStore>
[[gnu::always_inline]] inline DelayedTotals step(const DelayedArrays& a, const DelayedParams& p,
                                                 int n) {
  const DelayedParams c = p;  // a local copy: no store below can alias it
  const double* __restrict px = a.px;
  const double* __restrict py = a.py;
  const double* __restrict vxp = a.vxp;
  const double* __restrict vyp = a.vyp;
  const double* __restrict ox = a.ox;
  const double* __restrict oy = a.oy;
  double* __restrict pxn = a.pxn;
  double* __restrict pyn = a.pyn;
  double* __restrict vxo = a.vx;
  double* __restrict vyo = a.vy;
  double* __restrict max2 = a.max2;
  double* __restrict final2 = a.final2;
  double* __restrict Vo = a.V;
  double* __restrict exo = a.ex;
  double* __restrict eyo = a.ey;
  double* __restrict Exo = a.Ex;
  double* __restrict Eyo = a.Ey;
  double* __restrict qo = a.q;
  double* __restrict vuxo = a.vux;
  double* __restrict vuyo = a.vuy;
#define CEFC_ROBOT_ARGS \
  c, px, py, vxp, vyp, ox, oy, pxn, pyn, vxo, vyo, max2, final2, Vo, exo, eyo, Exo, Eyo, qo, vuxo, vuyo

  DelayedTotals t;
  int bad = 0, violation = 0;
  // Robot 1, the leader: it has a follower when n >= 2; its |e_1| is no follower's.
  if (n >= 2) {
    robot<K, S, true, false, kStore>(1, violation, bad, CEFC_ROBOT_ARGS);
  } else {
    robot<K, S, false, false, kStore>(1, violation, bad, CEFC_ROBOT_ARGS);
  }
  // Robots 2..n-1: the branch-free loop the compiler vectorises. ivdep: no iteration
  // writes what another reads (outputs and inputs are distinct arrays).
#pragma GCC ivdep
  for (int i = 2; i < n; ++i) robot<K, S, true, true, kStore>(i, violation, bad, CEFC_ROBOT_ARGS);
  // The tail, eq. (13).
  if (n >= 2) robot<K, S, false, true, kStore>(n, violation, bad, CEFC_ROBOT_ARGS);
#undef CEFC_ROBOT_ARGS
  // V in MetricsAccumulator's order: ((0 + V_1) + V_2) + ... + V_n.
  double V = 0.0;
  for (int i = 1; i <= n; ++i) V += Vo[i];
  t.V = V;
  t.violation = violation != 0;
  t.nonfinite = bad;
  return t;
}

#define CEFC_KERNEL(NAME, K, S, ST)                                                       \
  __attribute__((target_clones("avx512f", "avx2", "default"))) DelayedTotals NAME(        \
      const DelayedArrays& a, const DelayedParams& p, int n) {                            \
    return step<LawKind::K, SaturationKind::S, ST>(a, p, n);                               \
  }
CEFC_KERNEL(baseline_axis, kBaseline, kPerAxis, false)
CEFC_KERNEL(baseline_norm, kBaseline, kNorm, false)
CEFC_KERNEL(coupled_axis, kCoupled, kPerAxis, false)
CEFC_KERNEL(coupled_norm, kCoupled, kNorm, false)
CEFC_KERNEL(adaptive_axis, kAdaptive, kPerAxis, false)
CEFC_KERNEL(adaptive_norm, kAdaptive, kNorm, false)
CEFC_KERNEL(baseline_axis_store, kBaseline, kPerAxis, true)
CEFC_KERNEL(baseline_norm_store, kBaseline, kNorm, true)
CEFC_KERNEL(coupled_axis_store, kCoupled, kPerAxis, true)
CEFC_KERNEL(coupled_norm_store, kCoupled, kNorm, true)
CEFC_KERNEL(adaptive_axis_store, kAdaptive, kPerAxis, true)
CEFC_KERNEL(adaptive_norm_store, kAdaptive, kNorm, true)
#undef CEFC_KERNEL

}  // namespace

DelayedParams delayed_params(const core::LawParams& law, const core::Limits& limits, double dt,
                             double thr2) {
  DelayedParams c{};
  c.k = law.k;
  c.q = law.q;
  c.kd = law.kd;
  c.inv = 1.0 / (1.0 + law.q);
  c.half_inv = 0.5 * c.inv;
  c.vmax = limits.v_max;
  c.neg_vmax = -limits.v_max;
  c.vmax2 = limits.v_max * limits.v_max;
  c.dt = dt;
  c.thr2 = thr2;
  return c;
}

DelayedKernel delayed_kernel(core::LawKind kind, core::SaturationKind sat, bool store) {
  const bool axis = sat == SaturationKind::kPerAxis;
  switch (kind) {
    case LawKind::kBaseline:
      if (store) return axis ? baseline_axis_store : baseline_norm_store;
      return axis ? baseline_axis : baseline_norm;
    case LawKind::kCoupled:
      if (store) return axis ? coupled_axis_store : coupled_norm_store;
      return axis ? coupled_axis : coupled_norm;
    case LawKind::kAdaptive:
      if (store) return axis ? adaptive_axis_store : adaptive_norm_store;
      return axis ? adaptive_axis : adaptive_norm;
    case LawKind::kMeet:
    case LawKind::kMeetDelay: break;  // relays: no vectorised kernel (fast_path_applies is false)
  }
  return coupled_axis;
}

}  // namespace cefc::sim::detail
