#include "agent_dds/file_sink.hpp"

#include <spdlog/spdlog.h>

#include "agent/samples.hpp"
#include "io/incarnations.hpp"
#include "io/run_events.hpp"
#include "netem/network.hpp"
#include "runtime/files.hpp"
#include "runtime/json_blocks.hpp"

namespace cefc::agent_dds {

using namespace agent;  // the diagnostics types

namespace {

// The out directory, made, with an earlier incarnation's records moved aside (logged).
const std::filesystem::path& prepared(const std::filesystem::path& out_dir, int robot, spdlog::logger& log) {
  std::filesystem::create_directories(out_dir);
  if (const int k = io::set_aside_earlier(out_dir, robot); k > 0) {
    log.info("an earlier incarnation's records in {} kept as robot_{}.run{}.csv / agent_{}.run{}.json",
             out_dir.string(), robot, k, robot, k);
  }
  return out_dir;
}

}  // namespace

FileSink::FileSink(const std::filesystem::path& out_dir, int robot,
                   std::shared_ptr<spdlog::logger> log)
    : out_(prepared(out_dir, robot, *log)),
      robot_(robot),
      log_(std::move(log)),
      csv_(out_dir / ("robot_" + std::to_string(robot) + ".csv")),
      last_flush_(std::chrono::steady_clock::now()) {}

void FileSink::on_row(const Row& row) {
  csv_.write_row(row.t, row.robot, row.pose, row.v, row.law);
  const auto now = std::chrono::steady_clock::now();
  if (now - last_flush_ >= std::chrono::milliseconds(100)) {
    csv_.flush();
    last_flush_ = now;
  }
}

void FileSink::on_event(const Event& e) {
  switch (e.kind) {
    case EventKind::kWriterLost: log_->warn("robot {} lost: {}", e.robot, e.text); break;
    case EventKind::kWriterBack: log_->info("robot {} is back", e.robot); break;
    case EventKind::kDroppedNonFinite:
      if (allow_warning()) log_->warn("dropped a non-finite state sample of robot {}", e.robot);
      break;
    case EventKind::kDroppedOutOfOrder:
      if (allow_warning()) {
        log_->warn("dropped out-of-order state of robot {}: tick {} after {}", e.robot, e.a, e.b);
      }
      break;
    case EventKind::kHold:
      log_->warn("predecessor robot {} silent: holding position, commanding zero", e.robot);
      break;
    case EventKind::kTail: log_->warn("follower robot {} silent: acting as the tail (eq. 13)", e.robot); break;
    case EventKind::kNormal: log_->info("neighbours back: normal mode"); break;
    case EventKind::kLate:
      if (allow_warning()) log_->warn("control loop late by {} us: skipped {} periods", e.a, e.b);
      break;
    case EventKind::kTimeout: log_->error("timeout waiting for {} of tick {}", e.text, e.a); break;
    case EventKind::kPeerGone:
      log_->error("the plant disappeared while waiting for {} of tick {}", e.text, e.a);
      break;
    case EventKind::kSendFailed: log_->error("{} write of tick {} failed", e.text, e.a); break;
    case EventKind::kForeignWriter:
      if (allow_warning()) {
        log_->warn("dropped a state of robot {} from a second live writer (not the pinned one)", e.robot);
      }
      break;
    case EventKind::kImplausible:
      if (allow_warning()) log_->warn("dropped an implausible state of robot {} (tick {})", e.robot, e.a);
      break;
    case EventKind::kWrongPartition:
      if (allow_warning()) {
        if (e.a == StateSample::kNoRobotPartition) {
          log_->warn("dropped a state claiming robot {} from a writer in no robot/<j> partition", e.robot);
        } else if (e.a == StateSample::kAnyPartition) {
          log_->warn("dropped a state claiming robot {} from a writer in another robot's partition", e.robot);
        } else {
          log_->warn("dropped a state claiming robot {} read in robot {}'s partition", e.robot, e.a);
        }
      }
      break;
    case EventKind::kWriterRestart: log_->info("robot {} restarted: its new writer is pinned", e.robot); break;
    case EventKind::kStopRejected:
      if (allow_warning()) log_->warn("ignored a stop tick not from the plant's writer (at tick {})", e.a);
      break;
    case EventKind::kPlantSilent:
      if (e.b > 0) {
        log_->error("the plant has been silent for {} ms (bound {} ms): robot stopped (zero command), exiting 1",
                    e.a, e.b);
      } else {
        log_->error("the plant is gone: robot stopped (zero command), exiting 1");
      }
      break;
    case EventKind::kForeignPose:
      log_->error("dropped {} pose(s) of robot {} not from the plant's pose writer (forged: an attack)", e.a, e.robot);
      break;
    case EventKind::kImplausiblePose:
      log_->error("dropped a pose of robot {} with tick {}, beyond the plant's clock (at most {}): forged, an attack",
                  e.robot, e.a, e.b);
      break;
    case EventKind::kPredictionMiss:
      log_->warn("the plant's pose of tick {} is not the one the robot's model gave (its command was "
                 "not applied as sent, or the plant runs another scenario): the neighbours used the "
                 "model's pose at that tick; states now follow the measured poses",
                 e.a);
      break;
  }
}

void FileSink::on_summary(const Summary& s) {
  csv_.flush();
  const bool rt = s.mode == TimeMode::kRealtime;
  nlohmann::json j;
  j["robot"] = s.robot;
  j["mode"] = rt ? "realtime" : "lockstep";
  j["exit_code"] = s.exit_code;
  j["steps"] = s.steps;
  j["rows"] = csv_.rows();
  nlohmann::json nbs = nlohmann::json::array();
  for (const auto& n : s.neighbours) {
    nbs.push_back({{"robot", n.robot},
                   {"samples_received", n.counters.received},
                   {"dropped_nonfinite", n.counters.dropped_nonfinite},
                   {"dropped_out_of_order", n.counters.dropped_out_of_order},
                   {"stale_events", n.counters.stale_events},
                   {"max_age_ms", 1e-6 * static_cast<double>(n.counters.max_age_ns)}});
  }
  j["neighbours"] = nbs;
  NeighbourCounters sum;
  std::int64_t restarts = 0, losses = 0;
  for (const auto& n : s.neighbours) {
    sum.foreign_writer += n.counters.foreign_writer;
    sum.wrong_partition += n.counters.wrong_partition;
    sum.implausible += n.counters.implausible;
    sum.dropped_nonfinite += n.counters.dropped_nonfinite;
    sum.dropped_out_of_order += n.counters.dropped_out_of_order;
    restarts += n.counters.writer_restarts;
    losses += n.counters.writer_losses;
  }
  using io::event_key;
  using K = io::EventKind;
  nlohmann::json ev = {{event_key(K::kForeignWriterSamples), sum.foreign_writer},
                       {event_key(K::kForeignPartitionSamples), sum.wrong_partition},
                       {event_key(K::kImplausibleSamples), sum.implausible},
                       {event_key(K::kNonfiniteSamples), sum.dropped_nonfinite},
                       {event_key(K::kOutOfOrderSamples), sum.dropped_out_of_order},
                       {event_key(K::kForeignRobotSamples), s.foreign_samples},
                       {event_key(K::kWriterRestarts), restarts},
                       {event_key(K::kWriterLosses), losses},
                       {event_key(K::kRejectedStopTicks), s.rejected_stop_ticks},
                       {event_key(K::kNonfinitePoses), s.pose_nonfinite},
                       {event_key(K::kForeignPoses), s.foreign_poses},
                       {event_key(K::kImplausiblePoses), s.implausible_poses},
                       {event_key(K::kForeignPlantAnnouncements), s.foreign_plant_announcements},
                       {event_key(K::kScenarioMismatches), s.scenario_mismatches},
                       {event_key(K::kPlantSilent), s.plant_silent ? 1 : 0}};
  // A fault: the plant moved otherwise than the model.
  if (!rt) ev[event_key(K::kPredictionMisses)] = s.prediction_misses;
  j["events"] = ev;  // counters only (io/run_events.hpp): the bound is beside them
  if (s.plant_silent) j["plant_silent_bound_ms"] = s.plant_silent_ms;
  nlohmann::json links = nlohmann::json::object();
  for (const auto& l : s.links) {
    const auto& c = l.counters;
    nlohmann::json o = {{"sent", c.sent},           {"delivered", c.delivered},
                        {"dropped", c.dropped},     {"duplicated", c.duplicated},
                        {"reordered", c.reordered}, {"delayed", c.delayed}};
    if (l.queued_at_exit) o["queued_at_exit"] = *l.queued_at_exit;
    links[netem::link_key(l.from, l.to)] = std::move(o);
  }
  j["network"] = links;
  j["hold_periods"] = s.hold_periods;
  j["tail_periods"] = s.tail_periods;
  j["law_nonfinite"] = s.law_nonfinite;
  j["pose_nonfinite"] = s.pose_nonfinite;
  j["foreign_samples"] = s.foreign_samples;
  j["missed_periods"] = s.missed_periods;
  j["periods_without_pose"] = s.periods_without_pose;
  if (!rt) j["predicted_states"] = s.predicted_states;
  if (rt) {
    nlohmann::json age = runtime::percentiles_json(s.pose_age_ns.percentiles());
    age["clock"] = "plant stamp to agent clock (CLOCK_MONOTONIC): one host only";
    age["clock_mismatch_samples"] = s.pose_age_clock_mismatch;
    j["pose_age_at_use"] = std::move(age);
    j["state_clock_mismatch_samples"] = s.state_clock_mismatch;
    j["pose_triggered_periods"] = s.pose_triggered;
    j["pose_wait_timeouts"] = s.pose_wait_timeouts;
    nlohmann::json late = nlohmann::json::array();
    for (const auto& e : s.late_events) {
      late.push_back({{"t_s", e.t_s}, {"late_us", e.late_us}, {"skipped", e.skipped}});
    }
    j["late_events"] = late;
  }
  for (const auto& [k, v] : extra.items()) j[k] = v;
  runtime::write_file_atomic(out_ / ("agent_" + std::to_string(robot_) + ".json"), j.dump(2) + "\n");
}

}  // namespace cefc::agent_dds
