// The one scenario loader: YAML text -> core::Scenario, validated once, and its echoes.
//
// Every key, its type, default, range, unit and meaning is in one table,
// core/scenario_schema.cpp; docs/scenario.md is generated from it (scenario_reference_md).
//
// Every mistake of a file is reported at once, in the file's order: one
// std::invalid_argument whose message has one line per mistake (at most 20, then
// "... and N more mistakes"). Each line starts with the source -- the file name with the
// line and column of the value or key, or the --set that caused it -- and names the key
// path, the value and what is allowed, e.g.
//   scenario.yaml:1:10: law.q = -1 (must be a finite number > 0)
//   scenario.yaml:2:7: unknown key "law.gain" (allowed: name, q, k, kd, beta, vtrack)
//   scenario.yaml:2:7: unknown key "law.kk" (did you mean "k"? allowed: name, q, k, kd, beta, vtrack)
//   scenario.yaml:3:12: time.dt = "fast" (expected a number)
//   --set law.gain=3: unknown key "law.gain" (allowed: name, q, k, kd, beta, vtrack)
// A rule between keys (Scenario::check) is a mistake too, except beside a key of its
// section that has a mistake of its own (that key kept its default). YAML syntax errors
// and --set paths that name no key stop at the first (one line, with its place).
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
/// A directory or a file without keys is rejected (write `{}` for the defaults).
core::Scenario load_scenario(const std::string& path,
                             const std::vector<std::string>& overrides = {});

/// As load_scenario, from YAML (or JSON) text; `source` names it in error messages.
core::Scenario load_scenario_string(const std::string& yaml_text,
                                    const std::vector<std::string>& overrides = {},
                                    const std::string& source = "scenario");

/// The scenario as YAML, every key written (chain as the robots and formation it made),
/// doubles in shortest
/// round-trip form: load_scenario_string(scenario_to_yaml(s)) reproduces s exactly.
std::string scenario_to_yaml(const core::Scenario& s);

/// The same tree as JSON (for summary.json); also loadable by load_scenario_string.
/// An infinite v_max is written as the string "inf".
nlohmann::ordered_json scenario_to_json(const core::Scenario& s);

/// docs/scenario.md: every key of the table, by part (method, run, chain generator).
std::string scenario_reference_md();

}  // namespace cefc::io
