// A run's complete description as plain structs with defaults (the paper's scenario).
//
// Two parts (docs/scenario.md lists every key, generated from core/scenario_schema.cpp):
//   MethodParams: what the method is: the chain (robots, formation), robot 0's reference,
//     the law and its gains, how neighbour velocities are read, the saturation, the
//     control period dt, the silent-neighbour fallback and the completion threshold the
//     method is judged by. The same values make the same follower step everywhere.
//   RunParams: how one run or deployment executes it: its length, what is recorded, the
//     plant simulated, the seed, the network emulated, the realtime rates and priority.
// `Scenario` is both (field access `sc.law`, `sc.dt`, `sc.realtime.control_hz`).
//
// dt has one meaning: the control period [s] of `cefc sim` and lockstep `cefc run` (one
// step = dt of simulated time). Realtime runs do not use it for their loops: the agents
// run at realtime.control_hz and the plant at realtime.plant_hz.
//
// check() returns every rule a value breaks as {key, value, rule}; validate() throws the
// first as std::invalid_argument "key = value (rule)". Parsed from YAML at the edge (io/).
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "core/formation.hpp"
#include "core/laws.hpp"
#include "core/neighbours.hpp"
#include "core/reference.hpp"
#include "core/saturation.hpp"
#include "core/swerve.hpp"

namespace cefc::core {

/// Where a robot's neighbour velocities come from (README, "Discrete semantics").
enum class Reading : std::uint8_t {
  kDelayed,  ///< neighbours' velocities of step k-1, as a network delivers them
  kExact,    ///< the chain solved at step k (chain_solver.hpp)
};
const char* to_string(Reading r);

enum class PlantKind : std::uint8_t { kIdeal, kSwerve };
const char* to_string(PlantKind p);
const char* to_string(PredictModel m);  ///< "reference" | "constant" (fallback.predict)

/// The scenario's `network` section, as written (netem spec strings); netem/ turns it
/// into per-link models. Empty default and no overrides or windows: a perfect network.
struct NetworkWindow {
  double from = 0.0;               ///< start [s], inclusive
  double to = 0.0;                 ///< end [s], exclusive
  std::vector<std::string> links;  ///< directed links "2->1"; empty = all links
  std::string spec;                ///< netem spec in force inside the window
};
struct NetworkSection {
  std::string default_spec;                   ///< every directed link, 0->1 included
  std::map<std::string, std::string> links;   ///< per directed link overrides, "2->1"
  std::vector<NetworkWindow> windows;
  bool empty() const { return default_spec.empty() && links.empty() && windows.empty(); }
};

/// The paper's scenario (Section 4): robot 0 (0, 0, 0), leader (-4, 2, 0), follower
/// (-8, 2, 0); L = 1, psi = pi/2; (0.3, 0) m/s until 20 s, (0, 0.3) until 40 s, then (0.3, 0).
/// (Out of line: GCC 12 warns falsely on inlined initializer lists here.)
std::vector<Pose2> paper_robots();
std::vector<Link> paper_formation();
std::vector<ReferenceSegment> paper_reference();

/// Realtime rates of the distributed run (scenario key `realtime`). These are THE
/// defaults: cefc-agent's and cefc-plant's --control-hz / --plant-hz fall back to them.
struct RealtimeRates {
  double control_hz = 50.0;  ///< agents' control loop and robot 0's state rate [Hz]
  double plant_hz = 200.0;   ///< plant integration and pose rate [Hz]
  int priority = 0;          ///< SCHED_FIFO priority of the agents (plant + 1); 0 = time-shared
};

/// The method's parameters (see the file header).
struct MethodParams {
  /// Initial poses; robots[0] is robot 0, the reference. Size n + 1.
  std::vector<Pose2> robots = paper_robots();
  /// One link per follower: links[j] belongs to robot j + 2.
  std::vector<Link> formation = paper_formation();
  std::vector<ReferenceSegment> reference = paper_reference();
  LawParams law;
  Reading reading = Reading::kDelayed;
  Limits limits;
  double dt = 0.01;         ///< control period [s] (sim and lockstep; see the header)
  double threshold = 0.05;  ///< formation completion threshold [m]
  FallbackPolicy fallback;  ///< silent-neighbour rule (neighbours.hpp)

  int n() const { return static_cast<int>(robots.size()) - 1; }
};

/// One run's or deployment's parameters (see the file header).
struct RunParams {
  double duration = 80.0;   ///< [s]
  int record_every = 1;     ///< trajectory row every N steps; 0 = none
  PlantKind plant = PlantKind::kIdeal;
  SwervePlantParams swerve;
  std::uint64_t seed = 1;   ///< one seed for the whole run
  NetworkSection network;
  RealtimeRates realtime;   ///< realtime rates and priority of agents and plant
};

/// One broken rule: the key path ("formation[1].L"), the value as text, the rule.
struct ParamError {
  std::string key;
  std::string value;
  std::string rule;
};
/// "key = value (rule)".
std::string to_string(const ParamError& e);

struct Scenario : MethodParams, RunParams {
  /// Number of control steps: round(duration / dt); INT64_MAX when that does not fit.
  std::int64_t steps() const;
  /// Every broken rule, in key order; empty when the scenario is valid.
  std::vector<ParamError> check() const;
  /// Throws std::invalid_argument with to_string(check().front()) when there is one.
  void validate() const;
};

}  // namespace cefc::core
