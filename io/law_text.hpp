// A law and its parameters as text, from one table of each kind's own parameters
// (coupled: q; adaptive: kd; meet: beta, vtrack), so reports, console lines and study
// labels name a law the same way.
// Inputs: core::LawParams. Outputs: text; never throws.
#pragma once

#include <string>

#include "core/laws.hpp"

namespace cefc::io {

/// The gains, the kind's own first, then k, numbers %.4g: "q = 5, k = 1",
/// "k_d = 50, k = 1", "beta = 1, v_track = 0.3, k = 1", "k = 1" (baseline).
std::string law_gains(const core::LawParams& law);

/// A short label, numbers %.6g, k left out: "baseline", "coupled q=5", "adaptive kd=50",
/// "meet beta=1 vtrack=0.3" (the studies' law column).
std::string law_label(const core::LawParams& law);

}  // namespace cefc::io
