// Support for the multi-process integration tests that need nothing from tools/:
// temporary files and directories, a plant and n agents started as real processes
// (ProcessRun: only the pids it spawned are ever signalled), the in-process simulator's
// rows (RowSink) and row comparisons (bit for bit, or the largest difference).
// run_test_support.hpp adds the tools/runtime::ProcessSupervisor-based helpers on top.
//
// Needs CEFC_IT_AGENT, CEFC_IT_PLANT (executables) and CEFC_IT_SCENARIOS (directory).
#pragma once

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "io/trajectory_csv.hpp"
#include "sim/simulator.hpp"

extern char** environ;

namespace cefc::it {

namespace fs = std::filesystem;
using std::chrono::milliseconds;

inline const std::string kAgent = CEFC_IT_AGENT;
inline const std::string kPlant = CEFC_IT_PLANT;
inline const fs::path kScenarios = CEFC_IT_SCENARIOS;

/// A fresh directory under the build's temp area, removed when the test passed.
class TempDir {
 public:
  explicit TempDir(const std::string& name)
      : path_(fs::temp_directory_path() / ("cefc_it_" + name + "_" + std::to_string(::getpid()))) {
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  /// Removed when the test passed; kept (and named) when it failed: the run's logs,
  /// records and summary are the failure's cause.
  ~TempDir() {
    if (!::testing::Test::HasFailure()) {
      std::error_code ec;
      fs::remove_all(path_, ec);
    } else {
      std::printf("[ kept ] %s (the failed test's run: logs, records, summary)\n", path_.c_str());
    }
  }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

inline fs::path write_file(const fs::path& file, const std::string& text) {
  std::ofstream f(file);
  f << text;
  return file;
}

/// TEXT as TMP/cefc_<name>_<pid>.yaml (the caller removes it).
inline fs::path write_temp_scenario(const std::string& name, const std::string& text) {
  return write_file(
      fs::temp_directory_path() / ("cefc_" + name + "_" + std::to_string(::getpid()) + ".yaml"), text);
}

inline std::string file_text(const fs::path& f) {
  std::ifstream in(f);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

inline nlohmann::json read_json(const fs::path& f) {
  std::ifstream in(f);
  if (!in) {
    ADD_FAILURE() << "missing " << f;
    return nlohmann::json::object();
  }
  return nlohmann::json::parse(in);
}

/// A pid that exists (even as a zombie) answers kill(pid, 0).
inline bool pid_alive(pid_t pid) { return pid > 0 && (::kill(pid, 0) == 0 || errno != ESRCH); }

/// Waits until every file exists; false on timeout.
inline bool wait_files(const std::vector<fs::path>& files, milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    bool all = true;
    for (const auto& f : files) all = all && fs::exists(f);
    if (all) return true;
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(milliseconds(10));
  }
}

// ---- a plant and n agents as real processes -------------------------------------

/// ARGS[0] with the rest as its arguments, stderr to LOG, stdout to /dev/null; -1 on failure.
inline pid_t spawn(const std::vector<std::string>& args, const fs::path& log) {
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 2, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  return rc == 0 ? pid : -1;
}

struct Child {
  pid_t pid = -1;
  int status = -1;  // exit code once reaped; -1 running, -2 killed by a signal
};

/// A plant and n agents on `scenario` in TMP/cefc_<name>_<pid> (logs in its logs/);
/// SIGKILLs whatever it started that is still alive when it goes out of scope (only
/// its own pids), so no process outlives a failing test. The directory is removed
/// when the test passed.
class ProcessRun {
 public:
  ProcessRun(const std::string& name, const fs::path& scenario, int n, int domain,
             const std::vector<std::string>& sets, const std::string& mode = "lockstep")
      : dir_(fs::temp_directory_path() / ("cefc_" + name + "_" + std::to_string(::getpid()))) {
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "logs");
    std::vector<std::string> common{"--scenario", scenario.string(), "--out", dir_.string(),
                                    "--domain", std::to_string(domain), "--ready-dir",
                                    (dir_ / "ready").string(), "--mode", mode};
    for (const auto& s : sets) {
      common.push_back("--set");
      common.push_back(s);
    }
    std::vector<std::string> plant{kPlant};
    plant.insert(plant.end(), common.begin(), common.end());
    plant.insert(plant.end(), {"--start-timeout-ms", "20000"});
    children_.push_back({spawn(plant, dir_ / "logs" / "plant.log")});
    for (int i = 1; i <= n; ++i) {
      std::vector<std::string> agent{kAgent, "--id", std::to_string(i)};
      agent.insert(agent.end(), common.begin(), common.end());
      children_.push_back({spawn(agent, dir_ / "logs" / ("agent_" + std::to_string(i) + ".log"))});
    }
  }
  ProcessRun(const ProcessRun&) = delete;
  ProcessRun& operator=(const ProcessRun&) = delete;
  ~ProcessRun() {
    for (auto& c : children_) {
      if (c.pid > 0 && c.status == -1) {
        ::kill(c.pid, SIGKILL);
        ::waitpid(c.pid, nullptr, 0);
      }
    }
    if (!::testing::Test::HasFailure()) fs::remove_all(dir_);
  }
  /// Reaps every child within timeout; true if all exited.
  bool wait_all(milliseconds timeout) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    for (;;) {
      bool all = true;
      for (auto& c : children_) {
        if (c.pid <= 0 || c.status != -1) continue;
        int st = 0;
        if (::waitpid(c.pid, &st, WNOHANG) == c.pid) {
          c.status = WIFEXITED(st) ? WEXITSTATUS(st) : -2;
        } else {
          all = false;
        }
      }
      if (all) return true;
      if (std::chrono::steady_clock::now() > end) return false;
      std::this_thread::sleep_for(milliseconds(5));
    }
  }
  /// Reaps every child within timeout; true if all exited with 0.
  bool wait_all_ok(milliseconds timeout) {
    if (!wait_all(timeout)) return false;
    return std::all_of(children_.begin(), children_.end(),
                       [](const Child& c) { return c.pid > 0 && c.status == 0; });
  }
  void signal_all(int sig) {
    for (auto& c : children_) {
      if (c.pid > 0 && c.status == -1) ::kill(c.pid, sig);
    }
  }
  bool exists(const std::string& rel) const { return fs::exists(dir_ / rel); }
  const std::vector<Child>& children() const { return children_; }
  const fs::path& dir() const { return dir_; }
  nlohmann::json agent_json(int i) const {
    return nlohmann::json::parse(std::ifstream(dir_ / ("agent_" + std::to_string(i) + ".json")));
  }
  /// Every log, each after a "--- name" line.
  std::string logs() const {
    std::string s;
    for (const auto& e : fs::directory_iterator(dir_ / "logs")) {
      s += "--- " + e.path().filename().string() + "\n" + file_text(e.path());
    }
    return s;
  }

