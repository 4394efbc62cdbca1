#include "agent_dds/dds_transport.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <system_error>
#include <iterator>

#include "core/neighbours.hpp"
#include "idl/keys.hpp"

namespace cefc::agent_dds {

using namespace agent;  // the samples, channels and the transport interface

// The DDS lease is the realtime agents' liveness bound (core/neighbours.hpp).
static_assert(daemon::kStateLeasePeriods == core::FallbackPolicy{}.alive_lease,
              "the RobotState lease and the default fallback.alive_lease must agree");

namespace {

std::vector<std::string> neighbour_partitions(int i, int n) {
  std::vector<std::string> p{idl::robot_partition(i - 1)};
  if (i < n) p.push_back(idl::robot_partition(i + 1));
  return p;
}

std::vector<int> neighbour_ids(int i, int n) {
  std::vector<int> ids{i - 1};
  if (i < n) ids.push_back(i + 1);
  return ids;
}

using idl::robot_of_partition;

}  // namespace

DdsTransport::DdsTransport(int robot, int n, runtime::Mode mode,
                           std::chrono::nanoseconds control_period, int domain,
                           const std::string& config_xml)
    : i_(robot),
      n_(n),
      participant_(domain, config_xml),
      topics_(participant_),
      own_pub_(participant_, {idl::robot_partition(robot)}),
      own_sub_(participant_, {idl::robot_partition(robot)}),
      nb_sub_(participant_, neighbour_partitions(robot, n)),
      tick_sub_(participant_),
      state_writer_(own_pub_, topics_.state, daemon::state_qos(mode, control_period)),
      cmd_writer_(own_pub_, topics_.cmd, daemon::stream_qos(mode)),
      state_gate_(neighbour_ids(robot, n)),
      pose_gate_({robot}),
      state_topic_(participant_),
      pose_topic_(participant_),
      state_reader_(nb_sub_, dds::gated(state_gate_, state_topic_, idl::state_key()),
                    daemon::bounded(daemon::state_qos(mode, control_period), robot < n ? 2 : 1, daemon::history_depth(mode))),
      pose_reader_(own_sub_, dds::gated(pose_gate_, pose_topic_, idl::pose_key()),
                   daemon::bounded(daemon::stream_qos(mode), 1, daemon::history_depth(mode))),
      tick_reader_(tick_sub_, topics_.tick, daemon::bounded(dds::Qos::lockstep(), 1, dds::kLockstepDepth)),
      state_cond_(state_reader_),
      pose_cond_(pose_reader_),
      tick_cond_(tick_reader_),
      waitset_(participant_),
      rt_pose_cond_(pose_reader_),
      rt_tick_cond_(tick_reader_),
      pose_waitset_(participant_),
      ready_watch_(participant_, n) {
  waitset_.attach(state_cond_, 1);
  waitset_.attach(pose_cond_, 2);
  waitset_.attach(tick_cond_, 3);
  pose_waitset_.attach(rt_pose_cond_, 2);
  pose_waitset_.attach(rt_tick_cond_, 3);
}

void DdsTransport::poll_states(Inbox& in) {
  report_state_drops(in);
  bool watch_polled = false;  // the readiness watch is polled at most once per call
  state_reader_.take_each([&](const StateSample& d, const dds::SampleInfo& info) {
    const auto writer = static_cast<std::uint64_t>(info.publication_handle);
    if (!info.valid_data) {
      if (info.instance_state != dds::InstanceState::kAlive) {
        in.on_writer_lost(d.robot_id, "its writer is gone", writer);
      }
      return;
    }
    StateSample s = d;
    s.writer = writer;
    s.partition = partition_of(writer, s.robot_id);
    // Only a writer the admission does not pin (after a loss) may need it.
    if (state_gate_.pinned(s.robot_id) != info.publication_handle) {
      if (!watch_polled) ready_watch_.poll();
      watch_polled = true;
      s.announced = announced(writer, s.robot_id);
    }
    in.on_state(s);
  });
}

int DdsTransport::partition_of(std::uint64_t writer, int claimed) {
  const idl::WriterInfo* w = state_writers_info_.find(static_cast<dds::InstanceHandle>(writer));
  if (w == nullptr || w->robots.empty()) return StateSample::kNoRobotPartition;
  const std::vector<int>& robots = w->robots;
  return std::find(robots.begin(), robots.end(), claimed) != robots.end() ? claimed : robots.front();
}

bool DdsTransport::announced(std::uint64_t writer, int robot) {
  const idl::WriterInfo* w = state_writers_info_.find(static_cast<dds::InstanceHandle>(writer));
  if (w == nullptr) return false;
  return ready_watch_.announced(w->participant, robot == 0 ? idl::ReadyRole::kPlant : idl::ReadyRole::kAgent, robot);
}

void DdsTransport::report_state_drops(Inbox& in) {
  if (const std::int64_t n = state_gate_.take_foreign_ids(); n > 0) in.on_dropped(Dropped::kForeignRobot, -1, n);
  for (const auto& d : state_gate_.take_drops()) {
    const int partition = d.writer != 0 ? partition_of(d.writer, d.id) : d.id;
    in.on_dropped(partition == d.id ? Dropped::kForeignWriter : Dropped::kWrongPartition, d.id, d.count);
  }
}

// The writer whose liveliness changed last, if it went not-alive, is lost at once;
// several changes between two polls are left to the silent_after rule.
void DdsTransport::check_liveliness(Inbox& in) {
  const auto st = state_reader_.liveliness_changed();
  if (st.not_alive_count_change <= 0) return;
  const auto info = state_reader_.matched_publication(st.last_publication_handle);
  if (!info) return;
  for (const auto& p : info->partitions) {
    if (const int j = robot_of_partition(p); j >= 0) {
      in.on_writer_not_alive(j, static_cast<std::uint64_t>(st.last_publication_handle));
    }
  }
}

// A state writer that is no longer matched (deleted, its participant's lease expired) is
// lost, whatever liveliness changes were folded into one status read.
void DdsTransport::check_unmatched(Inbox& in) {
  // The count first (no allocation in the steady state).
  const auto count = state_reader_.subscription_matched().current_count;
  if (static_cast<std::size_t>(count) == state_writers_.size()) return;
  const auto handles = state_reader_.matched_publications();
  std::vector<std::pair<std::uint64_t, int>> now;
  for (const auto ih : handles) {
    const auto h = static_cast<std::uint64_t>(ih);
    int robot = -1;
    for (const auto& [kh, kr] : state_writers_) {
      if (kh == h) robot = kr;
    }
    if (robot < 0) {
      if (const auto info = state_reader_.matched_publication(ih)) {
        for (const auto& p : info->partitions) {
          if (const int j = robot_of_partition(p); j >= 0) robot = j;
        }
      }
    }
    now.emplace_back(h, robot);
  }
  for (const auto& [kh, kr] : state_writers_) {
    bool still = false;
    for (const auto& [h, r] : now) still = still || h == kh;
    if (!still && kr >= 0) in.on_writer_lost(kr, "its writer is no longer matched", kh);
  }
  state_writers_ = std::move(now);
}

void DdsTransport::poll(Inbox& in, unsigned channels) {
  if (channels & kStates) {
    poll_states(in);
    check_liveliness(in);
    check_unmatched(in);
  }
  if (channels & kPoses) poll_poses(in);
  if (channels & kControl) {
    tick_reader_.take_each([&](const TickSample& t, const dds::SampleInfo& info) {
      if (info.valid_data && t.stop) in.on_stop(static_cast<std::uint64_t>(info.publication_handle));
    });
  }
}

void DdsTransport::poll_poses(Inbox& in) {
  std::int64_t dropped = pose_gate_.take_foreign_ids();
  for (const auto& d : pose_gate_.take_drops()) dropped += d.count;
  if (dropped > 0) in.on_dropped(Dropped::kForeignPose, i_, dropped);
  pose_reader_.take_each([&](const PoseSample& p, const dds::SampleInfo& info) {
    if (!info.valid_data) return;
    PoseSample q = p;
    q.writer = static_cast<std::uint64_t>(info.publication_handle);
    in.on_pose(q);
  });
}

void DdsTransport::wait(std::chrono::nanoseconds timeout, unsigned channels) {
  if ((channels & kStates) == 0) {
    pose_waitset_.wait(timeout);
  } else {
    waitset_.wait(timeout);
  }
}

bool DdsTransport::set_data_callback(std::function<void(unsigned channel)> on_data, unsigned channels) {
  listeners_.clear();  // each destructor waits for its callback in progress
  if (!on_data) return true;
  const std::pair<Channel, const dds::ReaderBase*> readers[] = {
      {kStates, &state_reader_}, {kPoses, &pose_reader_}, {kControl, &tick_reader_}};
  for (const auto& [ch, reader] : readers) {
    if ((channels & ch) == 0) continue;
    listeners_.push_back(std::make_unique<dds::DataListener>(*reader, [on_data, c = ch] { on_data(c); }));
  }
  return true;
}

bool DdsTransport::send_command(const CommandSample& c) { return sent(cmd_writer_.write(c)); }

bool DdsTransport::send_state(const StateSample& s) { return sent(state_writer_.write(s)); }

bool DdsTransport::sent(dds::ReturnCode w) {
  last_error_ = w == dds::kRetOk ? std::string() : dds::retcode_text(w);
  return w == dds::kRetOk;
}

bool DdsTransport::peer_gone() const {
  return pose_reader_.subscription_matched().current_count == 0;
}

bool DdsTransport::pin_peers() {
  std::vector<std::pair<dds::Guid, dds::InstanceHandle>> plants;  // pose writers by participant
  for (const auto ih : pose_reader_.matched_publications()) {
    if (const auto info = pose_reader_.matched_publication(ih)) plants.emplace_back(info->participant_guid, ih);
  }
  std::uint64_t found = 0, pose = 0;
  dds::Guid plant{};
  int count = 0;
  for (const auto ih : tick_reader_.matched_publications()) {
    const auto info = tick_reader_.matched_publication(ih);
    if (!info) continue;
    for (const auto& [g, pose_ih] : plants) {
      if (g == info->participant_guid) {
        found = static_cast<std::uint64_t>(ih);
        pose = static_cast<std::uint64_t>(pose_ih);
        plant = g;
        ++count;
        break;
      }
    }
  }
  if (count != 1) return false;
  const auto writers = state_reader_.matched_publications();
  if (static_cast<int>(writers.size()) != expected_state_writers()) return false;  // a forger
  plant_tick_writer_ = found;
  plant_pose_writer_ = pose;
  plant_participant_ = plant;
  pose_gate_.pin(i_, static_cast<dds::InstanceHandle>(pose));
  nb_writers_.clear();
  for (const auto ih : writers) {
    const auto info = state_reader_.matched_publication(ih);
    if (!info) continue;
    for (const auto& p : info->partitions) {
      if (const int j = robot_of_partition(p); j >= 0) {
        nb_writers_.emplace_back(j, static_cast<std::uint64_t>(ih));
        state_gate_.pin(j, ih);
      }
    }
  }
  return true;
}

std::vector<idl::ReadyAnnouncer> DdsTransport::plant_announcers() {
  ready_watch_.poll();
  return ready_watch_.announcers(idl::ReadyRole::kPlant, i_);
}

DdsTransport::Matches DdsTransport::matches() const {
  Matches m;
  m.state_writers = static_cast<int>(state_reader_.subscription_matched().current_count);
  m.state_readers = static_cast<int>(state_writer_.publication_matched().current_count);
  m.pose_writers = static_cast<int>(pose_reader_.subscription_matched().current_count);
  m.cmd_readers = static_cast<int>(cmd_writer_.publication_matched().current_count);
  m.tick_writers = static_cast<int>(tick_reader_.subscription_matched().current_count);
  return m;
}

std::vector<int> DdsTransport::matched_neighbour_ids() const {
  std::vector<int> ids;
  for (const auto ih : state_reader_.matched_publications()) {
    const auto info = state_reader_.matched_publication(ih);
    if (!info) continue;
    for (const auto& p : info->partitions) {
      if (const int j = robot_of_partition(p); j >= 0) ids.push_back(j);
    }
  }
  return ids;
}

std::int64_t DdsTransport::deadline_misses() const {
  return state_reader_.requested_deadline_missed().total_count;
}

}  // namespace cefc::agent_dds
