// Named scenarios written out as structs, and the chain generator of the scenario key
// `chain`, for the code that must not depend on the working directory or read YAML
// (`cefc reproduce`, the simulator tests) and for the YAML loader itself (io/). Inputs:
// a robot count and the generator's poses and links [m, rad]. Outputs: a
// core::Scenario or its robots and formation; never throws.
#pragma once

#include <string>

#include "core/scenario.hpp"

namespace cefc::core {

/// The 6-robot staggered echelon of scenarios/chain6.yaml: its robots, its five links
/// (L [m], psi [rad]), coupled q = 1 and 100 s; every other key (the reference
/// included) is the default scenario's.
Scenario chain6_scenario();

/// Replaces s.robots and s.formation by a generated chain of n >= 1 robots after robot
/// 0: robot 0 at (0, 0, 0), robot 1 at `leader`, robot i at robot i - 1 + `step` (the
/// leader's heading), n - 1 links `link`.
void generate_chain(Scenario& s, int n, const Pose2& leader, const Vec2& step, const Link& link);

/// generate_chain with the paper's spacing (the `chain` key's defaults, checked by
/// scenario_io_test): robot i at (-4 i, 2, 0), every link L = 1 m, psi = pi/2.
void paper_chain(Scenario& s, int n);

/// The long-chain runs of docs/stability.md ("Long chains under delay"): the default
/// scenario with paper_chain(n), law `kind` (default gains), 6 n + 150 s, nothing
/// recorded, `network` on every link (empty: none).
Scenario long_chain_scenario(int n, LawKind kind, const std::string& network = "");

}  // namespace cefc::core
