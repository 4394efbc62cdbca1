// Delay distribution tables: inverse CDFs of 4096 int16 values scaled by
// kDistScale = 8192 (NETEM_DIST_SCALE), generated in code the way iproute2's
// netem/normal.c, pareto.c and paretonormal.c generate Debian's
// /usr/lib/x86_64-linux-gnu/tc/{normal,pareto,paretonormal}.dist (the unit test checks
// them value for value when the files are present).
//   normal:       N(0,1) * 8192, clamped to int16
//   pareto:       a = 3, (x^-1/3 - 1.5) * 4/3 * 8192 (x from 1 down to 1/4096), max 32767
//   paretonormal: (normal + 3 pareto) / 4 (integer division)
#pragma once

#include <cstdint>
#include <vector>

#include "netem/spec.hpp"

namespace cefc::netem {

inline constexpr std::int64_t kDistScale = 8192;
inline constexpr std::size_t kDistTableSize = 4096;

/// The table of a distribution (empty for kUniform). Built once, thread-safe.
const std::vector<std::int16_t>& distribution_table(Distribution d);

}  // namespace cefc::netem
