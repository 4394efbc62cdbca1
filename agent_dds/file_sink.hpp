// FileSink: the daemon's DiagnosticsSink. An earlier incarnation's robot_<i>.csv and
// agent_<i>.json in <out> (a restarted agent) are first moved aside as run<k>
// (io/incarnations.hpp), so nothing a crashed agent wrote is lost. Rows go to <out>/robot_<i>.csv
// (io/trajectory_csv.hpp, flushed at most every 100 ms and at the end); events go to the
// agent's named logger (drops and late wake-ups rate-limited to one line a second);
// the summary, with the daemon's own facts (`extra`: readiness, DDS, scheduling), goes
// to <out>/agent_<i>.json, written atomically. The JSON keys are the ones `cefc run`
// merges: robot, mode, exit_code, ready, steps, rows, wall_time_s, time_to_match_ms,
// neighbours [{robot, samples_received, dropped_nonfinite, dropped_out_of_order,
// stale_events, max_age_ms}], network {"<from>-><i>": {sent, delivered, dropped,
// duplicated, reordered, delayed[, queued_at_exit]}}, hold_periods, tail_periods,
// law_nonfinite, pose_nonfinite, foreign_samples, missed_periods, periods_without_pose;
// realtime: pose_age_at_use (percentiles, `clock`: what it assumes, clock_mismatch_samples),
// state_clock_mismatch_samples (neighbour states from a link on another clock),
// pose_triggered_periods, pose_wait_timeouts, late_events.
// Errors: std::runtime_error when a file cannot be written.
#pragma once

#include <chrono>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>

#include "agent/diagnostics.hpp"
#include "io/trajectory_csv.hpp"
#include "runtime/rate_limit.hpp"

namespace spdlog {
class logger;
}

namespace cefc::agent_dds {

using agent::DiagnosticsSink;
using agent::Event;
using agent::Row;
using agent::Summary;

class FileSink final : public DiagnosticsSink {
 public:
  FileSink(const std::filesystem::path& out_dir, int robot, std::shared_ptr<spdlog::logger> log);
  void on_row(const Row& row) override;
  void on_event(const Event& e) override;
  /// Writes agent_<i>.json: the summary's keys, then every key of `extra`.
  void on_summary(const Summary& s) override;
  nlohmann::json extra = nlohmann::json::object();
  std::int64_t rows() const { return csv_.rows(); }
  void flush() { csv_.flush(); }

 private:
  bool allow_warning() { return warn_limit_.allow(); }
  std::filesystem::path out_;
  int robot_;
  std::shared_ptr<spdlog::logger> log_;
  io::TrajectoryCsvWriter csv_;
  std::chrono::steady_clock::time_point last_flush_;
  runtime::RateLimiter warn_limit_;  // one warning line a second
};

}  // namespace cefc::agent_dds
