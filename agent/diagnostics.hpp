// Diagnostics of one robot's control loop, handed to a sink instead of written by the
// loop: rows (the trajectory, robot_<i>.csv), events (log lines) and the summary at the
// end of a run (agent_<i>.json). The daemon's FileSink (agent_dds/file_sink.hpp) writes the
// files `cefc run` merges; MemorySink keeps everything for tests and embeddings.
// Sinks never throw into the loop except FileSink on a write error (disk full), which
// ends the daemon with an error.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include "core/laws.hpp"
#include "core/types.hpp"
#include "runtime/latency_histogram.hpp"

namespace cefc::agent {

enum class TimeMode : std::uint8_t { kLockstep, kRealtime };

/// Per-neighbour counters (NeighbourTracker).
struct NeighbourCounters {
  std::int64_t received = 0;              ///< state samples from it, finite or not
  std::int64_t dropped_nonfinite = 0;     ///< dropped: a non-finite pose or velocity
  std::int64_t dropped_out_of_order = 0;  ///< dropped: tick not increasing (per writer)
  std::int64_t foreign_writer = 0;        ///< dropped: not the pinned writer of the robot
  std::int64_t wrong_partition = 0;       ///< dropped: read in another robot's partition
  std::int64_t implausible = 0;           ///< dropped: outside the scenario's StateBounds
  std::int64_t writer_restarts = 0;       ///< new writers pinned after the old one was lost
  std::int64_t writer_losses = 0;         ///< times its pinned writer was lost
  std::int64_t stale_events = 0;          ///< times the robot entered hold/tail for it
  std::int64_t max_age_ns = 0;            ///< realtime: oldest held sample at use, by its stamp [ns]
};

/// One recorded row (robot_<i>.csv, io/trajectory_csv.hpp columns).
struct Row {
  double t = 0.0;                       ///< lockstep: k dt; realtime: plant time [s]
  int robot = 0;
  core::Pose2 pose;
  core::Vec2 v = core::Vec2::Zero();    ///< applied (saturated) velocity [m/s]
  core::LawOutput law;
};

enum class EventKind : std::uint8_t {
  kWriterLost,        ///< robot, text = why
  kWriterBack,        ///< robot
  kDroppedNonFinite,  ///< robot
  kDroppedOutOfOrder, ///< robot, a = tick, b = newest accepted tick
  kHold,              ///< robot = the silent predecessor
  kTail,              ///< robot = the silent follower
  kNormal,            ///< neighbours back
  kLate,              ///< a = late [us], b = periods skipped
  kTimeout,           ///< text = what was waited for, a = tick
  kPeerGone,          ///< text = what was waited for, a = tick
  kSendFailed,        ///< text = "state" | "command", a = tick
  kForeignWriter,     ///< robot: a sample of a second live writer, dropped
  kImplausible,       ///< robot: a sample outside the plausibility bounds, dropped
  kWrongPartition,    ///< robot = the claimed one, a = the partition's robot: dropped
  kWriterRestart,     ///< robot: a new writer pinned after the old one was lost
  kStopRejected,      ///< a stop tick not from the plant's writer, ignored
  kPlantSilent,       ///< a = silent for [ms], b = the bound [ms]; robot stopped
  kPredictionMiss,    ///< lockstep, a = tick: the plant's pose was not the model's
  kForeignPose,       ///< a = how many poses not from the plant's pose writer were dropped
  kImplausiblePose,   ///< a = the pose's tick, b = the bound: beyond the plant's clock, dropped
};

struct Event {
  EventKind kind;
  int robot = -1;
  std::int64_t a = 0, b = 0;
  const char* text = "";  ///< a static string
};

struct LateEvent {
  double t_s = 0.0;           ///< since the loop started [s]
  std::int64_t late_us = 0;   ///< how late the period tick was taken [us]
  std::int64_t skipped = 0;   ///< periods skipped
};

struct NeighbourReport {
  int robot = -1;
  NeighbourCounters counters;
};

/// The sample-level network's counters of one link (netem::LinkCounters' own).
struct LinkCounters {
  std::uint64_t sent = 0;        ///< samples offered to the link
  std::uint64_t delivered = 0;   ///< copies released (sent + duplicated - dropped)
  std::uint64_t dropped = 0;     ///< copies lost (loss or queue limit)
  std::uint64_t duplicated = 0;  ///< extra copies created
  std::uint64_t reordered = 0;   ///< copies sent at once by the reorder rule
  std::uint64_t delayed = 0;     ///< copies released after the step/time they were sent
};

/// The sample-level network's counters of one link into the robot.
struct LinkReport {
  int from = -1, to = -1;
  LinkCounters counters;
  std::optional<std::size_t> queued_at_exit;  ///< realtime: copies not released at exit
};

/// What a loop knows at the end of its run (the daemon adds DDS and process facts).
struct Summary {
  int robot = 0;
  TimeMode mode = TimeMode::kLockstep;
  int exit_code = 0;
  std::int64_t steps = 0;
  std::vector<NeighbourReport> neighbours;  ///< predecessor, then follower (if any)
  std::vector<LinkReport> links;            ///< empty without a network section
  std::int64_t hold_periods = 0, tail_periods = 0, law_nonfinite = 0;
  std::int64_t pose_nonfinite = 0, foreign_samples = 0;
  std::int64_t missed_periods = 0, periods_without_pose = 0;
  std::int64_t rejected_stop_ticks = 0;  ///< stop ticks from a writer not the plant's
  std::int64_t foreign_poses = 0;        ///< poses not from the plant's pose writer (or another robot's)
  std::int64_t implausible_poses = 0;    ///< poses whose tick is beyond the plant's clock
  // Set by the daemon's readiness checks (agent/agent.hpp): it refused to start.
  std::int64_t foreign_plant_announcements = 0;  ///< more plants than one announced this robot
  std::int64_t scenario_mismatches = 0;          ///< the plant announced another method hash
  /// The loop stopped its robot (zero command) because the plant was silent for longer
  /// than the bound, or gone (kPeerGone); the bound [ms] that was exceeded (0: gone).
  bool plant_silent = false;
  std::int64_t plant_silent_ms = 0;
  // lockstep only (LockstepDriver): states sent one step early with the model's pose,
  // and the poses the plant reported otherwise (after the first, none is predicted)
  std::int64_t predicted_states = 0;
  std::int64_t prediction_misses = 0;
  // realtime only
  runtime::LatencyHistogram pose_age_ns;  ///< a new pose's age when the loop used it [ns], bounded space
  /// New poses whose age on this clock was negative or > 10 s: the plant's stamp is
  /// another clock (another host's CLOCK_MONOTONIC); not in pose_age_ns.
  std::int64_t pose_age_clock_mismatch = 0;
  /// Neighbour states from a link on another clock (its fastest trip negative or over
  /// RealtimeLoop::kSameClockMaxNs): their stamps moved onto this clock.
  std::int64_t state_clock_mismatch = 0;
  std::int64_t pose_triggered = 0;        ///< periods stepped on a fresh pose
  std::int64_t pose_wait_timeouts = 0;    ///< no fresh pose in time: the held one used
  std::vector<LateEvent> late_events;     ///< the first kMaxLateEvents misses
  static constexpr std::size_t kMaxLateEvents = 10000;
};

class DiagnosticsSink {
 public:
  virtual ~DiagnosticsSink() = default;
  virtual void on_row(const Row& row) = 0;
  virtual void on_event(const Event& /*e*/) {}
  virtual void on_summary(const Summary& s) = 0;
};

/// Keeps rows, events and the last summary in memory.
class MemorySink final : public DiagnosticsSink {
 public:
  void on_row(const Row& row) override { rows.push_back(row); }
  void on_event(const Event& e) override { events.push_back(e); }
  void on_summary(const Summary& s) override { summary = s; }
  std::vector<Row> rows;
  std::vector<Event> events;
  std::optional<Summary> summary;
};

}  // namespace cefc::agent
