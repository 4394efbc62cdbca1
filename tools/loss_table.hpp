// The loss table of `cefc reproduce` (docs/fallback.md, docs/assumption1.md): formation
// time under sample loss with the old default fallback (silent_after 3, no prediction),
// the constant-velocity prediction while alive (fallback.predict: constant) and the
// default (core::FallbackPolicy: the reference-aware prediction while alive), on the
// paper's scenario and the 6-robot chain of scenarios/chain6.yaml, for the baseline and
// coupled q = 1 and 5; networks: none, `loss 50%`, `loss gemodel 5% 20%` on every link;
// seeds 1-5 (min-max). Output: a markdown section on `md`, the numbers in doc["loss"].
#pragma once

#include <ostream>

#include <nlohmann/json.hpp>

#include "core/scenario.hpp"

namespace cefc::tools {

/// Runs the grid (198 in-process runs, a few seconds) and writes the table.
void write_loss_table(std::ostream& md, nlohmann::json& doc);

}  // namespace cefc::tools
