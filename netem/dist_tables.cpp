#include "netem/dist_tables.hpp"

#include <algorithm>
#include <cmath>

namespace cefc::netem {
namespace {

constexpr int kSteps = 16384;  // the generators' TABLESIZE: every 4th entry is kept

double normal_cdf(double x) { return .5 + .5 * std::erf(x / std::sqrt(2.0)); }

int clamp16(int v) { return std::clamp(v, -32768, 32767); }

// Inverse normal CDF on kSteps+1 points by scanning x in the generator's step of 5e-5
// (the last x that rounds to each index wins), so the rounding matches the files.
std::vector<double> inverse_normal() {
  std::vector<double> inv(kSteps + 1, 0.0);
  for (double x = -10.0; x < 10.05; x += .00005) {
    const int i = static_cast<int>(std::rint(kSteps * normal_cdf(x)));
    inv[static_cast<std::size_t>(i)] = x;
  }
  return inv;
}

int pareto_value(int i) {  // i counts 65536 down to 16 in steps of 16
  double d = static_cast<double>(i) / 65536.0;
  d = 1.0 / std::pow(d, 1.0 / 3.0);
  d -= 1.5;
  d *= (4.0 / 3.0) * static_cast<double>(kDistScale);
  d = std::min(d, 32767.0);
  return static_cast<int>(std::rint(d));
}

std::vector<std::int16_t> make(Distribution dist) {
  std::vector<std::int16_t> t;
  if (dist == Distribution::kUniform) return t;
  t.reserve(kDistTableSize);
  std::vector<double> inv;
  if (dist != Distribution::kPareto) inv = inverse_normal();
  for (int k = 0; k < static_cast<int>(kDistTableSize); ++k) {
    const int i = 4 * k;
    int value = 0;
    const int par = pareto_value(65536 - 16 * k);
    if (dist == Distribution::kPareto) {
      value = par;
    } else {
      // paretonormal.c mixes the unclamped normal value; normal.c clamps it.
      const int norm = static_cast<int>(
          std::rint(inv[static_cast<std::size_t>(i)] * static_cast<double>(kDistScale)));
      value = dist == Distribution::kNormal ? norm : (norm + 3 * par) / 4;
    }
    t.push_back(static_cast<std::int16_t>(clamp16(value)));
  }
  return t;
}

}  // namespace

const std::vector<std::int16_t>& distribution_table(Distribution d) {
  static const std::vector<std::int16_t> kEmpty;
  static const std::vector<std::int16_t> kNormal = make(Distribution::kNormal);
  static const std::vector<std::int16_t> kPareto = make(Distribution::kPareto);
  static const std::vector<std::int16_t> kParetoNormal = make(Distribution::kParetoNormal);
  switch (d) {
    case Distribution::kNormal: return kNormal;
    case Distribution::kPareto: return kPareto;
    case Distribution::kParetoNormal: return kParetoNormal;
    case Distribution::kUniform: break;
  }
  return kEmpty;
}

}  // namespace cefc::netem
