// The rows of a run's processes (robot_<i>.csv, written by the plant for robot 0 and by
// agent i for robot i; tools/run/records.hpp) merged into one trajectory, its metrics,
// and the network counters for summary.json: the rows half of the collect stage.
//
// Each row carries the robot's own e, E, q and V (its law's output,
// io/trajectory_csv.hpp); the merge copies them and recomputes nothing but, where a
// network is configured, the TRUE errors e_i from the rows' positions
// (core::with_true_error, as `cefc sim` does in networked runs).
//
// Order (Merged::rows, trajectory.csv): by control period, then robot 0..n, each period
// with one row of every robot (plot_run.py reads the file as periods x (n + 1)).
// Lockstep: every process records the same grid t_k = k dt, so the rows are sorted by
// (t, robot), the `cefc sim` order, bit for bit. Realtime (Grid::kPeriods): the plant
// records robot 0 on its control ticks t = k P (P = the record period), each agent on
// its own clock's grid at plant time t = k P + phase; row j of one file (one
// incarnation) belongs to period llround(t_0 / P) + llround((t_j - t_0) / P) (t_0: the
// file's first row), so the period of a row is set by the agent's own grid, not by
// rounding each t (a phase near P/2 would move rows between periods). The merged
// periods run from the first with a row of every robot to robot 0's last (or, without
// robot 0's rows, the last of any robot); a robot without a row in a period keeps its
// previous row (`held`, as in its own control loop), a second row of one robot in a
// period replaces the first (`superseded`), rows after the last period are `dropped`.
// Errors: a missing robot file, a torn last row or a malformed one are `problems`
// entries naming the file (what was read before stays merged), never exceptions.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/metrics.hpp"
#include "core/scenario.hpp"
#include "io/trajectory_csv.hpp"
#include "netem/link_model.hpp"
#include "tools/run/records.hpp"

namespace cefc::tools::run {

enum class Grid { kSteps, kPeriods };  ///< lockstep: rows on t = k dt; realtime: see above

struct Merged {
  std::vector<io::TrajectoryRow> rows;
  std::vector<std::int64_t> period;   ///< rows[j]'s period (the metrics' step)
  std::vector<std::string> problems;  ///< robot files missing, torn or unreadable
  std::int64_t recorded_steps = 0;    ///< set by metrics_of: periods with every robot
  std::int64_t held = 0, superseded = 0, dropped = 0;  ///< Grid::kPeriods (see above)
};

/// Every robot_<i>.csv (i = 0..n, and the earlier incarnations' robot_<i>.run<k>.csv) of
/// `records`, ordered as above; `period_s`: the record period (dt * record.every in
/// lockstep, every / control_hz in realtime).
Merged merge_rows(const Records& records, int n, Grid grid, double period_s);

/// Writes the merged rows to DIR/trajectory.csv (each row's own values; through
/// DIR/.trajectory.csv.partial and a rename). Throws std::runtime_error on I/O errors.
void write_trajectory(const std::filesystem::path& out, const Merged& m);

/// The robot's own law output from its row (e, E, q, V as recorded).
core::LawOutput law_of(const io::TrajectoryRow& r);

/// Metrics over the merged periods (a robot missing from a period keeps its last row).
/// true_errors: e of every robot recomputed from the rows' positions (V, q, E stay the
/// robots' own). nullopt without rows or with record.every = 0. Sets m.recorded_steps.
std::optional<core::Metrics> metrics_of(const core::Scenario& sc, double dt_rec, bool true_errors, Merged& m);

/// One link's counters from its JSON object; missing fields are 0.
netem::LinkCounters counters_from_json(const nlohmann::json& c);

/// The router's per-link counters file (Router::dump_counters): {"links": {"i->j": {...}}}.
std::map<std::string, netem::LinkCounters> router_link_counters(const nlohmann::json& j);

/// The union of the agents' counters' "network" objects (the links into each robot).
std::map<std::string, netem::LinkCounters> agent_link_counters(const std::vector<nlohmann::json>& agents);

}  // namespace cefc::tools::run
