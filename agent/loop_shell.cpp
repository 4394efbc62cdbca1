#include "agent/loop_shell.hpp"

#include <cmath>

namespace cefc::agent {

LoopShell::LoopShell(const core::Scenario& sc, int robot, TimeMode mode, const FollowerConfig& config,
                     Transport& transport, DiagnosticsSink& sink)
    : i_(robot),
      tr_(transport),
      sink_(sink),
      tracker_(sc, robot, mode, &sink) {
  FollowerSetup setup;
  setup.follower = config;
  follower_.configure(setup);  // throws std::invalid_argument on a bad config
  follower_.activate(0.0);     // the loops count periods themselves: step() takes the index
}

void LoopShell::pin_writers() {
  for (const auto& [robot, writer] : tr_.neighbour_writers()) tracker_.pin_writer(robot, writer);
}

bool LoopShell::accept_pose(const PoseSample& p, std::int64_t max_tick) {
  const std::uint64_t plant = tr_.plant_pose_writer();
  if (p.robot_id != i_ || (plant != 0 && p.writer != plant)) {
    on_dropped(Dropped::kForeignPose, i_, 1);
    return false;
  }
  if (!std::isfinite(p.pose.x) || !std::isfinite(p.pose.y) || !std::isfinite(p.pose.theta)) {
    ++pose_nonfinite_;
    return false;
  }
  if (p.tick < 0 || p.tick > max_tick) {
    if (implausible_poses_++ == 0) sink_.on_event({EventKind::kImplausiblePose, i_, p.tick, max_tick});
    return false;
  }
  return true;
}

void LoopShell::on_dropped(Dropped kind, int robot_id, std::int64_t count) {
  if (kind != Dropped::kForeignPose) {
    tracker_.count_dropped(kind, robot_id, count);
    return;
  }
  if (foreign_poses_ == 0 && count > 0) sink_.on_event({EventKind::kForeignPose, i_, count});
  foreign_poses_ += count;
}

void LoopShell::on_stop(std::uint64_t writer, std::int64_t at) {
  const std::uint64_t plant = tr_.plant_tick_writer();
  if (plant != 0 && writer != plant) {
    ++rejected_stops_;
    sink_.on_event({EventKind::kStopRejected, i_, at});
    return;
  }
  stop_signal_ = true;
}

StateSample LoopShell::state(std::int64_t tick, std::int64_t stamp_ns, const core::Pose2& pose) const {
  StateSample s;
  s.robot_id = i_;
  s.tick = tick;
  s.stamp_ns = stamp_ns;
  s.pose = pose;
  s.v = v_prev_;
  s.set_law(out_);
  return s;
}

CommandSample LoopShell::command(std::int64_t tick, std::int64_t stamp_ns, const core::Vec2& v) const {
  CommandSample c;
  c.robot_id = i_;
  c.tick = tick;
  c.stamp_ns = stamp_ns;
  c.v_world = v;
  return c;
}

void LoopShell::stop_robot(std::int64_t tick, std::int64_t stamp_ns, std::int64_t silent_ms,
                           std::int64_t bound_ms) {
  tr_.send_command(command(tick, stamp_ns, core::Vec2::Zero()));  // best effort
  plant_silent_ = true;
  plant_silent_ms_ = bound_ms;
  sink_.on_event({EventKind::kPlantSilent, i_, silent_ms, bound_ms});
}

void LoopShell::report(Summary& s) const {
  s.robot = i_;
  tracker_.report(s);
  s.hold_periods = follower_.hold_steps();
  s.tail_periods = follower_.tail_steps();
  s.law_nonfinite = follower_.law_nonfinite();
  s.pose_nonfinite = pose_nonfinite_;
  s.foreign_poses = foreign_poses_;
  s.implausible_poses = implausible_poses_;
  s.rejected_stop_ticks = rejected_stops_;
  s.plant_silent = plant_silent_;
  s.plant_silent_ms = plant_silent_ms_;
}

}  // namespace cefc::agent
