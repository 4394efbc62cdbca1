// Child-process supervision for `cefc run`: spawn (fork + execve) with stdout and stderr
// redirected to a log file, non-blocking reaping, SIGTERM then SIGKILL after a grace
// period. Children die with their parent: each sets PR_SET_PDEATHSIG = SIGTERM between
// fork and exec (why not posix_spawn: it cannot) and exits at once if the parent was
// already gone then (getppid() != the spawning pid). Linux sends it when the THREAD that
// called spawn() ends, so spawn from a thread that lives as long as the children (the
// main thread). So kill -9 of `cefc run` stops its plant and agents (SIGTERM: they stop
// and write their files) instead of leaving them to run the scenario out. Only pids this object spawned are ever signalled, and only while they are
// known to be unreaped (a reaped pid may already belong to someone else).
#pragma once

#include <sys/types.h>

#include <chrono>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace cefc::runtime {

/// How a child ended, as waitpid reported it.
struct ChildExit {
  int code = -1;     ///< exit status when it exited normally, else -1
  int signal = 0;    ///< terminating signal, else 0
  bool ok() const { return signal == 0 && code == 0; }
  /// "exit 0", "exit 4", "signal 9 (Killed)".
  std::string describe() const;
};

struct Child {
  std::string name;                  ///< "plant", "agent_3"
  std::vector<std::string> argv;     ///< argv[0] is the executable's path
  std::filesystem::path log;         ///< stdout and stderr go here (truncated at start)
  pid_t pid = -1;
  std::optional<ChildExit> exit;     ///< set once reaped
  bool signalled_by_us = false;      ///< we sent SIGTERM/SIGKILL (a stop we asked for)
  std::vector<ChildExit> earlier;    ///< how each earlier incarnation ended (respawn)
  bool running() const { return pid > 0 && !exit.has_value(); }
};

class ProcessSupervisor {
 public:
  ProcessSupervisor() = default;
  /// Stops every child still running (SIGTERM, SIGKILL after 1 s) and reaps it.
  ~ProcessSupervisor();
  ProcessSupervisor(const ProcessSupervisor&) = delete;
  ProcessSupervisor& operator=(const ProcessSupervisor&) = delete;

  /// Starts argv (argv[0] an executable path) with stdin from /dev/null and stdout and
  /// stderr appended to `log` (created, truncated). Returns the child's index. Throws
  /// std::runtime_error naming the executable and the errno text when it cannot start.
  size_t spawn(const std::string& name, const std::vector<std::string>& argv,
               const std::filesystem::path& log);

  /// Starts child i again (it must have ended) with the same name and argv; its output
  /// is appended to the same log after a line "--- <why> ---". The ended incarnation's
  /// exit moves to `earlier`. Throws as spawn() does; std::logic_error if i still runs.
  void respawn(size_t i, const std::string& why);

  /// Reaps every child that has ended, without blocking. Returns the indexes reaped.
  std::vector<size_t> poll();

  /// Sends SIGTERM to child i (if running), waits up to `grace` for it to end, then
  /// SIGKILL and reaps it. Returns when it is reaped.
  void stop(size_t i, std::chrono::milliseconds grace);
  /// The same for every running child at once: SIGTERM to all, one shared grace period,
  /// SIGKILL to whoever is left.
  void stop_all(std::chrono::milliseconds grace);

  /// Waits until child i ended or `timeout` passed; returns whether it ended.
  bool wait(size_t i, std::chrono::milliseconds timeout);

  const std::vector<Child>& children() const { return children_; }
  const Child& child(size_t i) const { return children_.at(i); }
  bool any_running() const;

 private:
  pid_t start(const std::string& name, const std::vector<std::string>& argv, const std::filesystem::path& log,
              bool truncate);
  void reap(size_t i, int status);
  void reap_blocking(size_t i);
  void signal(size_t i, int sig);

  std::vector<Child> children_;
};

/// Runs argv (argv[0] an executable path) to its end, stdin from /dev/null, stdout and
/// stderr to `log` (truncated), and returns how it ended. The one way cefc runs a
/// short-lived helper (the plotting scripts, cefc-netem layout/down). Throws
/// std::runtime_error when it cannot start (ProcessSupervisor::spawn).
ChildExit run_child(const std::string& name, const std::vector<std::string>& argv,
                    const std::filesystem::path& log);

/// Directory of the running executable (/proc/self/exe), empty if unknown.
std::filesystem::path self_exe_dir();

/// The last `max_lines` lines of a child's log, each indented by four spaces (for error
/// messages that quote why a child failed).
std::string log_tail(const std::filesystem::path& file, size_t max_lines);

}  // namespace cefc::runtime
