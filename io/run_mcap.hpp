// run.mcap: a run's trajectory as an MCAP file (io/mcap_writer.hpp) that Foxglove opens
// (docs/how-to/foxglove.md). JSON messages; log time = publish time = the step's time t_k in
// nanoseconds: robot 0's row's t (in realtime each robot's row of a period carries its own
// clock's t, kept in the control message's `t`; the step's messages share the period's
// time so that log times never decrease). Channels (message encoding "json", schema encoding "jsonschema"):
//
//   /scene        foxglove.SceneUpdate, one per recorded step: entity "robot_<i>" per
//                 robot 0..n (a cube with a heading arrow and its number; robot 0, the
//                 reference, grey), "desired" (a sphere at each follower's desired
//                 position p_i^d = p_{i-1} + L_i (cos psi_i, sin psi_i), the leader's
//                 at robot 0) and "links" (a line list p_{i-1} -- p_i, i = 1..n)
//   /reference    foxglove.SceneUpdate, one at the first step: "reference", robot 0's
//                 path from the scenario's reference profile (reference_path) as a line
//                 strip
//   /tf           foxglove.FrameTransform, one per robot per recorded step: "world" ->
//                 "robot_<i>" (translation x, y, 0; rotation about z by theta)
//   /robot_<i>/control  cefc.RobotControl, robots 1..n, one per recorded step:
//                 {t, robot, e: {x, y}, e_norm, E: {x, y}, E_norm, q, V, command: {x, y}}
//                 (trajectory.csv's columns: command is the applied velocity vx, vy)
//
// A Metadata record "cefc" holds the summary's law, n, formation_time_s, converged,
// finite, steps, git_commit. Frames are "world" (z up) and "robot_<i>".
#pragma once

#include <filesystem>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/scenario.hpp"
#include "io/mcap_writer.hpp"
#include "io/trajectory_csv.hpp"

namespace cefc::io {

/// Writes run.mcap step by step.
class RunMcapWriter {
 public:
  /// `reference_path`: robot 0's positions (the /reference line); `summary`: the run's
  /// summary.json document (for the metadata; may be null).
  RunMcapWriter(const std::filesystem::path& file, const core::Scenario& scenario,
                const std::vector<core::Vec2>& reference_path, const nlohmann::json& summary,
                McapWriter::Options options = {});
  /// The rows of one recorded step, robots 0..n in order (`rows` holds n + 1 rows).
  /// Throws std::invalid_argument when they are not one step's rows 0..n.
  void step(const std::vector<TrajectoryRow>& rows);
  void close();
  std::uint64_t messages() const { return mcap_.messages(); }

 private:
  McapWriter mcap_;
  int n_;
  std::vector<core::Vec2> offsets_;  // link offsets of robots 0..n
  std::vector<core::Vec2> reference_;
  nlohmann::json summary_;
  std::uint16_t scene_, reference_ch_, tf_;
  std::vector<std::uint16_t> control_;  // robots 1..n at [i - 1]
  bool first_ = true;
};

/// The rows of trajectory.csv gathered into steps (robots 0..n; a step is complete when
/// its robot n arrives after robots 0..n-1).
class StepRows {
 public:
  explicit StepRows(int n) : n_(n) {}
  void add(const TrajectoryRow& r);
  bool complete() const { return complete_; }
  const std::vector<TrajectoryRow>& rows() const { return rows_; }

 private:
  int n_;
  std::vector<TrajectoryRow> rows_;
  bool complete_ = false;
};

/// Robot 0's path over the run from the scenario: its start and the end of each
/// reference segment up to time.duration (robot 0 moves at each segment's velocity).
std::vector<core::Vec2> reference_path(const core::Scenario& scenario);

/// DIR/run.mcap from DIR/trajectory.csv (read once, row by row), the scenario and the
/// summary. Returns the file. Throws std::runtime_error on I/O errors.
std::filesystem::path write_run_mcap(const std::filesystem::path& dir, const core::Scenario& scenario,
                                     const nlohmann::json& summary);

/// The messages' log time for a step time [s]: round(t * 1e9) ns (t >= 0).
std::uint64_t log_time_ns(double t);

}  // namespace cefc::io
