// Helpers for the `cefc run` integration tests, on top of process_run.hpp: running
// cefc / cefc-agent / cefc-plant as children of the test through the same
// runtime::ProcessSupervisor as `cefc run` (so only pids the test started are ever signalled),
// and the checks every test ends with (no process outlives the test).
#pragma once

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "dds/config.hpp"
#include "process_run.hpp"
#include "runtime/supervisor.hpp"

namespace cefc::it {

namespace fs = std::filesystem;
using std::chrono::milliseconds;

inline const std::string kCefc = CEFC_IT_CEFC;

// Followers start 0.5 m off their slots behind a leader 1.1 m off robot 0's, which
// moves at 0.3 m/s along x: by `cefc sim`, baseline reaches every follower within
// 5 cm at t = 3.8 s (n = 3), 6.0 s (n = 6) and 8.8 s (n = 10) of the 20 s run.
inline std::string near_chain_yaml(int n, double duration_s) {
  return "chain: {n: " + std::to_string(n) +
         ", leader: [-1, 0.5, 0], step: [-0.5, 1.0]}\n"
         "reference: [{v: [0.3, 0.0]}]\n"
         "law: {name: baseline, k: 1.0}\n"
         "limits: {v_max: 1.0}\n"
         "time: {dt: 0.01, duration: " + std::to_string(duration_s) + "}\n"
         "metrics: {threshold: 0.05}\n"
         "record: {every: 1}\n";
}


/// Every pid `cefc run` recorded in DIR/logs/pids.txt is gone.
inline void expect_run_children_gone(const fs::path& out) {
  std::ifstream in(out / "logs" / "pids.txt");
  ASSERT_TRUE(in) << "no " << (out / "logs" / "pids.txt");
  std::string name;
  pid_t pid = 0;
  int count = 0;
  while (in >> name >> pid) {
    ++count;
    EXPECT_FALSE(pid_alive(pid)) << name << " (pid " << pid << ") outlived cefc run";
  }
  EXPECT_GT(count, 0);
}

/// Every child the supervisor started has been reaped and its pid is gone.
inline void expect_all_gone(runtime::ProcessSupervisor& sup) {
  sup.stop_all(milliseconds(2000));
  for (const auto& c : sup.children()) {
    EXPECT_FALSE(c.running()) << c.name;
    EXPECT_FALSE(pid_alive(c.pid)) << c.name << " (pid " << c.pid << ") outlived the test";
  }
}

/// Runs a command to its end (at most `timeout`); a child still running then is
/// killed and the test fails.
inline runtime::ChildExit run_to_end(runtime::ProcessSupervisor& sup, const std::string& name,
                                   const std::vector<std::string>& argv, const fs::path& log,
                                   milliseconds timeout) {
  const size_t i = sup.spawn(name, argv, log);
  if (!sup.wait(i, timeout)) {
    ADD_FAILURE() << name << " did not end within " << timeout.count() << " ms (log " << log << ")";
    sup.stop(i, milliseconds(3000));
  }
  return sup.child(i).exit.value_or(runtime::ChildExit{});
}

/// A Cyclone config for a test's own processes (loopback, unicast, its domain).
inline fs::path write_dds_config(const fs::path& dir, int domain, int participants) {
  dds::ConfigOptions o;
  o.domain_id = domain;
  o.participants = participants;
  const fs::path f = dir / "dds.xml";
  dds::write_config_file(f.string(), o);
  return f;
}

}  // namespace cefc::it
