// A run's complete description as a plain struct with defaults (the paper's scenario).
// Parsed from YAML at the edge (config/); validate() checks every value once.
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

/// Realtime rates of the distributed run (scenario key `realtime`): the defaults of
/// cefc-agent's --control-hz and cefc-plant's --plant-hz / --control-hz, so one
/// `--set realtime.plant_hz=50` reaches every process. Unused by lockstep and `cefc sim`.
struct RealtimeRates {
  double control_hz = 50.0;  ///< agents' control loop and robot 0's state rate [Hz]
  double plant_hz = 200.0;   ///< plant integration and pose rate [Hz]
  /// SCHED_FIFO priority of every agent (the plant gets priority + 1): 0 = the normal
  /// time-sharing scheduler (default); 1..98 needs root or CAP_SYS_NICE (a process that
  /// is refused warns and runs time-shared). Keeps a large chain's periods on time on a
  /// loaded host. [0, 98]
  int priority = 0;
};

struct Scenario {
  /// Initial poses; robots[0] is robot 0, the reference. Size n + 1.
  std::vector<Pose2> robots = paper_robots();
  /// One link per follower: links[j] belongs to robot j + 2.
  std::vector<Link> formation = paper_formation();
  std::vector<ReferenceSegment> reference = paper_reference();
  LawParams law;
  Reading reading = Reading::kDelayed;
  Limits limits;
  double dt = 0.01;         ///< control period [s]
  double duration = 80.0;   ///< [s]
  double threshold = 0.05;  ///< formation completion threshold [m]
  int record_every = 1;     ///< trajectory row every N steps; 0 = none
  PlantKind plant = PlantKind::kIdeal;
  SwervePlantParams swerve;
  std::uint64_t seed = 1;   ///< one seed for the whole run
  NetworkSection network;
  FallbackPolicy fallback;  ///< silent-neighbour rule (neighbours.hpp)
  RealtimeRates realtime;   ///< realtime rates of agents and plant

  int n() const { return static_cast<int>(robots.size()) - 1; }
  /// Number of control steps: round(duration / dt).
  std::int64_t steps() const;
  /// Throws std::invalid_argument naming the key, the value and what is allowed.
  void validate() const;
};

}  // namespace cefc::core
