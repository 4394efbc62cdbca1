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
// Supervision (LaunchOptions::supervision): kAbort (the default) fails the run when a
// child fails; kRestart starts a restartable child (spawn(..., true): the agents) that
// ended not cleanly while the plant runs again with the same argv after restart_delay_s
// (its log gets a "--- restart k ---" line and goes on), at most max_restarts times
// per child (the new incarnation moves the dead one's files aside itself:
// io/incarnations.hpp). Its neighbours fall back meanwhile (agent/neighbour_tracker.hpp) and
// take the new writer once the old one's liveliness was lost. A failure before the run
// is ready is never restarted (a start failure is not a fault to ride out).
// Units: seconds of wall time.
#pragma once

#include <chrono>
#include <filesystem>
#include <functional>
#include <map>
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

enum class Supervision { kAbort, kRestart };
/// "abort" / "restart"; std::invalid_argument naming --supervise otherwise.
Supervision supervision_from_string(const std::string& s);
const char* to_string(Supervision s);

struct LaunchOptions {
  double start_timeout_s = 30.0;  ///< until the waiter reports every process ready
  double timeout_s = 0.0;         ///< whole run from `t0`; 0 = none
  double stop_grace_s = 3.0;      ///< SIGTERM -> SIGKILL
  bool progress = false;          ///< progress bar on stderr (terminal only)
  double total_s = 0.0;           ///< simulated time of the whole run (the bar's 100 %)
  Clock::time_point t0 = Clock::now();
  Supervision supervision = Supervision::kAbort;
  int max_restarts = 3;           ///< per restartable child (kRestart)
  double restart_delay_s = 0.5;   ///< a dead child is restarted this long after it was reaped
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
  /// `restartable`: kRestart may start it again when it fails mid-run (the agents).
  size_t spawn(const std::string& name, const std::vector<std::string>& argv, const std::filesystem::path& log,
               bool restartable = false);
  void spawn_ready_waiter(const std::vector<std::string>& argv, const std::filesystem::path& log);
  /// A helper that must keep running (child 0 of `sup`, e.g. the packet router).
  void watch(runtime::ProcessSupervisor& sup, std::string what, std::filesystem::path log);
  /// Writes "name pid" per child (and the watched helper's); written again after a restart.
  void write_pids(const std::filesystem::path& file);
  /// Restarts so far per child name (kRestart); children never restarted are absent.
  std::map<std::string, int> restarts() const;
  /// Waits for readiness, then until the plant ends; `sim_time` gives the simulated time
  /// for the progress bar, drawn first when the run is ready (t = 0 in lockstep: the
  /// plant starts stepping then) and last at the plant's end.
  LaunchOutcome run(const std::function<double(double run_wall_s)>& sim_time);
  /// Stops the plant, then every other child (SIGTERM, SIGKILL after the grace).
  void stop();
  const runtime::ProcessSupervisor& children() const { return sup_; }
  static constexpr size_t kPlant = 0;

 private:
  void check(bool plant_may_end, LaunchOutcome& r);
  /// kRestart: whether child i (ended, not ok) is restarted now or later; false = a
  /// failure (`why_not` then says why, when the restart limit was the reason).
  bool restart_later(size_t i, std::string& why_not);
  LaunchOptions o_;
  std::vector<bool> restartable_;
  std::map<size_t, Clock::time_point> dead_since_;
  std::filesystem::path pids_file_;
  runtime::ProcessSupervisor sup_;
  runtime::ProcessSupervisor waiter_;
  runtime::ProcessSupervisor* helper_ = nullptr;
  std::string helper_what_;
  std::filesystem::path helper_log_;
};

}  // namespace cefc::tools::run
