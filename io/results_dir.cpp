#include "io/results_dir.hpp"

#include <unistd.h>

#include <cstdio>
#include <stdexcept>
#include <string>

namespace cefc::io {

namespace fs = std::filesystem;

namespace {
std::string gb(double bytes) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g GB", bytes / 1e9);
  return buf;
}

// `out` contains the current directory (renaming it would pull the ground away).
bool holds_cwd(const fs::path& out) {
  std::error_code ec;
  const fs::path cwd = fs::weakly_canonical(fs::current_path(ec), ec);
  const fs::path o = fs::weakly_canonical(out, ec);
  if (ec) return false;
  auto c = cwd.begin();
  for (auto p = o.begin(); p != o.end(); ++p, ++c) {
    if (c == cwd.end() || *p != *c) return false;
  }
  return true;
}
// <parent>/.<name>.previous-<pid> (appended piecewise: GCC 12's -Wrestrict misfires on
// "." + std::string).
fs::path previous_path(const fs::path& out) {
  std::string name = ".";
  name += out.filename().string();
  name += ".previous-";
  name += std::to_string(::getpid());
  return out.parent_path() / name;
}

// What every cefc run writes first (cefc run: scenario.yaml; cefc sim: trajectory.csv).
bool is_results_dir(const fs::path& dir) {
  std::error_code ec;
  for (const char* f : {"summary.json", "trajectory.csv", "scenario.yaml"}) {
    if (fs::exists(dir / f, ec)) return true;
  }
  return false;
}
}  // namespace

void check_output_size(double recorded_steps, int n, bool force) {
  const double bytes = recorded_steps * static_cast<double>(n + 1) * kTrajectoryRowBytes;
  if (force || !(bytes > kMaxTrajectoryBytes)) return;
  throw std::invalid_argument("record.every / time.duration: the trajectory would be about " + gb(bytes) + " (" +
                              std::to_string(static_cast<long long>(recorded_steps)) + " recorded steps x " +
                              std::to_string(n + 1) + " robots; allowed up to " + gb(kMaxTrajectoryBytes) +
                              "); record fewer steps (record.every) or pass --force");
}

ResultsDir::ResultsDir(const fs::path& out) : out_(fs::absolute(out).lexically_normal()) {
  if (out_.filename().empty()) out_ = out_.parent_path();  // "dir/" -> "dir"
  std::error_code ec;
  const auto st = fs::status(out_, ec);
  if (fs::exists(st)) {
    if (!fs::is_directory(st)) {
      throw std::invalid_argument("--out = " + out_.string() + ": exists and is not a directory");
    }
    if (holds_cwd(out_)) {
      throw std::invalid_argument("--out = " + out_.string() +
                                  ": is the current directory or one of its parents (results replace "
                                  "the whole directory; choose a new one)");
    }
    if (!fs::is_empty(out_, ec) && !is_results_dir(out_)) {
      throw std::invalid_argument("--out = " + out_.string() +
                                  ": exists, is not empty and holds none of summary.json, trajectory.csv, "
                                  "scenario.yaml (not a results directory; results replace the whole "
                                  "directory, choose a new one)");
    }
    if (!fs::is_empty(out_, ec)) {
      previous_ = previous_path(out_);
      fs::remove_all(previous_, ec);
      fs::rename(out_, previous_, ec);
      if (ec) throw std::runtime_error("cannot move the previous " + out_.string() + " aside: " + ec.message());
    }
  }
  fs::create_directories(out_, ec);
  if (ec) throw std::runtime_error("cannot create " + out_.string() + ": " + ec.message());
}

ResultsDir::~ResultsDir() {
  if (committed_) return;
  std::error_code ec;
  fs::remove_all(out_, ec);
  if (!previous_.empty()) fs::rename(previous_, out_, ec);
}

void ResultsDir::commit() {
  committed_ = true;
  std::error_code ec;
  if (!previous_.empty()) fs::remove_all(previous_, ec);
}

}  // namespace cefc::io
