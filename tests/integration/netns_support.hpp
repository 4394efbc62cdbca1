// Helpers of the tests that run processes in network namespaces through cefc-netem
// (netem_router_test, netem_dds_sample_test): the skip rule, unique run ids, spawning
// with the output to a file, and bounded waits that SIGKILL only the test's own pid.
#pragma once

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>

#include <nlohmann/json.hpp>

#include "netem/router/netns.hpp"
#include "netem/router/topology.hpp"

extern char** environ;

namespace cefc::it {

/// Why a namespace test cannot run here, or "" when it can.
inline std::string netns_skip_reason() {
  if (::geteuid() != 0) return "needs root (network namespaces, TUN devices)";
  if (::access("/dev/net/tun", R_OK | W_OK) != 0) return "/dev/net/tun is missing";
  if (cefc::netem::router::run_command({"ip", "-V"}) != 0) return "iproute2 `ip` is missing";
  return "";
}

/// Skips the calling test (GTEST_SKIP) when netns_skip_reason() gives a reason.
#define CEFC_SKIP_UNLESS_NETNS()                                        \
  do {                                                                  \
    const std::string cefc_why = cefc::it::netns_skip_reason();         \
    if (!cefc_why.empty()) GTEST_SKIP() << cefc_why;                    \
  } while (0)

/// A run id for cefc-netem: `prefix` and 5 random hex digits (names stay unique per run).
inline std::string unique_run(char prefix) {
  std::random_device rd;
  char b[8];
  std::snprintf(b, sizeof b, "%c%05x", prefix, rd() & 0xfffffu);
  return b;
}

/// Starts argv (PATH lookup) with stdout and stderr to out_path; -1 on failure.
inline pid_t spawn_logged(const std::vector<std::string>& argv, const std::string& out_path) {
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  pid_t pid = -1;
  const int rc = posix_spawnp(&pid, args[0], &fa, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  return rc == 0 ? pid : -1;
}

/// Waits up to timeout for pid (one the test spawned); SIGKILL after it. Returns the
/// exit status or -1.
inline int wait_for(pid_t pid, double timeout_s) {
  if (pid <= 0) return -1;
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  int status = 0;
  while (std::chrono::steady_clock::now() < end) {
    if (::waitpid(pid, &status, WNOHANG) == pid) return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ::kill(pid, SIGKILL);
  ::waitpid(pid, &status, 0);
  return -1;
}

inline std::string slurp(const std::string& path) {
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

using cefc::netem::router::Layout;

/// One cefc-netem `up` process for a test, stopped (SIGTERM) and checked in stop().
class RouterProcess {
 public:
  /// Needs CEFC_NETEM_EXE defined by the test target. "@DIR@" in an argument of `extra`
  /// becomes dir() (the test's files there are kept with the router's on failure).
  RouterProcess(int robots, std::vector<std::string> extra, char run_prefix = 'z')
      : layout_(unique_run(run_prefix), robots), dir_("/tmp/cefc-netem-test-" + layout_.run) {
    ::mkdir(dir_.c_str(), 0755);
    for (auto& a : extra) {
      if (const auto at = a.find("@DIR@"); at != std::string::npos) a.replace(at, 5, dir_);
    }
    std::vector<std::string> argv = {CEFC_NETEM_EXE, "up", "--robots", std::to_string(robots),
                                     "--run", layout_.run, "--counters", counters_path(),
                                     "--counters-interval", "0.2"};
    argv.insert(argv.end(), extra.begin(), extra.end());
    pid_ = spawn_logged(argv, dir_ + "/router.log");
    // Ready when the state file says so.
    const std::string state = cefc::netem::router::state_path(layout_.run);
    for (int k = 0; k < 500 && pid_ > 0; ++k) {
      if (slurp(state).find("\"routing\"") != std::string::npos) {
        ready_ = true;
        break;
      }
      int st = 0;
      if (::waitpid(pid_, &st, WNOHANG) == pid_) {
        pid_ = -1;
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }
  ~RouterProcess() {
    stop();
    cefc::netem::router::down_run(layout_.run);  // whatever a failed test left
    // Logs, counters and configs stay only for a failed test, to look at.
    if (!::testing::Test::HasFailure()) {
      std::filesystem::remove_all(dir_);
    } else {
      std::printf("[ router ] kept for the failure: %s (router.log, counters.json)\n", dir_.c_str());
    }
  }
  bool ready() const { return ready_; }
  const Layout& layout() const { return layout_; }
  std::string counters_path() const { return dir_ + "/counters.json"; }
  std::string dir() const { return dir_; }
  std::string log() const { return slurp(dir_ + "/router.log"); }

  /// SIGTERM, wait; returns the exit status. The counters file is final afterwards.
  int stop() {
    if (pid_ <= 0) return exit_status_;
    ::kill(pid_, SIGTERM);
    exit_status_ = wait_for(pid_, 10.0);
    pid_ = -1;
    return exit_status_;
  }
  nlohmann::json counters() const { return nlohmann::json::parse(slurp(counters_path())); }

 private:
  Layout layout_;
  std::string dir_;
  pid_t pid_ = -1;
  bool ready_ = false;
  int exit_status_ = -1;
};

}  // namespace cefc::it
