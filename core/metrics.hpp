// Run metrics, accumulated step by step so a run needs no stored trajectory.
//
//   formation completion time: the first t_k after which every follower (i >= 2) keeps
//       |e_i| < threshold to the end of the run; empty if never (the last step violates)
//   leader IAE = sum_k |e_1(k)| dt,  leader RMS = sqrt(mean_k |e_1(k)|^2)
//   max |e_i| per robot, final |e_i|, string amplification max_i max|e_{i+1}| / max|e_i|
//   V(t) of Theorem 2, eq. (14): V = sum_i 1/2 * 1/(1+q_i) |E_i|^2
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "core/laws.hpp"

namespace cefc::core {

/// V of eq. (14) over robots 1..n of out[] (each law output carries its V_i).
inline double lyapunov_V(const LawOutput* out, int n) {
  double v = 0.0;
  for (int i = 1; i <= n; ++i) v += out[i].V;
  return v;
}

/// The law's output with e replaced by the TRUE position error of eq. (7) from the
/// actual positions. Metrics are always taken on true errors: over a delayed network
/// a robot computes e from stale neighbour samples, which hides the lag it really has.
inline LawOutput with_true_error(const LawOutput& law, const Vec2& p_pred, const Vec2& offset,
                                 const Vec2& p_self) {
  LawOutput o = law;
  o.e = position_error(p_pred, offset, p_self);
  return o;
}

struct Metrics {
  std::optional<double> formation_time_s;  ///< [s]
  double leader_iae = 0.0;                  ///< [m s]
  double leader_rms = 0.0;                  ///< [m]
  std::vector<double> max_error;            ///< max_k |e_i(k)| [m], index i = 1..n (0 unused)
  std::vector<double> final_error;          ///< |e_i| at the last step [m], index 1..n
  std::vector<double> string_ratio;         ///< max|e_{i+1}| / max|e_i|, index i = 1..n-1
  std::optional<double> string_amplification;  ///< max of string_ratio (empty for n = 1)
  double V_initial = 0.0, V_final = 0.0;    ///< eq. (14) at the first and last step [m^2]
  double V_max_increase = 0.0;              ///< max_k (V(k+1) - V(k)), <= 0 when V never grows
  std::int64_t steps = 0;
  bool finite = true;                       ///< no NaN or infinity was seen
  bool converged = false;  ///< formation completed, leader within threshold at the end, finite
};

class MetricsAccumulator {
 public:
  /// n robots (1..n), control period dt [s], completion threshold [m] (> 0).
  MetricsAccumulator(int n, double dt, double threshold);

  /// Adds step k (k = 0, 1, ... in order) from the law outputs out[1..n]. (What
  /// begin_step, add_robot for i = 1..n and end_step do, with the step's sums in
  /// registers.)
  void add(std::int64_t k, const LawOutput* out) {
    double V = 0.0;
    bool violation = false;
    double* max2 = max2_.data();
    double* final2 = final2_.data();
    for (int i = 1; i <= n_; ++i) robot(i, out[i], thr2_, max2, final2, V, violation);
    step_V_ = V;
    step_violation_ = violation;
    end_step(k);
  }

  /// The same, fused into a caller's loop: begin_step, add_robot for i = 1..n, end_step.
  void begin_step() {
    step_V_ = 0.0;
    step_violation_ = false;
  }
  void add_robot(int i, const LawOutput& o) {
    robot(i, o, thr2_, max2_.data(), final2_.data(), step_V_, step_violation_);
  }
  void end_step(std::int64_t k);

  /// The same for a structure-of-arrays caller (the simulator's vectorised kernel):
  /// begin_step, then for i = 1..n the caller does to max2_data()[i] and final2_data()[i]
  /// exactly what add_robot does (max and last |e_i|^2), and passes the step's V (summed
  /// over i = 1..n in that order) and violation flag (some i >= 2 with !(|e_i|^2 <
  /// threshold^2)) to set_step_sums; then end_step.
  double* max2_data() { return max2_.data(); }
  double* final2_data() { return final2_.data(); }
  double threshold2() const { return thr2_; }
  void set_step_sums(double V, bool violation) {
    step_V_ = V;
    step_violation_ = violation;
  }

  Metrics finish() const;

 private:
  // Robot i's share of a step: max and last |e_i|^2, the violation flag, V += V_i.
  static void robot(int i, const LawOutput& o, double thr2, double* max2, double* final2,
                    double& V, bool& violation) {
    const double e2 = o.e.squaredNorm();
    double& mx = max2[i];
    mx = e2 > mx ? e2 : mx;
    final2[i] = e2;
    violation |= (i >= 2) & !(e2 < thr2);  // NaN counts as a violation
    V += o.V;
  }

  int n_;
  double dt_, thr2_;
  std::int64_t steps_ = 0;
  std::int64_t last_violation_ = -1;  // last step with a follower at |e| >= threshold
  double iae_ = 0.0, sq_sum_ = 0.0;
  double v_prev_ = 0.0, v_first_ = 0.0, v_max_inc_ = 0.0;
  std::vector<double> max2_, final2_;
  bool finite_ = true;
  double step_V_ = 0.0;
  bool step_violation_ = false;
};

}  // namespace cefc::core
