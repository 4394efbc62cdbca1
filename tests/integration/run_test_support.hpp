// Helpers for the multi-process integration tests: temporary result directories,
// running cefc / cefc-agent / cefc-plant as children of the test (through the same
// ProcessSupervisor as `cefc run`, so only pids the test started are ever signalled),
// and the checks every test ends with (no process outlives the test).
#pragma once

#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "idl/config.hpp"
#include "io/trajectory_csv.hpp"
#include "tools/process.hpp"

namespace cefc::it {

namespace fs = std::filesystem;
using std::chrono::milliseconds;

inline const std::string kCefc = CEFC_IT_CEFC;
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
  ~TempDir() {
    if (!::testing::Test::HasFailure()) {
      std::error_code ec;
      fs::remove_all(path_, ec);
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

/// A pid that exists (even as a zombie) answers kill(pid, 0).
inline bool pid_alive(pid_t pid) { return pid > 0 && (::kill(pid, 0) == 0 || errno != ESRCH); }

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
inline void expect_all_gone(tools::ProcessSupervisor& sup) {
  sup.stop_all(milliseconds(2000));
  for (const auto& c : sup.children()) {
    EXPECT_FALSE(c.running()) << c.name;
    EXPECT_FALSE(pid_alive(c.pid)) << c.name << " (pid " << c.pid << ") outlived the test";
  }
}

/// Runs a command to its end (at most `timeout`); a child still running then is
/// killed and the test fails.
inline tools::ChildExit run_to_end(tools::ProcessSupervisor& sup, const std::string& name,
                                   const std::vector<std::string>& argv, const fs::path& log,
                                   milliseconds timeout) {
  const size_t i = sup.spawn(name, argv, log);
  if (!sup.wait(i, timeout)) {
    ADD_FAILURE() << name << " did not end within " << timeout.count() << " ms (log " << log << ")";
    sup.stop(i, milliseconds(3000));
  }
  return sup.child(i).exit.value_or(tools::ChildExit{});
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

/// Largest |a - b| over every column of two trajectories (rows must pair up).
inline double max_abs_difference(const std::vector<io::TrajectoryRow>& a,
                                 const std::vector<io::TrajectoryRow>& b) {
  EXPECT_EQ(a.size(), b.size());
  double d = 0.0;
  const size_t m = std::min(a.size(), b.size());
  auto upd = [&d](double x, double y) {
    const double e = std::abs(x - y);
    d = (e > d || std::isnan(e)) ? e : d;
  };
  for (size_t r = 0; r < m; ++r) {
    EXPECT_EQ(a[r].robot, b[r].robot) << "row " << r;
    upd(a[r].t, b[r].t);
    upd(a[r].pose.x, b[r].pose.x);
    upd(a[r].pose.y, b[r].pose.y);
    upd(a[r].pose.theta, b[r].pose.theta);
    for (int c = 0; c < 2; ++c) {
      upd(a[r].v[c], b[r].v[c]);
      upd(a[r].e[c], b[r].e[c]);
      upd(a[r].E[c], b[r].E[c]);
    }
    upd(a[r].q, b[r].q);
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

/// A Cyclone config for a test's own processes (loopback, unicast, its domain).
inline fs::path write_dds_config(const fs::path& dir, int domain, int participants) {
  dds::ConfigOptions o;
  o.domain_id = domain;
  o.participants = participants;
  const fs::path f = dir / "dds.xml";
  dds::write_config_file(f.string(), o);
  return f;
}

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

}  // namespace cefc::it
