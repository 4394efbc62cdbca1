// A results directory written whole or not at all, and the size guard on its trajectory.
//
// ResultsDir(out): an existing `out` (a previous run) is first renamed aside to
// <parent>/.<name>.previous-<pid>; the run then writes into a fresh, empty `out` (so
// its files can be watched while it runs: logs/, pids.txt, robot_<i>.csv). commit()
// removes the previous run; a run that throws before commit() (disk full, ...) has its
// partial `out` removed and the previous run renamed back. So `out` holds the old run
// or the new one, never a mix of both. Errors: std::invalid_argument when `out`
// exists and is not a results directory (a file, a non-empty directory with none of
// summary.json, trajectory.csv, scenario.yaml, the current directory or one of its parents); std::runtime_error on
// I/O errors.
//
// check_output_size: the trajectory's size is estimated before any work as
// rows * kTrajectoryRowBytes (rows = recorded steps * (n + 1)); above
// kMaxTrajectoryBytes (4 GB) the run is refused (std::invalid_argument naming
// record.every, time.duration and the estimate) unless `force` (--force).
#pragma once

#include <cstdint>
#include <filesystem>

namespace cefc::io {

inline constexpr double kTrajectoryRowBytes = 200.0;  ///< upper estimate of one CSV row [B]
inline constexpr double kMaxTrajectoryBytes = 4e9;    ///< refused above this without --force [B]

/// Throws std::invalid_argument when recorded_steps * (n + 1) rows exceed
/// kMaxTrajectoryBytes and !force.
void check_output_size(double recorded_steps, int n, bool force);

class ResultsDir {
 public:
  /// Checks `out` (see above), moves a previous run aside and creates `out`.
  explicit ResultsDir(const std::filesystem::path& out);
  ~ResultsDir();
  ResultsDir(const ResultsDir&) = delete;
  ResultsDir& operator=(const ResultsDir&) = delete;

  /// Where the run writes and the results stay (absolute).
  const std::filesystem::path& path() const { return out_; }
  /// The results are complete: the previous run is removed.
  void commit();

 private:
  std::filesystem::path out_, previous_;
  bool committed_ = false;
};

}  // namespace cefc::io
