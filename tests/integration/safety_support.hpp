// Helpers of the attack and fault tests (safety_test.cpp, agent_safety_test.cpp,
// security_test.cpp): the paper scenario, `cefc run` arguments, starting a run and its
// `cefc sim` reference, the run's pids, the hostile participant's argv, waiting for rows,
// and the checks a test ends with (bit-identical to `cefc sim`, no process left).
// Helpers that cannot go on throw std::runtime_error (gtest reports it as a failure).
#pragma once

#include <signal.h>
#include <sys/types.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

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

// Runs `cefc sim` on `sc` into dir/sim (log dir/sim.log, at most 60 s); throws unless it
// exited 0. Returns dir/sim.
inline fs::path run_sim_reference(runtime::ProcessSupervisor& sup, const fs::path& dir, const fs::path& sc) {
  const fs::path sim_out = dir / "sim";
  const auto ex = run_to_end(sup, "sim", {kCefc, "sim", sc.string(), "--out", sim_out.string(), "--no-figures",
                                          "--quiet"},
                             dir / "sim.log", milliseconds(60000));
  if (!ex.ok()) throw std::runtime_error("cefc sim: " + ex.describe() + "\n" + file_text(dir / "sim.log"));
  return sim_out;
}

// Starts `cefc run` (run_args, then `extra`) into `out`, log dir/run.log, and waits up to
// 30 s for it to have started (wait_run_started); throws if it did not. Returns the
// child's index in `sup`.
inline size_t start_run(runtime::ProcessSupervisor& sup, const fs::path& dir, const fs::path& sc,
                        const fs::path& out, int domain, const std::string& mode,
                        const std::vector<std::string>& extra = {}) {
  std::vector<std::string> args = run_args(sc, out, domain, mode);
  args.insert(args.end(), extra.begin(), extra.end());
  const size_t run = sup.spawn("run", args, dir / "run.log");
  if (!wait_run_started(out, milliseconds(30000)))
    throw std::runtime_error("cefc run did not start:\n" + file_text(dir / "run.log"));
  return run;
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

// Runs the hostile peers of `attacks` at once (a lockstep step takes tens of
// microseconds: attackers one after the other could find the run over) and expects each
// to end with 0 within 20 s; their logs are DIR/hostile<k>.log.
inline void run_hostiles(runtime::ProcessSupervisor& sup, const fs::path& dir, const fs::path& out,
                         int domain, const std::string& mode,
                         const std::vector<std::vector<std::string>>& attacks) {
  std::vector<size_t> ids;
  for (const auto& a : attacks) {
    const std::string name = "hostile" + std::to_string(ids.size());
    ids.push_back(sup.spawn(name, hostile(out, domain, mode, a), dir / (name + ".log")));
  }
  for (size_t k = 0; k < ids.size(); ++k) {
    const fs::path log = dir / ("hostile" + std::to_string(k) + ".log");
    if (!sup.wait(ids[k], std::chrono::milliseconds(20000))) {
      ADD_FAILURE() << "hostile" << k << " did not end within 20 s (log " << log << ")";
      sup.stop(ids[k], std::chrono::milliseconds(3000));
    }
    const auto ex = sup.child(ids[k]).exit.value_or(runtime::ChildExit{});
    EXPECT_TRUE(ex.ok()) << ex.describe() << " " << file_text(log);
  }
}

// Rows written so far (0 while the writer has not flushed its header).
inline size_t rows_so_far(const fs::path& csv) {
  try {
    return fs::exists(csv) ? io::read_trajectory_csv(csv).size() : 0;
  } catch (const std::exception&) {
    return 0;
  }
}

// Waits until `csv` has at least `rows` rows; throws after `bound`.
inline void wait_rows(const fs::path& csv, size_t rows, milliseconds bound = milliseconds(60000)) {
  const auto end = std::chrono::steady_clock::now() + bound;
  while (rows_so_far(csv) < rows) {
    if (std::chrono::steady_clock::now() > end) throw std::runtime_error(csv.string() + " has no rows");
    std::this_thread::sleep_for(milliseconds(50));
  }
}

// A realtime `cefc run` of paper_yaml(duration_s) into dir/run whose agent 1 is frozen
// (SIGSTOP ... SIGCONT) for each of `freezes` in turn, `gap` apart, once its loop runs
// (robot_1.csv has 50 rows). Returns the run's index in `sup`; throws if agent 1 has no pid.
inline size_t run_freezing_agent1(runtime::ProcessSupervisor& sup, const fs::path& dir, int domain,
                                  double duration_s, const std::vector<milliseconds>& freezes,
                                  milliseconds gap = milliseconds(0)) {
  const fs::path sc = write_file(dir / "paper.yaml", paper_yaml(duration_s));
  const fs::path out = dir / "run";
  const size_t run = start_run(sup, dir, sc, out, domain, "realtime");
  const pid_t agent1 = pid_of(out, "agent_1");
  if (agent1 <= 0) throw std::runtime_error("no pid of agent_1 in " + (out / "logs" / "pids.txt").string());
  wait_rows(out / "robot_1.csv", 50, milliseconds(30000));
  for (const milliseconds f : freezes) {
    ::kill(agent1, SIGSTOP);
    std::this_thread::sleep_for(f);
    ::kill(agent1, SIGCONT);
    std::this_thread::sleep_for(gap);
  }
  return run;
}

// Agent i's closing JSON (DIR/agent_<i>.json).
inline nlohmann::json agent_json(const fs::path& out, int i) {
  return read_json(out / ("agent_" + std::to_string(i) + ".json"));
}

// The run's merged trajectory equals `cefc sim`'s, bit for bit (`what` names the cause
// of a difference).
inline void expect_same_as_sim(const fs::path& sim_out, const fs::path& out, const std::string& what) {
  const auto a = io::read_trajectory_csv(sim_out / "trajectory.csv");
  const auto b = io::read_trajectory_csv(out / "trajectory.csv");
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(max_abs_difference(a, b), 0.0) << what;
}

// No process is left: neither a child `cefc run` recorded in out/logs/pids.txt nor any
// child of `sup`.
inline void expect_nothing_left(const fs::path& out, runtime::ProcessSupervisor& sup) {
  expect_run_children_gone(out);
  expect_all_gone(sup);
}

}  // namespace cefc::it
