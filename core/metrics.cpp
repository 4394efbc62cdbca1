#include "core/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace cefc::core {

MetricsAccumulator::MetricsAccumulator(int n, double dt, double threshold)
    : n_(n), dt_(dt), thr2_(threshold * threshold) {
  if (n < 1) throw std::invalid_argument("metrics: n = " + std::to_string(n) + " (must be >= 1)");
  if (!(threshold > 0.0)) {
    throw std::invalid_argument("metrics.threshold = " + std::to_string(threshold) + " (must be > 0)");
  }
  max2_.assign(static_cast<size_t>(n) + 1, 0.0);
  final2_.assign(static_cast<size_t>(n) + 1, 0.0);
  v_max_inc_ = -std::numeric_limits<double>::infinity();
}

void MetricsAccumulator::end_step(std::int64_t k) {
  if (step_violation_) last_violation_ = k;
  if (!std::isfinite(step_V_)) finite_ = false;  // any non-finite E makes V non-finite
  const double e1 = std::sqrt(final2_[1]);
  iae_ += e1 * dt_;
  sq_sum_ += final2_[1];
  if (steps_ == 0) {
    v_first_ = step_V_;
  } else {
    v_max_inc_ = std::max(v_max_inc_, step_V_ - v_prev_);
  }
  v_prev_ = step_V_;
  steps_ = k + 1;
}

Metrics MetricsAccumulator::finish() const {
  Metrics m;
  m.steps = steps_;
  m.finite = finite_;
  m.leader_iae = iae_;
  m.leader_rms = steps_ > 0 ? std::sqrt(sq_sum_ / static_cast<double>(steps_)) : 0.0;
  m.max_error.assign(max2_.size(), 0.0);
  m.final_error.assign(final2_.size(), 0.0);
  for (size_t i = 1; i < max2_.size(); ++i) {
    m.max_error[i] = std::sqrt(max2_[i]);
    m.final_error[i] = std::sqrt(final2_[i]);
  }
  if (n_ >= 2) {
    m.string_ratio.assign(static_cast<size_t>(n_), 0.0);
    double amp = 0.0;
    for (int i = 1; i < n_; ++i) {
      const double r = m.max_error[i] > 0 ? m.max_error[i + 1] / m.max_error[i]
                                          : std::numeric_limits<double>::infinity();
      m.string_ratio[i] = r;
      amp = std::max(amp, r);
    }
    m.string_amplification = amp;
  }
  if (steps_ > 0 && last_violation_ < steps_ - 1) {
    m.formation_time_s = step_time(last_violation_ + 1, dt_);
  }
  m.V_initial = v_first_;
  m.V_final = v_prev_;
  m.V_max_increase = steps_ > 1 ? v_max_inc_ : 0.0;
  m.converged = finite_ && m.formation_time_s.has_value() && final2_[1] < thr2_;
  return m;
}

}  // namespace cefc::core
