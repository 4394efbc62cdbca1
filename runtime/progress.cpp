#include "runtime/progress.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace cefc::runtime {

ProgressBar::ProgressBar(bool enabled, bool lines_if_not_tty)
    : on_(enabled), tty_(::isatty(STDERR_FILENO) != 0) {
  if (!tty_ && !lines_if_not_tty) on_ = false;
}

void ProgressBar::show(double fraction, const std::string& text, bool force) {
  if (!on_) return;
  const auto now = std::chrono::steady_clock::now();
  const double since = std::chrono::duration<double>(now - last_).count();
  if (!force && shown_ && since < (tty_ ? 0.2 : 5.0)) return;
  last_ = now;
  const double f = std::isfinite(fraction) ? std::clamp(fraction, 0.0, 1.0) : 0.0;
  constexpr int kWidth = 40;
  const int fill = static_cast<int>(f * kWidth);
  std::string bar(static_cast<size_t>(fill), '#');
  bar.resize(kWidth, '.');
  std::fprintf(stderr, "%s[%s] %3.0f%%  %s%s", tty_ ? "\r" : "", bar.c_str(), 100.0 * f, text.c_str(),
               tty_ ? "\033[K" : "\n");
  std::fflush(stderr);
  shown_ = true;
}

void ProgressBar::done() {
  if (on_ && tty_ && shown_) std::fprintf(stderr, "\n");
  shown_ = false;
}

std::string hms(double s) {
  const long t = static_cast<long>(s + 0.5);
  char buf[32];
  if (t >= 3600) {
    std::snprintf(buf, sizeof buf, "%ldh%02ldm", t / 3600, (t / 60) % 60);
  } else {
    std::snprintf(buf, sizeof buf, "%ldm%02lds", t / 60, t % 60);
  }
  return buf;
}

}  // namespace cefc::runtime
