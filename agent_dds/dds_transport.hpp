// DdsTransport: the agent's Transport (agent/transport.hpp) over Cyclone DDS, the
// daemon's only DDS code. Robot i reads its own PoseMeasurement (partition robot/<i>)
// and the plant's LockstepTick (the stop tick), reads RobotState only in partitions
// robot/<i-1> and robot/<i+1> (so DDS matches its neighbours and nobody else), and
// writes its RobotState (robot/<i>) and VelocityCommand (robot/<i>). QoS: the mode's
// profiles (daemon/options.hpp: lockstep reliable keep-last 16; realtime best
// effort, state deadline one control period, MANUAL_BY_TOPIC liveliness).
// StateSample::writer is the DDS publication handle; a disposed/unregistered instance
// or a writer whose liveliness went not-alive is reported as on_writer_lost with that
// writer's handle; a stop tick as on_stop with its writer's handle. StateSample::partition
// is the robot of the writer's robot/<j> partition (the claimed robot_id when the writer
// has several and that one among them; StateSample::kNoRobotPartition when it has
// none), so the tracker drops a state that speaks for another robot than its
// partition's. pin_peers() (at
// readiness) finds the plant's tick writer: the one whose participant also writes this
// robot's poses (plant_tick_writer()), and that participant's pose writer
// (plant_pose_writer()). set_data_callback: one DATA_AVAILABLE listener per
// reader (dds/listener.hpp), called on Cyclone's receive thread with the reader's channel.
// Bounded readers: each has RESOURCE_LIMITS of the robot ids it may see (states: the two
// neighbours; poses: this robot; the tick: one keyless instance) of the mode's depth, and
// an admission (dds/admission.hpp) that drops, before the history, a sample of any other
// id (on_dropped kForeignRobot / kForeignPose) and a sample of a pinned id from another
// writer (kForeignWriter / kWrongPartition by its partition; kForeignPose): the state
// pins follow the tracker (pin_neighbour), the pose pin is the plant's pose writer.
// StateSample::announced: the writer's participant announced readiness as robot_id
// (idl/ready.hpp; robot 0: a plant serving it), looked up only for writers not pinned.
// Errors: the constructor throws std::runtime_error when DDS entities cannot be made.
#pragma once

#include <chrono>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "agent/transport.hpp"
#include "daemon/options.hpp"
#include "dds/dds.hpp"
#include "dds/listener.hpp"
#include "dds/admission.hpp"
#include "idl/adapter.hpp"
#include "idl/ready.hpp"

namespace cefc::agent_dds {

using agent::CommandSample;
using agent::Inbox;
using agent::StateSample;
using agent::Transport;

class DdsTransport final : public Transport {
 public:
  DdsTransport(int robot, int n, runtime::Mode mode, std::chrono::nanoseconds control_period,
               int domain, const std::string& config_xml);

  void poll(Inbox& in, unsigned channels) override;
  void wait(std::chrono::nanoseconds timeout, unsigned channels) override;
  bool send_command(const CommandSample& c) override;
  bool send_state(const StateSample& s) override;
  bool peer_gone() const override;
  std::uint64_t plant_tick_writer() const override { return plant_tick_writer_; }
  std::uint64_t plant_pose_writer() const override { return plant_pose_writer_; }
  void pin_neighbour(int robot_id, std::uint64_t writer) override {
    state_gate_.pin(robot_id, static_cast<dds::InstanceHandle>(writer));
  }
  std::vector<std::pair<int, std::uint64_t>> neighbour_writers() const override { return nb_writers_; }
  /// DATA_AVAILABLE listeners on the readers of `channels`, run on Cyclone's receive
  /// thread (dds/listener.hpp).
  bool set_data_callback(std::function<void(unsigned channel)> on_data, unsigned channels) override;
  /// At readiness: pins the plant's tick writer (exactly one matched tick writer shares a
  /// participant with a matched pose writer) and that participant's pose writer, and
  /// records (and admits only) the matched neighbour state writers (neighbour_writers).
  /// Returns whether the plant's writers are pinned.
  bool pin_peers();

  // Readiness and the JSON's DDS facts.
  struct Matches {
    int state_writers = 0, state_readers = 0, pose_writers = 0, cmd_readers = 0, tick_writers = 0;
  };
  Matches matches() const;
  int expected_state_writers() const { return i_ < n_ ? 2 : 1; }
  /// Agents reading robot/<i>: i-1 (if it is an agent, i.e. i >= 2) and i+1 (if any).
  int expected_state_readers() const { return (i_ >= 2 ? 1 : 0) + (i_ < n_ ? 1 : 0); }
  /// Robot ids of the matched neighbour state writers (from their partitions).
  std::vector<int> matched_neighbour_ids() const;
  std::int64_t deadline_misses() const;
  /// The participant (readiness announcements, idl/ready.hpp).
  const dds::Participant& participant() const { return participant_; }
  /// The plants that announced this robot (idl/ready.hpp; polls the watch): their
  /// participants and method hashes.
  std::vector<idl::ReadyAnnouncer> plant_announcers();
  /// The participant of the plant pinned by pin_peers (zero before).
  const dds::Guid& plant_participant() const { return plant_participant_; }
  /// The last write's error text ("" after a successful one).
  const std::string& last_error() const { return last_error_; }

 private:
  void poll_states(Inbox& in);
  bool sent(dds::ReturnCode w);  // keeps last_error_
  void poll_poses(Inbox& in);
  void check_liveliness(Inbox& in);
  // What the state admission dropped, reported as the tracker would have counted it.
  void report_state_drops(Inbox& in);
  // Whether `writer`'s participant announced readiness as `robot` (idl/ready.hpp).
  bool announced(std::uint64_t writer, int robot);

  int i_, n_;
  dds::Participant participant_;
  idl::Topics topics_;
  dds::Publisher own_pub_;
  dds::Subscriber own_sub_;
  dds::Subscriber nb_sub_;
  dds::Subscriber tick_sub_;
  idl::StateWriter state_writer_;
  idl::CommandWriter cmd_writer_;
  dds::Admission state_gate_;  // the neighbours' ids; pins follow the tracker
  dds::Admission pose_gate_;   // this robot's id; the plant's pose writer
  idl::StateTopic state_topic_;  // the readers' own (gated) topics
  idl::PoseTopic pose_topic_;
  idl::StateReader state_reader_;
  idl::PoseReader pose_reader_;
  idl::TickReader tick_reader_;
  dds::ReadCondition state_cond_, pose_cond_, tick_cond_;
  dds::WaitSet waitset_;  // everything
  dds::ReadCondition rt_pose_cond_, rt_tick_cond_;
  dds::WaitSet pose_waitset_;  // poses and ticks only (the realtime pose trigger)
  std::string last_error_;
  std::uint64_t plant_tick_writer_ = 0;
  std::uint64_t plant_pose_writer_ = 0;
  dds::Guid plant_participant_{};
  idl::ReadyWatch ready_watch_;  // who announced which robot (StateSample::announced)
  std::vector<std::pair<int, std::uint64_t>> nb_writers_;
  // Matched state writers (handle, robot): one that is no longer matched is lost too.
  std::vector<std::pair<std::uint64_t, int>> state_writers_;
  void check_unmatched(Inbox& in);
  idl::WriterDirectory state_writers_info_{state_reader_};  // each state writer's partitions, participant
  int partition_of(std::uint64_t writer, int claimed);
  std::vector<std::unique_ptr<dds::DataListener>> listeners_;  // set_data_callback
};

}  // namespace cefc::agent_dds
