// The launch stage of `cefc run` (plan -> launch -> collect -> report): starts the
// plan's processes (tools/run/launcher.hpp: spawn, readiness over DDS, supervision, a
// progress bar of the plant's simulated time from t = 0, stop), the packet router
// first with --net packet, and stops everything in every path (children, then the
// router, then `cefc-netem down`). Its result is a LaunchRecord: plain data, written to
// DIR/launch.json so the collect stage (tools/run/collect.hpp, `cefc collect`) reads
// the same facts whether it runs inside `cefc run` or later on the directory.
//
// launch.json: tools/run/launch_record.hpp. A child that did not exit cleanly when
// stopped fails the launch.
#pragma once

#include <filesystem>
#include <string>

#include "tools/run/launch_record.hpp"
#include "tools/run/launcher.hpp"
#include "tools/run/plan.hpp"

namespace cefc::tools::run {

struct PacketNet;

/// What the launch takes from the command line besides the plan.
struct LaunchSettings {
  double start_timeout_s = 30.0, timeout_s = 0.0, stop_grace_s = 3.0;
  bool progress = false;
  Supervision supervision = Supervision::kAbort;
  int max_restarts = 3;
  std::string secure_text;  ///< "" plain; else LaunchRecord::secure's text
  Clock::time_point t0 = Clock::now();
};

/// Runs the plan to its end (see above), writes DIR/launch.json and returns the record.
/// `sc`: the run's scenario (after --set).
/// `pnet`: prepared (PacketNet::prepare) when the plan is packet, else unused.
/// `final_out`: where the results will be (error texts name paths there).
LaunchRecord launch_run(const RunPlan& p, const core::Scenario& sc, const LaunchSettings& s, PacketNet& pnet,
                        const std::filesystem::path& final_out);

}  // namespace cefc::tools::run
