// The one scenario loader: YAML text -> core::Scenario, validated once.
//
// Keys (every one optional; a missing key keeps the core::Scenario default, which is
// the paper's scenario):
//
//   robots:    [[x, y, theta], ...]        initial poses [m, m, rad]; robots[0] is robot 0
//                                          (the reference); theta may be left out (0)
//   formation: [{L, psi}, ...]             one link per follower (robots 2..n) [m, rad]
//   chain:     {n, spacing, psi, leader, step}
//                                          generator instead of robots/formation: robot 0 at
//                                          (0, 0, 0), robot 1 at `leader` (default
//                                          [-4, 2, 0]), robot i at robot i-1 + `step`
//                                          (default [-4, 0], the paper's spacing), and n-1
//                                          identical links {L: spacing (1.0), psi: psi
//                                          (pi/2)}; n defaults to 2 (the paper's chain)
//   reference: [{until, v: [vx, vy]}, ...] robot 0's piecewise-constant velocity; `until`
//                                          [s] exclusive, left out on the last segment only
//   law:       {name: baseline|coupled|adaptive, q, k, kd}
//   reading:   delayed | exact
//   limits:    {v_max, saturation: per_axis | norm}      v_max may be .inf
//   time:      {dt, duration}               [s]
//   metrics:   {threshold}                  [m]
//   record:    {every}                      trajectory row every N steps; 0 = none
//   plant:     {model: ideal|swerve, wheelbase, track, wheel_speed_max, steer_rate_max,
//               k_theta}
//   seed:      unsigned integer
//   fallback:  {silent_after: N}            control periods without a new neighbour sample
//                                          before that neighbour counts as silent (>= 0,
//                                          core/neighbours.hpp); used with a network
//   realtime:  {control_hz, plant_hz}       [Hz] > 0, default {50, 200}: the realtime
//                                          rates of cefc-agent and cefc-plant (their
//                                          --control-hz / --plant-hz override them);
//              priority: 0..98, default 0: SCHED_FIFO priority of every agent in
//                                          realtime (the plant P + 1); 0 = time-shared
//   network:   {default: SPEC, links: {"2->1": SPEC, ...},
//               windows: [{from, to, links: all | ["2->1", ...], spec: SPEC}, ...]}
//              SPEC strings are kept as written (netem/ parses them); links are directed
//              "from->to" between neighbours, to in 1..n.
//
// Every error is one line, thrown as std::invalid_argument, starting with the source
// (file name, or the --set that caused it), naming the key path, the value and what is
// allowed, e.g.
//   scenario.yaml: law.q = -1 (must be a finite number > 0)
//   scenario.yaml: unknown key "law.gain" (allowed: name, q, k, kd)
//   scenario.yaml: time.dt = "fast" (expected a number)
//   --set law.gain=3: unknown key "law.gain" (allowed: name, q, k, kd)
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/scenario.hpp"

namespace cefc::io {

/// Loads and validates a scenario file. `overrides` are "key.path=value" strings (the
/// CLI's --set), applied to the YAML tree before conversion in order; the value is
/// parsed as YAML (`law.q=10`, `law.name=adaptive`, `robots=[[0,0,0],[-4,2,0]]`,
/// `formation[0].psi=0`, `network.links.2->1=loss 5%`). Throws std::invalid_argument.
core::Scenario load_scenario(const std::string& path,
                             const std::vector<std::string>& overrides = {});

/// As load_scenario, from YAML (or JSON) text; `source` names it in error messages.
core::Scenario load_scenario_string(const std::string& yaml_text,
                                    const std::vector<std::string>& overrides = {},
                                    const std::string& source = "scenario");

/// The scenario as YAML in the format above, every key written, doubles in shortest
/// round-trip form: load_scenario_string(scenario_to_yaml(s)) reproduces s exactly.
std::string scenario_to_yaml(const core::Scenario& s);

/// The same tree as JSON (for summary.json); also loadable by load_scenario_string.
/// An infinite v_max is written as the string "inf".
nlohmann::ordered_json scenario_to_json(const core::Scenario& s);

}  // namespace cefc::io
