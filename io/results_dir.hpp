// A results directory written whole or not at all, and the size guard on its trajectory.
//
// ResultsDir(out): the run writes into a fresh temporary directory beside `out`,
// <parent>/.<name>.partial-<pid> (path()), which commit() renames into `out` in one
// step (an existing `out`, a previous run, is swapped out atomically with
// renameat2(RENAME_EXCHANGE) where the filesystem has it, else renamed aside first, and
// then removed). So `out` holds the previous run or the new one, never a mix, whatever
// happens: a run that throws before commit() (disk full, ...) removes its temporary
// directory and leaves `out` as it was; a run killed with -9 leaves `out` as it was
// and its temporary directory, which the next ResultsDir for the same `out` removes
// (its pid no longer runs). While a first run (no `out` yet, or an empty one) runs, `out`
// is a symbolic link to the temporary directory, so its files can be watched there as
// they are written (logs/, logs/pids.txt, robot_<i>.csv); commit() replaces the link by
// the directory. An empty `out` is not kept: a failed first run removes the link (no
// `out` afterwards), and one killed with -9 leaves the link, dangling once the next
// ResultsDir removes its temporary directory (and replaces it). Errors: std::invalid_argument when `out` exists and is not a results
// directory (a file, a non-empty directory with none of summary.json, trajectory.csv,
// scenario.yaml, the current directory or one of its parents); std::runtime_error on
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
  /// Checks `out` (see above) and creates the temporary directory.
  explicit ResultsDir(const std::filesystem::path& out);
  ~ResultsDir();
  ResultsDir(const ResultsDir&) = delete;
  ResultsDir& operator=(const ResultsDir&) = delete;

  /// Where the run writes: the temporary directory (absolute).
  const std::filesystem::path& path() const { return work_; }
  /// Where the results are once committed (absolute).
  const std::filesystem::path& final_path() const { return out_; }
  /// The results are complete: the temporary directory becomes `out`; the previous run
  /// is removed. Throws std::runtime_error when the rename fails (`out` then unchanged).
  void commit();

 private:
  std::filesystem::path out_, work_;
  bool linked_ = false;  ///< `out` is our symbolic link to work_
  bool committed_ = false;
};

}  // namespace cefc::io
