// `cefc run`'s launcher: spawns the run's processes through runtime::ProcessSupervisor,
// waits for their readiness, follows the run with a progress bar, and stops them.
//
//   Launcher l(options);
//   l.spawn("plant", argv, log);            // index 0: the plant, always first
//   l.spawn("agent_1", argv, log); ...
//   l.spawn_ready_waiter(argv, log);        // `cefc wait-ready ...` (readiness over DDS)
//   l.watch(net_sup, "cefc-netem ...", log) // optional: a helper that must stay up
//   LaunchOutcome r = l.run(sim_time);      // ready, then until the plant ends
//   l.stop();                               // plant, then the rest: SIGTERM, SIGKILL after grace
//
// Readiness: the ready waiter (`cefc wait-ready`, tools/cmd_wait_ready.cpp) is a child on
// the run's domain and config (in packet mode inside robot 0's namespace) that exits 0
// once the plant and every agent announced over DDS (idl/ready.hpp); exit 3 = start
// timeout, and its log says who is missing. No files are polled.
// Failure: any child that ends before the plant may (non-zero, or at all before the
// start), the helper ending, --timeout, the start timeout. The first failure is the
// outcome's one-line error (with the failing child's log tail). Ctrl-C: interrupted.
// Units: seconds of wall time.
#pragma once

#include <chrono>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "runtime/supervisor.hpp"

namespace cefc::tools::run {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0);
/// printf %g with `precision` significant digits.
std::string fmt(double v, int precision = 4);

/// cefc-agent / cefc-plant / cefc-netem: $ENV, next to cefc, or in the build tree's
/// subdir beside tools/. Throws std::runtime_error listing where it looked.
std::filesystem::path find_executable(const std::string& name, const std::string& subdir, const char* env);

/// `requested` when >= 0 (std::invalid_argument above dds::kMaxDomainId), else a domain in
/// 20..89 whose first discovery port on 127.0.0.1 is free.
int pick_domain(int requested);

struct LaunchOptions {
  double start_timeout_s = 30.0;  ///< until the waiter reports every process ready
  double timeout_s = 0.0;         ///< whole run from `t0`; 0 = none
  double stop_grace_s = 3.0;      ///< SIGTERM -> SIGKILL
  bool progress = false;          ///< progress bar on stderr (terminal only)
  double total_s = 0.0;           ///< simulated time of the whole run (the bar's 100 %)
  Clock::time_point t0 = Clock::now();
};

struct LaunchOutcome {
  bool interrupted = false;
  bool failed = false;
  std::string error;    ///< the first failure, one line (plus a log tail)
  double ready_s = -1;  ///< start to ready; -1 = never ready
  double run_s = 0.0;   ///< ready to the plant's end
};

class Launcher {
 public:
  explicit Launcher(LaunchOptions o) : o_(std::move(o)) {}
  size_t spawn(const std::string& name, const std::vector<std::string>& argv, const std::filesystem::path& log);
  void spawn_ready_waiter(const std::vector<std::string>& argv, const std::filesystem::path& log);
  /// A helper that must keep running (child 0 of `sup`, e.g. the packet router).
  void watch(runtime::ProcessSupervisor& sup, std::string what, std::filesystem::path log);
  /// Writes "name pid" per child (and the watched helper's).
  void write_pids(const std::filesystem::path& file) const;
  /// Waits for readiness, then until the plant ends; `sim_time` gives the simulated time
  /// for the progress bar.
  LaunchOutcome run(const std::function<double(double run_wall_s)>& sim_time);
  /// Stops the plant, then every other child (SIGTERM, SIGKILL after the grace).
  void stop();
  const runtime::ProcessSupervisor& children() const { return sup_; }
  static constexpr size_t kPlant = 0;

 private:
  void check(bool plant_may_end, LaunchOutcome& r);
  LaunchOptions o_;
  runtime::ProcessSupervisor sup_;
  runtime::ProcessSupervisor waiter_;
  runtime::ProcessSupervisor* helper_ = nullptr;
  std::string helper_what_;
  std::filesystem::path helper_log_;
};

}  // namespace cefc::tools::run
