// Who may command which robot, and the command intake (plant/node.hpp, plant/plant.hpp
// "Command sources"). Every command the plant takes, or its reader's admission drops,
// is one of:
//   pinned            the robot's pinned writer: on to the guard (command_guard.hpp);
//   foreign partition robot_id is not the robot of its writer's robot/<j> partition (robot
//                     3's identity speaking for robot 1 in robot/3): dropped, an attack;
//   foreign writer    any other writer for that robot: dropped, an attack (foreign_commands);
//   unjudged          another writer in the robot's partition while the pinned one is gone:
//                     dropped; an attack only if its participant has not announced
//                     readiness as the robot within kAnnouncementGraceNs (a restarted agent's
//                     first commands may arrive before its announcement);
// and a replacement is pinned only when the pinned writer is gone (not matched, or
// silent for pin_lease_ns_) and the new writer's participant announced readiness as
// that robot with the plant's method hash (a restarted agent), counted as a fault.
#include "plant/node.hpp"

namespace cefc::plant::detail {

namespace {

using dds::guid_text;
using idl::robot_of_partition;

bool contains(const std::vector<int>& v, int x) { return std::find(v.begin(), v.end(), x) != v.end(); }

const char* source_text(Source s) {
  return s == Source::kForeignPartition ? "robot_id outside its writer's partition (an attack)"
                                               : "not the robot's pinned command writer (an attack)";
}

}  // namespace

// Judged on the pinned writer's own commands (a flood of others' never reaches the
// reader's history: the admission drops it), so a flood cannot make it look gone.
bool Plant::pinned_gone(int robot, std::int64_t now_ns) const {
  return now_ns - pins_[static_cast<std::size_t>(robot)].last_ns > pin_lease_ns_;
}

bool Plant::may_replace(int robot, const idl::WriterInfo& info, std::int64_t now_ns) {
  CommandPin& pin = pins_[static_cast<std::size_t>(robot)];
  if (info.participant == pin.participant || !pinned_gone(robot, now_ns)) return false;
  ready_watch_.poll();
  for (const auto& a : ready_watch_.announcers(idl::ReadyRole::kAgent, robot)) {
    if (a.participant != info.participant || a.method_hash != method_hash_) continue;
    // The old agent's announcement may linger: not a second agent.
    reported_.emplace(static_cast<int>(Conflict::kSecondAgent), robot, pin.participant);
    pin = CommandPin{info.writer, info.participant, now_ns};
    cmd_gate_.pin(robot, info.writer);
    ++guard_.counters(robot).writer_restarts;
    log_->warn("robot {}: its command writer is gone; the writer of participant {}, which announced "
               "readiness as robot {}, is pinned (a restarted agent)",
               robot, guid_text(info.participant), robot);
    return true;
  }
  return false;
}

Source Plant::classify(int robot, dds::InstanceHandle writer, std::int64_t now_ns) {
  const CommandPin& pin = pins_[static_cast<std::size_t>(robot)];
  const idl::WriterInfo* info = cmd_writers_.find(writer);
  if (info == nullptr) return writer == pin.writer ? Source::kPinned : Source::kForeignWriter;
  if (!contains(info->robots, robot)) return Source::kForeignPartition;
  if (writer == pin.writer || may_replace(robot, *info, now_ns)) return Source::kPinned;
  return pinned_gone(robot, now_ns) ? Source::kUnjudged : Source::kForeignWriter;
}

void Plant::count_dropped(int robot, dds::InstanceHandle writer, Source src, std::int64_t count, std::int64_t now_ns) {
  CommandCounters& c = guard_.counters(robot);
  if (src == Source::kForeignPartition) c.foreign_partition += count;
  if (src == Source::kForeignWriter) c.foreign_writer += count;
  if (src == Source::kUnjudged) {
    const auto at = std::find_if(unjudged_.begin(), unjudged_.end(),
                                 [&](const Unjudged& u) { return u.robot == robot && u.writer == writer; });
    if (at != unjudged_.end()) {
      at->count += count;
    } else if (unjudged_.size() < kMaxUnjudged) {
      unjudged_.push_back(Unjudged{robot, writer, count, now_ns});
    } else {
      c.foreign_writer += count;  // too many strangers at once: no benefit of the doubt
    }
    return;
  }
  warn_limited(fmt::format("dropped {} command(s) for robot {}: {}", count, robot, source_text(src)));
}

void Plant::judge_unjudged(std::int64_t now_ns) {
  std::erase_if(unjudged_, [&](const Unjudged& u) {
    if (pins_[static_cast<std::size_t>(u.robot)].writer == u.writer) return true;  // a restart after all
    if (now_ns - u.since_ns <= kAnnouncementGraceNs) return false;
    guard_.counters(u.robot).foreign_writer += u.count;
    warn_limited(fmt::format("dropped {} command(s) for robot {}: {}", u.count, u.robot,
                             source_text(Source::kForeignWriter)));
    return true;
  });
}

void Plant::count_gate_drops(std::int64_t now_ns) {
  foreign_commands_ += cmd_gate_.take_foreign_ids();
  for (const auto& d : cmd_gate_.take_drops()) {
    const Source src = d.writer != 0 ? classify(d.id, d.writer, now_ns) : Source::kForeignWriter;
    if (src != Source::kPinned) count_dropped(d.id, d.writer, src, d.count, now_ns);
  }
  judge_unjudged(now_ns);
}

// Takes the commands; lockstep: into pending_[robot] by tick; realtime: the newest.
void Plant::drain_commands() {
  count_gate_drops(dds::monotonic_ns());
  cmd_reader_.take_each([&](const agent::CommandSample& c, const dds::SampleInfo& info) {
    if (info.valid_data) take_command(c, info.publication_handle);
  });
}

void Plant::take_command(const agent::CommandSample& c, dds::InstanceHandle writer) {
  if (c.robot_id < 1 || c.robot_id > n_ || !contains(followers_, c.robot_id)) {
    ++foreign_commands_;
    return;
  }
  const auto r = static_cast<std::size_t>(c.robot_id);
  const std::int64_t now = dds::monotonic_ns();
  const Source src = classify(c.robot_id, writer, now);
  if (src != Source::kPinned) {
    count_dropped(c.robot_id, writer, src, 1, now);
    return;
  }
  pins_[r].last_ns = now;
  // Realtime: tick = the pose tick the command was computed from; an agent that saw
  // no new pose sends a newer command for the same tick (command_guard.hpp).
  const std::int64_t previous = guard_.last_tick(c.robot_id);
  Vec2 v = c.v_world;
  const CommandVerdict verdict = guard_.check(c.robot_id, c.tick, v, expected_tick_, now);
  if (!applied(verdict)) {
    warn_limited(fmt::format("dropped a command of robot {} (tick {}): {}", c.robot_id, c.tick, to_string(verdict)));
    return;
  }
  if (verdict == CommandVerdict::kClamped) {
    warn_limited(fmt::format("clamped a command of robot {} to the limits", c.robot_id));
  }
  if (opt_.mode == runtime::Mode::kRealtime && c.tick > previous) note_latency(c);
  ++command_counts_[r];
  if (opt_.mode == runtime::Mode::kLockstep) {
    if (c.tick == expected_tick_) {
      prof_.last_stamp = std::max(prof_.last_stamp, c.stamp_ns);
      prof_.last_take = dds::monotonic_ns();
    }
    pending_[c.tick][c.robot_id] = v;
  } else {
    v_[r] = v;
  }
}

bool Plant::pin_agents() {
  const auto writers = cmd_reader_.matched_publications();
  std::vector<CommandPin> pins(pins_.size());
  const std::int64_t now = dds::monotonic_ns();
  for (int r : followers_) {
    const auto who = ready_watch_.announcers(idl::ReadyRole::kAgent, r);
    if (who.size() != 1) return false;
    int found = 0;
    for (const auto ih : writers) {
      const idl::WriterInfo* info = cmd_writers_.find(ih);
      if (info == nullptr || info->participant != who[0].participant || !contains(info->robots, r)) continue;
      pins[static_cast<std::size_t>(r)] = CommandPin{ih, info->participant, now};
      ++found;
    }
    if (found != 1) return false;  // its writer not matched yet (or two of one participant)
  }
  pins_ = std::move(pins);
  for (int r : followers_) cmd_gate_.pin(r, pins_[static_cast<std::size_t>(r)].writer);
  return true;
}

// Every conflict the announcements show (file comment of node.hpp: check_announcements),
// as fn(kind, robot, announcer); fn returns false to stop the scan.
template <class F>
void Plant::for_each_conflict(bool before_start, F&& fn) const {
  for (int r = 0; r <= n_; ++r) {
    for (const auto& a : ready_watch_.announcers(idl::ReadyRole::kAgent, r)) {
      if (a.method_hash != method_hash_ && !fn(Conflict::kAgentScenario, r, a)) return;
    }
    for (const auto& a : ready_watch_.announcers(idl::ReadyRole::kPlant, r)) {
      if (a.participant == participant_.guid()) continue;
      if (a.method_hash != method_hash_ && !fn(Conflict::kPlantScenario, r, a)) return;
      if (contains(opt_.robots, r) && !fn(Conflict::kSecondPlant, r, a)) return;
    }
  }
  for (int r : followers_) {
    const auto who = ready_watch_.announcers(idl::ReadyRole::kAgent, r);
    const CommandPin& pin = pins_[static_cast<std::size_t>(r)];
    for (std::size_t k = 0; k < who.size(); ++k) {
      // Before the start: any second announcer. After it: one beside the pinned agent
      // while that one is alive (a restarted agent announces after its old one is gone).
      const bool second = before_start ? k > 0
                                       : who[k].participant != pin.participant && !pinned_gone(r, dds::monotonic_ns());
      if (second && !fn(Conflict::kSecondAgent, r, who[k])) return;
    }
  }
}

std::string Plant::check_announcements(bool before_start) {
  ready_watch_.poll();
  std::string refusal;
  for_each_conflict(before_start, [&](Conflict kind, int r, const idl::ReadyAnnouncer& a) {
    const int robot = kind == Conflict::kAgentScenario || kind == Conflict::kSecondAgent ? r : -1;
    if (!reported_.emplace(static_cast<int>(kind), robot, a.participant).second) return true;  // counted once
    std::string msg;
    if (kind == Conflict::kAgentScenario) {
      ++scenario_mismatches_;
      msg = fmt::format("agent {} (participant {}) parsed another scenario: its method hash is {}, the plant's {} "
                        "(every process of a run must read the same scenario: io/method_hash.hpp)",
                        r, guid_text(a.participant), io::hash_hex(a.method_hash), io::hash_hex(method_hash_));
    } else if (kind == Conflict::kPlantScenario) {
      ++scenario_mismatches_;
      msg = fmt::format("a plant serving robot {} (participant {}) parsed another scenario: its method hash is {}, "
                        "this plant's {}",
                        r, guid_text(a.participant), io::hash_hex(a.method_hash), io::hash_hex(method_hash_));
    } else if (kind == Conflict::kSecondPlant) {
      ++foreign_plant_announcements_;
      msg = fmt::format("a second plant (participant {}) serves robot {}, which this plant serves",
                        guid_text(a.participant), r);
    } else {
      ++foreign_agent_announcements_;
      msg = fmt::format("a second agent (participant {}) announced robot {}{}", guid_text(a.participant), r,
                        before_start ? ": two controllers for one robot" : " while its agent runs: its commands are dropped");
    }
    log_->error("{}", msg);
    if (refusal.empty()) refusal = std::move(msg);
    return true;
  });
  return before_start ? refusal : std::string();
}

// A refusing plant stays present (not started) while a process it refused is still
// announced, at most kRefusalLinger: a second plant started a moment later reads this one
// and refuses too, instead of starting after this one left.
void Plant::linger_refused() {
  const auto until = Clock::now() + kRefusalLinger;
  while (!runtime::stop_requested() && Clock::now() < until && refused_still_present()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

bool Plant::refused_still_present() {
  ready_watch_.poll();
  bool present = false;
  for_each_conflict(true, [&present](Conflict, int, const idl::ReadyAnnouncer&) {
    present = true;
    return false;
  });
  return present;
}

}  // namespace cefc::plant::detail
