#include "agent_dds/dds_transport.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <system_error>
#include <iterator>

#include "core/neighbours.hpp"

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

// j of a partition "robot/<j>"; -1 for any other name (a peer's partition names are
// input: "robot/x" must not throw).
int robot_of_partition(const std::string& p) {
  if (p.rfind("robot/", 0) != 0) return -1;
  int j = -1;
  const char* end = p.data() + p.size();
  const auto r = std::from_chars(p.data() + 6, end, j);
  return r.ec == std::errc() && r.ptr == end && j >= 0 ? j : -1;
}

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
      state_reader_(nb_sub_, topics_.state, daemon::state_qos(mode, control_period)),
      pose_reader_(own_sub_, topics_.pose, daemon::stream_qos(mode)),
      tick_reader_(tick_sub_, topics_.tick, dds::Qos::lockstep()),
      state_cond_(state_reader_),
      pose_cond_(pose_reader_),
      tick_cond_(tick_reader_),
      waitset_(participant_),
      rt_pose_cond_(pose_reader_),
      rt_tick_cond_(tick_reader_),
      pose_waitset_(participant_) {
  waitset_.attach(state_cond_, 1);
  waitset_.attach(pose_cond_, 2);
  waitset_.attach(tick_cond_, 3);
  pose_waitset_.attach(rt_pose_cond_, 2);
  pose_waitset_.attach(rt_tick_cond_, 3);
}

void DdsTransport::poll_states(Inbox& in) {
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
    in.on_state(s);
  });
}

int DdsTransport::partition_of(std::uint64_t writer, int claimed) {
  auto it = std::find_if(writer_partitions_.begin(), writer_partitions_.end(),
                         [&](const auto& w) { return w.first == writer; });
  if (it == writer_partitions_.end()) {
    const auto info = state_reader_.matched_publication(static_cast<dds::InstanceHandle>(writer));
    if (!info) return StateSample::kNoRobotPartition;  // not matched (any more): not cached
    std::vector<int> robots;
    for (const auto& p : info->partitions) {
      if (const int j = robot_of_partition(p); j >= 0) robots.push_back(j);
    }
    if (writer_partitions_.size() > 64) writer_partitions_.clear();  // bounded: writers come and go
    writer_partitions_.emplace_back(writer, std::move(robots));
    it = std::prev(writer_partitions_.end());
  }
  const std::vector<int>& robots = it->second;
  if (robots.empty()) return StateSample::kNoRobotPartition;
  return std::find(robots.begin(), robots.end(), claimed) != robots.end() ? claimed : robots.front();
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
      in.on_writer_lost(j, "DDS liveliness lost", static_cast<std::uint64_t>(st.last_publication_handle));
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
  if (channels & kPoses) {
    pose_reader_.take_each([&](const PoseSample& p, const dds::SampleInfo& info) {
      if (info.valid_data) in.on_pose(p);
    });
  }
  if (channels & kControl) {
    tick_reader_.take_each([&](const TickSample& t, const dds::SampleInfo& info) {
      if (info.valid_data && t.stop) in.on_stop(static_cast<std::uint64_t>(info.publication_handle));
    });
  }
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
  std::vector<std::array<std::uint8_t, 16>> plants;
  for (const auto ih : pose_reader_.matched_publications()) {
    if (const auto info = pose_reader_.matched_publication(ih)) plants.push_back(info->participant_guid);
  }
  std::uint64_t found = 0;
  int count = 0;
  for (const auto ih : tick_reader_.matched_publications()) {
    const auto info = tick_reader_.matched_publication(ih);
    if (!info) continue;
    for (const auto& g : plants) {
      if (g == info->participant_guid) {
        found = static_cast<std::uint64_t>(ih);
        ++count;
        break;
      }
    }
  }
  if (count != 1) return false;
  const auto writers = state_reader_.matched_publications();
  if (static_cast<int>(writers.size()) != expected_state_writers()) return false;  // a forger
  plant_tick_writer_ = found;
  nb_writers_.clear();
  for (const auto ih : writers) {
    const auto info = state_reader_.matched_publication(ih);
    if (!info) continue;
    for (const auto& p : info->partitions) {
      if (const int j = robot_of_partition(p); j >= 0) nb_writers_.emplace_back(j, static_cast<std::uint64_t>(ih));
    }
  }
  return true;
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
