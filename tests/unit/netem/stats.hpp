// Confidence intervals for the statistical tests of the impairment model.
#pragma once

#include <cmath>
#include <cstddef>
#include <vector>

namespace cefc::netem::test {

/// Two-sided 99.9 % normal quantile.
inline constexpr double kZ999 = 3.2905267314919255;

struct Interval {
  double lo, hi;
  bool contains(double x) const { return x >= lo && x <= hi; }
};

/// Wilson score interval (99.9 %) for a binomial proportion k / n.
inline Interval wilson(double k, double n, double z = kZ999) {
  const double p = k / n;
  const double d = 1.0 + z * z / n;
  const double c = (p + z * z / (2.0 * n)) / d;
  const double h = z * std::sqrt(p * (1.0 - p) / n + z * z / (4.0 * n * n)) / d;
  return {c - h, c + h};
}

/// Interval (99.9 %) for the mean of i.i.d. samples: mean +- z s / sqrt(n).
struct MeanStats {
  double mean = 0.0, var = 0.0, m4 = 0.0;
  std::size_t n = 0;
};
inline MeanStats moments(const std::vector<double>& x) {
  MeanStats s;
  s.n = x.size();
  for (double v : x) s.mean += v;
  s.mean /= static_cast<double>(s.n);
  for (double v : x) {
    const double d = v - s.mean;
    s.var += d * d;
    s.m4 += d * d * d * d;
  }
  s.var /= static_cast<double>(s.n);
  s.m4 /= static_cast<double>(s.n);
  return s;
}
/// The interval of the true mean around the sample mean.
inline Interval mean_interval(const MeanStats& s, double z = kZ999) {
  const double h = z * std::sqrt(s.var / static_cast<double>(s.n));
  return {s.mean - h, s.mean + h};
}
/// The interval of the true variance around the sample variance: var(s^2) ~ (m4 - s^4)/n.
inline Interval var_interval(const MeanStats& s, double z = kZ999) {
  const double h = z * std::sqrt((s.m4 - s.var * s.var) / static_cast<double>(s.n));
  return {s.var - h, s.var + h};
}

/// Batch means (99.9 %): for correlated sequences (Markov loss, correlated draws), the
/// mean of `batches` consecutive batch means with their sample spread.
inline Interval batch_mean_interval(const std::vector<double>& x, std::size_t batches = 100,
                                    double z = kZ999) {
  const std::size_t len = x.size() / batches;
  std::vector<double> means(batches, 0.0);
  for (std::size_t b = 0; b < batches; ++b) {
    for (std::size_t i = 0; i < len; ++i) means[b] += x[b * len + i];
    means[b] /= static_cast<double>(len);
  }
  double m = 0.0;
  for (double v : means) m += v;
  m /= static_cast<double>(batches);
  double var = 0.0;
  for (double v : means) var += (v - m) * (v - m);
  var /= static_cast<double>(batches - 1);
  const double h = z * std::sqrt(var / static_cast<double>(batches));
  return {m - h, m + h};
}

}  // namespace cefc::netem::test
