// The delay table of `cefc reproduce` (docs/stability.md, "Long chains under delay"):
// the baseline, the meet law and meet_delay at n = 20 and 50 on the paper's spacing and
// reference profile (k = 1, dt = 0.01 s, per-axis saturation 1 m/s, threshold 0.05 m,
// 6 n + 150 s), without a network and with every directed link impaired alike by
// `delay 20ms`, `delay 50ms 10ms` and `delay 20ms loss 30%` (seed 1). Output: a markdown
// section on `md` (formation time, converged, final |e_1|, meet_delay against the
// baseline) and the numbers in doc["beyond"]["delay"].
#pragma once

#include <ostream>

#include <nlohmann/json.hpp>

namespace cefc::tools {

/// Runs the grid (24 in-process runs, about 30 s on one core) and writes the table.
void write_delay_table(std::ostream& md, nlohmann::json& doc);

}  // namespace cefc::tools
