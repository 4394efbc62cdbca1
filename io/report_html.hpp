// report.html: one self-contained page of a run (inline SVG and script, no network
// fetch: it works from a file and from any static web server):
//
//   - the chain moving over time (play, pause, a time slider, speed): every robot (robot
//     0, the reference, grey) with its path, the reference path (io::reference_path),
//     the formation links
//     p_{i-1} -- p_i and each follower's desired position p_i^d;
//   - the error plots: |e_i|(t) with the threshold and the formation time, V(t) on a log
//     axis floored at 1e-12 of its largest value; a cursor at the shown time;
//   - the summary: law, n, formation time, the lower bounds and the ratios, converged
//     and why (or why not).
//
// The page holds at most kMaxFrames steps of the trajectory (every k-th recorded step,
// the last one always); the plots use the same frames. URL fragment "#end" opens it at
// the last frame, "#t=SECONDS" at that time; it opens paused.
//
// World -> pixel map of the scene (an SVG of kSceneWidth x kSceneHeight px, y up): over
// the bounds of every robot's position in every row, s = min((W - 2m) / dx, (H - 2m) / dy)
// with the margin m = kSceneMargin and dx, dy at least 1 m; px = W/2 + s (x - xc),
// py = H/2 - s (y - yc) with (xc, yc) the bounds' centre. The SVG carries it as
// data-scale, data-ox (W/2 - s xc), data-oy (H/2 + s yc); each robot is a <circle>
// id="robot-<i>" with cx, cy its pixel position at the shown frame.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/scenario.hpp"
#include "io/run_mcap.hpp"
#include "io/trajectory_csv.hpp"

namespace cefc::io {

inline constexpr std::size_t kMaxFrames = 1500;
inline constexpr int kSceneWidth = 800;
inline constexpr int kSceneHeight = 520;
inline constexpr int kSceneMargin = 30;

/// The steps the page shows and the bounds of every row, built from trajectory.csv's
/// rows in file order.
class ReplayFrames {
 public:
  /// `expected_steps`: how many recorded steps the file should hold (sets the stride).
  ReplayFrames(int n, std::int64_t expected_steps);
  void add(const TrajectoryRow& row);
  /// The kept steps (each n + 1 rows), the last recorded step included.
  std::vector<std::vector<TrajectoryRow>> frames() const;
  double xmin = 0, xmax = 0, ymin = 0, ymax = 0;  ///< over every row
  std::int64_t steps = 0;                         ///< complete steps seen

 private:
  StepRows current_;
  std::int64_t stride_;
  std::vector<std::vector<TrajectoryRow>> kept_;
  std::vector<TrajectoryRow> last_;
  bool any_ = false;
};

/// The page's text from the frames, the scenario and summary.json's document.
std::string report_html(const ReplayFrames& frames, const core::Scenario& scenario, const nlohmann::json& summary);

/// DIR/report.html from DIR/trajectory.csv (read once, row by row). Returns the file.
/// Throws std::runtime_error on I/O errors.
std::filesystem::path write_report_html(const std::filesystem::path& dir, const core::Scenario& scenario,
                                        const nlohmann::json& summary);

/// Why the run converged or not, from summary.json: one sentence.
std::string converged_why(const nlohmann::json& summary, double threshold);

}  // namespace cefc::io
