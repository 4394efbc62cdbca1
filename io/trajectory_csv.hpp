// trajectory.csv: one row per robot per recorded step, robot 0 included, rows by step
// then robot. Columns (SI units, world frame):
//
//   t       step time t_k [s]
//   robot   robot index i (0 = the reference)
//   x,y,theta   pose p_i(k) [m, m, rad]
//   vx,vy   velocity applied at step k, after saturation [m/s]
//   ex,ey   position error e_i(k), eq. (7) [m]          (0 for robot 0)
//   Ex,Ey   coupled error E_i(k), eq. (9)/(11) [m]      (0 for robot 0)
//   q       coupling ratio q_i(k) [-]                    (0 for robot 0, the tail, baseline)
//   V       the robot's own term of V, eq. (14): 0.5/(1+q_i)|E_i|^2 [m^2], as its law
//           computed it (core::LawOutput::V; 0 for robot 0)
//
// Doubles are written in the shortest form that reads back (strtod) to the same bits.
#pragma once

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "core/laws.hpp"
#include "core/types.hpp"

namespace cefc::io {

/// Buffered writer of trajectory.csv. Not thread-safe.
class TrajectoryCsvWriter {
 public:
  static constexpr const char* kHeader = "t,robot,x,y,theta,vx,vy,ex,ey,Ex,Ey,q,V";

  /// Creates (truncates) `file` and writes the header. Throws std::runtime_error when
  /// the file cannot be opened.
  explicit TrajectoryCsvWriter(const std::filesystem::path& file);
  /// Flushes; errors at this point are swallowed (call flush() to see them).
  ~TrajectoryCsvWriter();
  TrajectoryCsvWriter(const TrajectoryCsvWriter&) = delete;
  TrajectoryCsvWriter& operator=(const TrajectoryCsvWriter&) = delete;

  /// Appends one row: time [s], robot index, pose, applied velocity, the law's output.
  void write_row(double t, int robot, const core::Pose2& pose, const core::Vec2& v_applied,
                 const core::LawOutput& law);
  /// Writes the buffer to the file and flushes it. Throws std::runtime_error on a
  /// write error (e.g. a full disk).
  void flush();

  std::int64_t rows() const { return rows_; }
  const std::filesystem::path& path() const { return path_; }

 private:
  void put(double v);

  std::filesystem::path path_;
  std::FILE* file_ = nullptr;
  std::string buf_;
  std::int64_t rows_ = 0;
};

/// One parsed row of trajectory.csv.
struct TrajectoryRow {
  double t = 0.0;
  int robot = 0;
  core::Pose2 pose;
  core::Vec2 v = core::Vec2::Zero();
  core::Vec2 e = core::Vec2::Zero();
  core::Vec2 E = core::Vec2::Zero();
  double q = 0.0;
  double V = 0.0;  ///< the law's own V_i term [m^2]
};

/// Reads a trajectory.csv back (exact doubles). Throws std::runtime_error naming the
/// line when the file is missing, the header differs or a row is malformed.
/// `torn_tail`: the file's writer was killed, so a last line without its newline is a
/// row cut short and is dropped (not an error).
enum class TornTail : bool { kError, kDrop };
std::vector<TrajectoryRow> read_trajectory_csv(const std::filesystem::path& file, TornTail torn_tail = TornTail::kError);
/// The same, one row at a time in file order (no copy of the whole file in memory).
void for_each_trajectory_row(const std::filesystem::path& file, const std::function<void(const TrajectoryRow&)>& each,
                             TornTail torn_tail = TornTail::kError);

}  // namespace cefc::io