 private:
  fs::path dir_;
  std::vector<Child> children_;
};

// ---- rows: the simulator's, the processes', and their comparison ----------------

using RowKey = std::pair<std::int64_t, int>;  // (step, robot)
using Rows = std::map<RowKey, io::TrajectoryRow>;

/// Collects the simulator's rows in its order (robot 0..n per step).
class RowSink : public sim::StepSink {
 public:
  void on_step(const sim::StepView& s) override {
    for (int i = 0; i <= s.n; ++i) {
      io::TrajectoryRow r;
      r.t = s.t;
      r.robot = i;
      r.pose = s.poses[i];
      r.v = s.v_applied[i];
      r.e = s.law[i].e;
      r.E = s.law[i].E;
      r.q = s.law[i].q;
      r.V = s.law[i].V;
      rows.push_back(r);
    }
  }
  std::vector<io::TrajectoryRow> rows;
};

/// ROWS keyed by (step, robot); a later row with the same key wins.
inline Rows by_step(const std::vector<io::TrajectoryRow>& rows, double dt) {
  Rows out;
  for (const auto& r : rows) out[{std::llround(r.t / dt), r.robot}] = r;
  return out;
}

/// robot_0.csv .. robot_n.csv of DIR merged by (step, robot), as `cefc run` does.
inline Rows read_rows(const fs::path& dir, int n, double dt) {
  Rows rows;
  for (int i = 0; i <= n; ++i) {
    for (const auto& r : io::read_trajectory_csv(dir / ("robot_" + std::to_string(i) + ".csv"))) {
      rows[{std::llround(r.t / dt), r.robot}] = r;
    }
  }
  return rows;
}

inline std::uint64_t bits(double x) { return std::bit_cast<std::uint64_t>(x); }

/// A row's 11 numbers: t, x, y, theta, v, e, E, q.
inline std::vector<double> columns(const io::TrajectoryRow& r) {
  return {r.t, r.pose.x, r.pose.y, r.pose.theta, r.v.x(), r.v.y(),
          r.e.x(), r.e.y(), r.E.x(), r.E.y(), r.q, r.V};
}

/// Fails (fatally) at the first column of A and B that differs in any bit.
inline void expect_same_bits(const io::TrajectoryRow& a, const io::TrajectoryRow& b) {
  const auto da = columns(a), db = columns(b);
  for (std::size_t c = 0; c < da.size(); ++c) {
    ASSERT_EQ(bits(da[c]), bits(db[c]))
        << "robot " << a.robot << " t " << a.t << " column " << c << ": " << da[c] << " vs "
        << db[c];
  }
}

/// Rows (step, robot) of A missing from B or whose columns differ in any bit; the
/// first one described in *first.
inline std::int64_t count_differing(const Rows& a, const Rows& b, std::string* first) {
  std::int64_t n = 0;
  for (const auto& [key, ra] : a) {
    const auto it = b.find(key);
    if (it == b.end()) {
      if (n++ == 0 && first) *first = "row missing";
      continue;
    }
    const auto ca = columns(ra), cb = columns(it->second);
    for (std::size_t c = 0; c < ca.size(); ++c) {
      if (bits(ca[c]) != bits(cb[c])) {
        if (n == 0 && first) {
          std::ostringstream os;
          os.precision(17);
          os << "step " << key.first << " robot " << key.second << " column " << c << ": "
             << ca[c] << " vs " << cb[c];
          *first = os.str();
        }
        ++n;
        break;
      }
    }
  }
  return n;
}

/// Largest |a - b| over every column of two trajectories (rows must pair up).
inline double max_abs_difference(const std::vector<io::TrajectoryRow>& a,
                                 const std::vector<io::TrajectoryRow>& b) {
  EXPECT_EQ(a.size(), b.size());
  double d = 0.0;
  const size_t m = std::min(a.size(), b.size());
  for (size_t r = 0; r < m; ++r) {
    EXPECT_EQ(a[r].robot, b[r].robot) << "row " << r;
    const auto ca = columns(a[r]), cb = columns(b[r]);
    for (size_t c = 0; c < ca.size(); ++c) {
      const double e = std::abs(ca[c] - cb[c]);
      d = (e > d || std::isnan(e)) ? e : d;
    }
  }
  return d;
}

/// True when every number of every row is finite.
inline bool rows_finite(const std::vector<io::TrajectoryRow>& rows) {
  for (const auto& r : rows) {
    const double s = r.t + r.pose.x + r.pose.y + r.pose.theta + r.v.sum() + r.e.sum() + r.E.sum() + r.q;
    if (!std::isfinite(s)) return false;
  }
  return true;
}

}  // namespace cefc::it
