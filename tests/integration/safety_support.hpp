// Helpers of the attack and fault tests (safety_test.cpp, agent_safety_test.cpp): the
// paper scenario, `cefc run` arguments, the run's pids, the hostile participant's argv.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "io/trajectory_csv.hpp"
#include "run_test_support.hpp"

namespace cefc::it {

inline const std::string kHostile = CEFC_IT_CEFC_HOSTILE_PEER;

// The paper's three robots (leader 4 m, follower 8 m behind robot 0), baseline law,
// v_max 1 m/s per axis: the robots move at saturation for the first seconds.
inline std::string paper_yaml(double duration_s) {
  return "law: {name: baseline, k: 1.0}\n"
         "limits: {v_max: 1.0}\n"
         "time: {dt: 0.01, duration: " + std::to_string(duration_s) + "}\n"
         "record: {every: 1}\n";
}

inline std::vector<std::string> run_args(const fs::path& scenario, const fs::path& out, int domain,
                                  const std::string& mode) {
  return {kCefc, "run", scenario.string(), "--out", out.string(), "--mode", mode,
          "--domain", std::to_string(domain), "--no-figures", "--quiet", "--timeout", "120"};
}

// Waits for the run's dds.xml, then for the plant to be running (logs/pids.txt).
inline bool wait_run_started(const fs::path& out, std::chrono::milliseconds timeout) {
  return wait_files({out / "dds.xml", out / "logs" / "pids.txt"}, timeout);
}

inline pid_t pid_of(const fs::path& out, const std::string& child) {
  std::ifstream in(out / "logs" / "pids.txt");
  std::string name;
  pid_t pid = -1;
  while (in >> name >> pid) {
    if (name == child) return pid;
  }
  return -1;
}

inline std::vector<std::string> hostile(const fs::path& out, int domain, const std::string& mode,
                                 std::vector<std::string> args) {
  std::vector<std::string> a{kHostile, "--domain", std::to_string(domain), "--dds-config",
                             (out / "dds.xml").string(), "--mode", mode};
  a.insert(a.end(), args.begin(), args.end());
  return a;
}

// Rows written so far (0 while the writer has not flushed its header).
inline size_t rows_so_far(const fs::path& csv) {
  try {
    return fs::exists(csv) ? io::read_trajectory_csv(csv).size() : 0;
  } catch (const std::exception&) {
    return 0;
  }
}

}  // namespace cefc::it
