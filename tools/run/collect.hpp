// The collect stage (plan -> launch -> collect -> report): the per-process records of a
// run (tools/run/records.hpp, from `cefc run`, deploy/hosts/launch.sh, a pod, compose,
// systemd units) -> one run: the merged rows (tools/run/merge.hpp), the metrics, and
// summary.json's RunInfo (io/results.hpp). A pure function of the records: `cefc run`
// calls it on its directory with its LaunchRecord, `cefc collect DIR` on any
// directory (with DIR/launch.json when `cefc run` wrote it), so both give the same
// summary.json.
//
// What it reads: robot_<i>.csv (rows), plant.json ("mode", "steps": plant periods;
// "safety"."events"), agent_<i>.json (counters, "network" links, "mode"),
// agent_<i>.run<k>.json (a restarted agent's earlier counters), router.json (packet
// level), launch.json (the launcher's facts; tools/run/launch.hpp). Without launch.json
// the mode is plant.json's (else agent_1.json's), the net "packet" when router.json is
// there, and a process whose counters say "exit_code" != 0 fails the run.
// `steps` (summary.json): control steps completed, plant periods / (plant_hz /
// control_hz) in realtime, the plant's steps in lockstep, the recorded periods without
// plant.json. Metrics are on TRUE errors whenever a network is configured (a network
// section, or --net packet): e_i recomputed from the merged rows' positions, as `cefc
// sim` does; realtime without a network keeps the robots' own e (rows of neighbours
// are up to one control period apart, and that skew, v * 20 ms, would count as error).
// summary.json "events" (io/run_events.hpp): each process's counters per process and in
// totals; agent_restarts for each earlier incarnation. Problems (a missing, torn or
// unreadable record, named by file) fail the run ("records incomplete: ...") but never
// stop the collection: what was complete is still reported.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/metrics.hpp"
#include "core/scenario.hpp"
#include "io/results.hpp"
#include "tools/run/launch_record.hpp"
#include "tools/run/merge.hpp"
#include "tools/run/records.hpp"

namespace cefc::tools::run {

struct CollectedRun {
  core::Scenario scenario;
  Merged merged;
  std::optional<core::Metrics> metrics;
  io::RunInfo info;                    ///< summary.json's (command, steps, events, network, extra)
  std::vector<std::string> problems;   ///< every record problem, named by file
  std::string mode = "lockstep";
  bool failed = false, interrupted = false;
  std::string error;                   ///< the first failure (launch, records, a process)
  std::int64_t attacks = 0;            ///< events of attack kinds
  std::optional<LaunchRecord> launch;  ///< when the launcher's record was there
};

/// launch.json of `records`, nullopt without one. Throws std::invalid_argument naming
/// the file and the field when it is not a launch record.
std::optional<LaunchRecord> launch_record_of(const Records& records);

/// The run of `records` for scenario `sc` (see above), with launch.json's facts when it
/// is there. Throws as launch_record_of.
CollectedRun collect_run(const core::Scenario& sc, const Records& records);

}  // namespace cefc::tools::run
