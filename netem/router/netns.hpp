// Namespace and TUN set-up and teardown for one run (see topology.hpp for the names).
// Robot i: `ip netns add`, lo up, rp_filter off and IPv6 off in the namespace, a TUN
// (IFF_TUN | IFF_NO_PI) opened here in the root namespace and moved into robot i's
// namespace (the fd stays ours), address /24 (the kernel adds the subnet route through
// the TUN), MTU, up. Nothing outside the run's namespaces is touched.
//
// The state file /run/cefc-netem/<RUN>.json lists what was created; it is written before
// the first namespace exists and updated after each, so `down` can undo a crashed run.
// A TUN is not persistent: it vanishes when the router's fd closes, whatever the cause.
#pragma once

#include <string>
#include <vector>

#include "netem/router/topology.hpp"

namespace cefc::netem::router {

inline constexpr const char* kStateDir = "/run/cefc-netem";

/// Runs argv[0] (searched in PATH) with argv, no shell; returns its exit status (or
/// 128 + signal). Output goes to stderr only when `quiet` is false.
int run_command(const std::vector<std::string>& argv, bool quiet = true);

/// Opens /dev/net/tun as `name` (IFF_TUN | IFF_NO_PI), non-blocking, close-on-exec.
/// Throws std::system_error.
int open_tun(const std::string& name);

/// Namespaces whose name matches cefc<run>_r<i> (listing /run/netns).
std::vector<std::string> list_cefc_netns();

struct RunState {
  std::string run;
  int pid = 0;
  int robots = 0;
  int mtu = 0;
  std::string subnet;
  std::string status;                  ///< "setting-up", "routing"
  std::vector<std::string> netns;      ///< created namespaces
  std::vector<std::string> tuns;
  std::vector<std::string> addresses;
};

std::string state_path(const std::string& run);
/// Atomic (write + rename). Throws std::runtime_error.
void write_state(const RunState& s);
/// Throws std::runtime_error when missing or malformed.
RunState read_state(const std::string& path);

/// The namespaces and TUN fds of a run; its destructor tears everything down.
class NetnsSetup {
 public:
  /// Creates everything (throws std::runtime_error naming the failed step, after undoing
  /// what it made).
  NetnsSetup(const Layout& layout, int mtu);
  ~NetnsSetup();
  NetnsSetup(const NetnsSetup&) = delete;
  NetnsSetup& operator=(const NetnsSetup&) = delete;

  const std::vector<int>& tun_fds() const { return fds_; }
  RunState& state() { return state_; }
  /// Closes the TUNs, deletes the namespaces, removes the state file. Idempotent.
  void teardown();

 private:
  void create_robot(int i);
  Layout layout_;
  int mtu_;
  std::vector<int> fds_;
  RunState state_;
  bool torn_down_ = false;
};

/// Removes a run: SIGTERM to a still-running router of that run (checked by
/// /proc/<pid>/comm), every namespace listed or matching cefc<run>_r*, the state file.
/// Returns how many namespaces it deleted. Idempotent.
int down_run(const std::string& run);
/// down_run for every state file plus every namespace matching cefc*_r*.
int down_all();

}  // namespace cefc::netem::router
