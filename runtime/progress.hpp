// The one progress bar of the cefc front end (`cefc run`, `cefc study`), on stderr:
//
//   [##########..............................]  25%  <text>
//
// On a terminal it redraws one line (\r) at most every 0.2 s; elsewhere (a log file) it
// prints a whole line at most every 5 s, or nothing when `lines_if_not_tty` is false.
// The caller formats `text` (simulated time, runs done, ETA, ...).
#pragma once

#include <chrono>
#include <string>

namespace cefc::runtime {

class ProgressBar {
 public:
  /// enabled: false = print nothing at all.
  explicit ProgressBar(bool enabled, bool lines_if_not_tty = true);
  /// fraction in [0, 1] (clamped; NaN shows 0); force: draw now, ignoring the throttle.
  void show(double fraction, const std::string& text, bool force = false);
  /// Ends the terminal line if one was drawn.
  void done();

 private:
  bool on_, tty_;
  bool shown_ = false;
  std::chrono::steady_clock::time_point last_{};
};

/// "1m05s", "2h03m": a duration [s] for progress text.
std::string hms(double seconds);

}  // namespace cefc::runtime
