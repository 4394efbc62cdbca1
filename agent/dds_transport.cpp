#include "agent/dds_transport.hpp"

#include <array>

#include "core/neighbours.hpp"

namespace cefc::agent {

// The DDS lease is the realtime agents' liveness bound (core/neighbours.hpp).
static_assert(dds::kStateLeasePeriods == core::FallbackPolicy{}.alive_lease,
              "the RobotState lease and the default fallback.alive_lease must agree");

namespace {

std::vector<std::string> neighbour_partitions(int i, int n) {
  std::vector<std::string> p{dds::robot_partition(i - 1)};
  if (i < n) p.push_back(dds::robot_partition(i + 1));
  return p;
}

}  // namespace

DdsTransport::DdsTransport(int robot, int n, runtime::Mode mode,
                           std::chrono::nanoseconds control_period, int domain,
                           const std::string& config_xml)
    : i_(robot),
      n_(n),
      participant_(domain, config_xml),
      topics_(participant_),
      own_pub_(participant_, {dds::robot_partition(robot)}),
      own_sub_(participant_, {dds::robot_partition(robot)}),
      nb_sub_(participant_, neighbour_partitions(robot, n)),
      tick_sub_(participant_),
      state_writer_(own_pub_, topics_.state, dds::state_qos(mode, control_period)),
      cmd_writer_(own_pub_, topics_.cmd, dds::stream_qos(mode)),
      state_reader_(nb_sub_, topics_.state, dds::state_qos(mode, control_period)),
      pose_reader_(own_sub_, topics_.pose, dds::stream_qos(mode)),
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
  std::array<dds::RobotStateData, dds::kMaxBatch> buf;
  std::array<dds::SampleInfo, dds::kMaxBatch> infos;
  for (;;) {
    const dds_return_t m = state_reader_.take(buf, infos);
    if (m <= 0) break;
    for (int j = 0; j < m; ++j) {
      const auto& d = buf[static_cast<std::size_t>(j)];
      const auto& info = infos[static_cast<std::size_t>(j)];
      if (!info.valid_data) {
        if (info.instance_state != DDS_IST_ALIVE) in.on_writer_lost(d.robot_id, "its writer is gone");
        continue;
      }
      StateSample s;
      s.robot_id = d.robot_id;
      s.tick = d.tick;
      s.stamp_ns = d.stamp_ns;
      s.pose = d.pose;
      s.v = d.v;
      s.e = d.e;
      s.E = d.E;
      s.q = d.q;
      s.writer = static_cast<std::uint64_t>(info.publication_handle);
      in.on_state(s);
    }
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
    if (p.rfind("robot/", 0) == 0) in.on_writer_lost(std::stoi(p.substr(6)), "DDS liveliness lost");
  }
}

void DdsTransport::poll(Inbox& in, unsigned channels) {
  if (channels & kStates) {
    poll_states(in);
    check_liveliness(in);
  }
  if (channels & kPoses) {
    std::array<dds::PoseData, dds::kMaxBatch> buf;
    std::array<dds::SampleInfo, dds::kMaxBatch> infos;
    for (;;) {
      const dds_return_t m = pose_reader_.take(buf, infos);
      if (m <= 0) break;
      for (int j = 0; j < m; ++j) {
        const auto& p = buf[static_cast<std::size_t>(j)];
        if (!infos[static_cast<std::size_t>(j)].valid_data) continue;
        in.on_pose(PoseSample{p.robot_id, p.tick, p.stamp_ns, p.pose});
      }
    }
  }
  if (channels & kControl) {
    std::array<dds::TickData, dds::kMaxBatch> buf;
    std::array<dds::SampleInfo, dds::kMaxBatch> infos;
    bool stop = false;
    for (;;) {
      const dds_return_t m = tick_reader_.take(buf, infos);
      if (m <= 0) break;
      for (int j = 0; j < m; ++j) {
        if (infos[static_cast<std::size_t>(j)].valid_data && buf[static_cast<std::size_t>(j)].stop) stop = true;
      }
    }
    if (stop) in.on_stop();
  }
}

void DdsTransport::wait(std::chrono::nanoseconds timeout, unsigned channels) {
  if ((channels & kStates) == 0) {
    pose_waitset_.wait(timeout);
  } else {
    waitset_.wait(timeout);
  }
}

bool DdsTransport::send_command(const CommandSample& c) {
  dds::CommandData d;
  d.robot_id = c.robot_id;
  d.tick = c.tick;
  d.stamp_ns = c.stamp_ns;
  d.v_world = c.v_world;
  const dds_return_t w = cmd_writer_.write(d);
  last_error_ = w == DDS_RETCODE_OK ? std::string() : dds::retcode_text(w);
  return w == DDS_RETCODE_OK;
}

bool DdsTransport::send_state(const StateSample& s) {
  dds::RobotStateData d;
  d.robot_id = s.robot_id;
  d.tick = s.tick;
  d.stamp_ns = s.stamp_ns;
  d.pose = s.pose;
  d.v = s.v;
  d.e = s.e;
  d.E = s.E;
  d.q = s.q;
  const dds_return_t w = state_writer_.write(d);
  last_error_ = w == DDS_RETCODE_OK ? std::string() : dds::retcode_text(w);
  return w == DDS_RETCODE_OK;
}

bool DdsTransport::peer_gone() const {
  return pose_reader_.subscription_matched().current_count == 0;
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
      if (p.rfind("robot/", 0) == 0) ids.push_back(std::stoi(p.substr(6)));
    }
  }
  return ids;
}

std::int64_t DdsTransport::deadline_misses() const {
  return state_reader_.requested_deadline_missed().total_count;
}

}  // namespace cefc::agent
