// `cefc run`'s merge: the processes' own rows (DIR/robot_<i>.csv, written by the plant
// for robot 0 and by agent i for robot i) into one trajectory, its metrics, and the
// network counters for summary.json.
//
// Inputs: the results directory, n. Each row carries the robot's own e, E, q and V (its
// law's output, io/trajectory_csv.hpp); the merge copies them and recomputes nothing but,
// where a network is configured, the TRUE errors e_i from the rows' positions
// (core::with_true_error, as `cefc sim` does in networked runs). Outputs: rows ordered by
// step then robot (the `cefc sim` order), DIR/trajectory.csv, core::Metrics over the
// recorded grid. Errors: a missing or malformed robot file is a `problems` entry, never
// an exception (what was recorded is still merged).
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

namespace cefc::tools::run {

struct Merged {
  std::vector<io::TrajectoryRow> rows;
  std::vector<std::string> problems;  ///< robot files missing or unreadable
  std::int64_t recorded_steps = 0;    ///< set by metrics_of: grid steps with every robot
};

/// Every DIR/robot_<i>.csv (i = 0..n), rows ordered by step then robot.
Merged merge_rows(const std::filesystem::path& out, int n);

/// A restarted agent's earlier incarnation k (1, 2, ...) of one of its files:
/// "robot_2.csv" -> "robot_2.run<k>.csv", "agent_2.json" -> "agent_2.run<k>.json".
std::string incarnation_file(const std::string& file, int k);

/// Writes the merged rows to DIR/trajectory.csv (each row's own values).
void write_trajectory(const std::filesystem::path& out, const Merged& m);

/// The robot's own law output from its row (e, E, q, V as recorded).
core::LawOutput law_of(const io::TrajectoryRow& r);

/// Metrics over the recorded steps: rows grouped by step (t / dt_rec); a robot missing
/// from a step keeps its last row (realtime rows are not aligned in time). true_errors:
/// e of every robot recomputed from the rows' positions (V, q, E stay the robots' own).
/// nullopt without rows or with record.every = 0. Sets m.recorded_steps.
std::optional<core::Metrics> metrics_of(const core::Scenario& sc, double dt_rec, bool true_errors, Merged& m);

/// A JSON file, nullopt when missing or malformed.
std::optional<nlohmann::json> read_json(const std::filesystem::path& file);

/// One link's counters from its JSON object; missing fields are 0.
netem::LinkCounters counters_from_json(const nlohmann::json& c);

/// The union of the agents' agent_<i>.json "network" objects (the links into each robot).
std::map<std::string, netem::LinkCounters> agent_link_counters(const std::filesystem::path& out, int n);

}  // namespace cefc::tools::run
