// The message set of a run, independent of any transport: each message exists once in
// plain C++ here and once on the wire (idl/cefc.idl: StateSample = RobotState,
// PoseSample = PoseMeasurement, CommandSample = VelocityCommand, TickSample =
// LockstepTick); idl/adapter.hpp maps one to the other field by field, bit for bit, and
// every DDS program (agent, plant, tests) reads and writes these structs. World frame,
// SI units; stamps are nanoseconds on the loop's clock (CLOCK_MONOTONIC for the DDS
// daemons). Fields marked "receiver" are not sent: the receiving transport sets them.
#pragma once

#include <cstdint>

#include "core/laws.hpp"
#include "core/types.hpp"

namespace cefc::agent {

/// Robot i's state after step (or period) k, as published to its neighbours.
struct StateSample {
  int robot_id = 0;                    ///< i, 0 = the reference robot
  std::int64_t tick = 0;               ///< step k (lockstep) or period index (realtime)
  std::int64_t stamp_ns = 0;           ///< publication time [ns]
  core::Pose2 pose;                    ///< p_i(k), theta [m, rad]
  core::Vec2 v = core::Vec2::Zero();   ///< applied velocity v_i(k-1) [m/s]
  core::Vec2 e = core::Vec2::Zero();   ///< position error e_i, eq. (7) [m] (diagnostic)
  core::Vec2 E = core::Vec2::Zero();   ///< coupled error E_i [m] (diagnostic)
  double q = 0.0;                      ///< coupling ratio used [-] (diagnostic)
  /// The meet law's relay of step k-1 (c, F, B; core::Relay): used by the neighbours'
  /// meet law, zero for the other laws and for robot 0.
  core::Relay relay{};
  /// Copies the law's diagnostics e, E, q and its relay (law.v is not sent).
  void set_law(const core::LawOutput& law) {
    e = law.e;
    E = law.E;
    relay = law.relay;
    q = law.q;
  }
  /// Receiver: identity of the writer that sent it (DDS: the publication handle; in memory: the
  /// endpoint's incarnation). A new writer (a restarted robot) starts its ticks again.
  /// Set by the receiving transport; 0 = unknown (all samples from one writer).
  std::uint64_t writer = 0;
  /// Receiver: the robot whose partition (DDS: robot/<j> of the writer) or topic the sample was
  /// read in, set by the receiving transport; kAnyPartition = the transport routes by
  /// robot_id itself (in memory), not checked. A sample whose partition is not its
  /// robot_id's is dropped (NeighbourTracker: kWrongPartition): robot j's identity may
  /// publish in robot/<j> only, and must not speak for another robot there.
  static constexpr int kAnyPartition = -1;
  static constexpr int kNoRobotPartition = -2;  ///< the writer has no robot/<j> partition
  int partition = kAnyPartition;
  /// Receiver: the writer's participant announced readiness as robot_id (DDS: idl/ready.hpp; robot
  /// 0: the plant's), set by the receiving transport; true where it cannot tell (in
  /// memory). After the pinned writer is lost, only such a writer may be pinned as the
  /// robot's restart (NeighbourTracker): a flood's writer never is.
  bool announced = true;
};

/// The plant's (or localisation's) measurement of robot i at its step `tick`.
struct PoseSample {
  int robot_id = 0;
  std::int64_t tick = 0;               ///< the plant's step
  std::int64_t stamp_ns = 0;           ///< measurement time [ns]
  core::Pose2 pose;                    ///< [m, rad]
  core::Vec2 v = core::Vec2::Zero();   ///< measured world velocity [m/s] (the agents ignore it)
  /// Receiver: identity of the writer that sent it (DDS: the publication handle); 0 =
  /// unknown. The loops use only the plant's (Transport::plant_pose_writer).
  std::uint64_t writer = 0;
};

/// What a transport dropped before a sample reached the loop (DDS: its readers'
/// admission, dds/admission.hpp).
enum class Dropped : std::uint8_t {
  kForeignRobot,    ///< a state of a robot that is not a neighbour (foreign_robot_samples)
  kForeignWriter,   ///< a neighbour's state from a writer that is not its pinned one
  kWrongPartition,  ///< a state speaking for another robot than its writer's partition's
  kForeignPose,     ///< a pose not from the plant's pose writer, or of another robot
};

/// Robot i's velocity command.
struct CommandSample {
  int robot_id = 0;
  std::int64_t tick = 0;               ///< lockstep: step k; realtime: the pose tick it used
  std::int64_t stamp_ns = 0;           ///< [ns]
  core::Vec2 v_world = core::Vec2::Zero();  ///< saturated world velocity [m/s]
  double omega = 0.0;                  ///< yaw rate, CCW [rad/s] (the laws command none: 0)
};

/// The plant's stop signal (LockstepTick): sent once, stop = true, tick = the steps done.
struct TickSample {
  std::int64_t tick = 0;               ///< step k
  double t = 0.0;                      ///< t_k = core::step_time(k, dt) [s]
  std::int64_t stamp_ns = 0;           ///< [ns]
  bool stop = false;                   ///< the run is over
};

}  // namespace cefc::agent
