#include "plant/node.hpp"

#include "io/run_events.hpp"

namespace cefc::plant::detail {

nlohmann::json Plant::safety_json() const {
  using io::event_key;
  using io::EventKind;
  nlohmann::json robots = nlohmann::json::object();
  CommandCounters total;
  for (int r : followers_) {
    const CommandCounters& c = guard_.counters(r);
    robots[std::to_string(r)] = {{"accepted", c.accepted},         {"clamped", c.clamped},
                                 {"nonfinite", c.nonfinite},       {"implausible", c.implausible},
                                 {"tick_rejected", c.tick_rejected}, {"out_of_order", c.out_of_order},
                                 {"watchdog_stops", c.watchdog_stops},
                                 {"watchdog_periods", c.watchdog_periods},
                                 {"max_command_age_s", c.max_command_age_s},
                                 {"max_applied_speed", c.max_applied_speed},
                                 {"foreign_partition_commands", c.foreign_partition},
                                 {"foreign_writer_commands", c.foreign_writer},
                                 {"implausible_command_rate", c.rate_windows},
                                 {"command_writer_restarts", c.writer_restarts}};
    total.clamped += c.clamped;
    total.nonfinite += c.nonfinite;
    total.implausible += c.implausible;
    total.tick_rejected += c.tick_rejected;
    total.out_of_order += c.out_of_order;
    total.watchdog_stops += c.watchdog_stops;
    total.foreign_partition += c.foreign_partition;
    total.foreign_writer += c.foreign_writer;
    total.rate_windows += c.rate_windows;
    total.writer_restarts += c.writer_restarts;
  }
  return {{"watchdog_bound_ms", 1e-6 * static_cast<double>(guard_.config().watchdog_ns)},
          {"watchdog_active", opt_.mode == runtime::Mode::kRealtime},
          {"implausible_factor", CommandGuard::kImplausibleFactor},
          {"events", {{event_key(EventKind::kClampedCommands), total.clamped},
                      {event_key(EventKind::kNonfiniteCommands), total.nonfinite},
                      {event_key(EventKind::kImplausibleCommands), total.implausible},
                      {event_key(EventKind::kTicksRejected), total.tick_rejected},
                      {event_key(EventKind::kOutOfOrderCommands), total.out_of_order},
                      {event_key(EventKind::kForeignCommands), foreign_commands_ + total.foreign_writer},
                      {event_key(EventKind::kForeignPartitionCommands), total.foreign_partition},
                      {event_key(EventKind::kImplausibleCommandRate), total.rate_windows},
                      {event_key(EventKind::kCommandWriterRestarts), total.writer_restarts},
                      {event_key(EventKind::kForeignAgentAnnouncements), foreign_agent_announcements_},
                      {event_key(EventKind::kForeignPlantAnnouncements), foreign_plant_announcements_},
                      {event_key(EventKind::kScenarioMismatches), scenario_mismatches_},
                      {event_key(EventKind::kWatchdogStops), total.watchdog_stops}}},
          {"robots", robots}};
}

void Plant::write_json(int rc, double wall_s, double run_s) {
  nlohmann::json j;
  j["mode"] = runtime::to_string(opt_.mode);
  j["robots"] = opt_.robots;
  j["exit_code"] = rc;
  j["steps"] = steps_;
  j["command_timeouts"] = command_timeouts_;
  j["scheduling"] = runtime::scheduling_json(sched_);
  nlohmann::json counts = nlohmann::json::object();
  for (int r : followers_) counts[std::to_string(r)] = command_counts_[static_cast<std::size_t>(r)];
  j["command_counts"] = counts;
  j["safety"] = safety_json();
  j["foreign_commands"] = j["safety"]["events"][io::event_key(io::EventKind::kForeignCommands)];  // one count
  j["method_hash"] = io::hash_hex(method_hash_);
  j["late_periods"] = late_periods_;
  j["wall_time_s"] = wall_s;
  j["run_time_s"] = run_s;
  j["steps_per_s"] = run_s > 0 ? static_cast<double>(steps_) / run_s : 0.0;
  j["rows"] = csv_ ? csv_->rows() : 0;
  if (opt_.mode == runtime::Mode::kLockstep) {
    j["lockstep_profile"] = {
        {"publish", runtime::percentiles_json(prof_.publish.percentiles())},
        {"pose_to_last_command_stamp", runtime::percentiles_json(prof_.agents.percentiles())},
        {"last_command_to_taken", runtime::percentiles_json(prof_.command.percentiles())},
        {"step", runtime::percentiles_json(prof_.step.percentiles())},
        {"plant_thread_wakeups", prof_.waits}};  // the steps run on the listener
  }
  if (opt_.mode == runtime::Mode::kRealtime) {
    nlohmann::json loop = runtime::percentiles_json(loop_latency_.percentiles());
    const auto tail = loop_tail_.result();
    loop["per_second_p99_median_us"] = tail.p99_median_us;  // ddsperf's statistic
    loop["per_second_p99_seconds"] = tail.seconds;
    loop["clock"] = "plant's own (round trip): right across hosts";
    nlohmann::json one_way = runtime::percentiles_json(cmd_latency_.percentiles());
    one_way["clock"] = "agent stamp to plant clock (CLOCK_MONOTONIC): one host only";
    one_way["clock_mismatch_samples"] = cmd_clock_mismatch_;
    j["latency"] = {{"pose_to_command", loop}, {"command_one_way", std::move(one_way)}};
  }
  write_file_atomic(opt_.out_dir / "plant.json", j.dump(2) + "\n");
}

}  // namespace cefc::plant::detail
