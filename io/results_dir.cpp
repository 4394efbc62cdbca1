#include "io/results_dir.hpp"

#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <system_error>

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
// <parent>/.<name>.<what>-<pid> (appended piecewise: GCC 12's -Wrestrict misfires on
// "." + std::string).
fs::path beside(const fs::path& out, const char* what, pid_t pid) {
  std::string name = ".";
  name += out.filename().string();
  name += '.';
  name += what;
  name += '-';
  name += std::to_string(pid);
  return out.parent_path() / name;
}

// ".<name>.partial-": the temporary directories' prefix (piecewise, as above).
std::string partial_prefix(const fs::path& out) {
  std::string p = ".";
  p += out.filename().string();
  p += ".partial-";
  return p;
}

// Temporary directories of earlier runs into `out` whose process is gone (killed -9).
void remove_stale_partials(const fs::path& out) {
  std::error_code ec;
  const std::string prefix = partial_prefix(out);
  for (const auto& e : fs::directory_iterator(out.parent_path(), ec)) {
    const std::string name = e.path().filename().string();
    if (name.rfind(prefix, 0) != 0) continue;
    // Any suffix is a file name, not ours to trust: only digits name a process, and
    // digits beyond pid_t's range name none (stale: no process can hold it).
    const std::string pid = name.substr(prefix.size());
    if (pid.empty() || pid.find_first_not_of("0123456789") != std::string::npos) continue;
    pid_t p = 0;
    const auto [end, err] = std::from_chars(pid.data(), pid.data() + pid.size(), p);
    const bool may_run = err == std::errc() && end == pid.data() + pid.size() && p > 0;
    if (may_run && (p == ::getpid() || ::kill(p, 0) == 0 || errno == EPERM)) continue;  // still running
    std::error_code rm;
    fs::remove_all(e.path(), rm);
  }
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
  const auto lst = fs::symlink_status(out_, ec);
  if (fs::is_symlink(lst)) {
    // A link from a run that was killed before its commit: ours to replace, if it
    // points at one of our temporary directories (else the user's: refuse).
    fs::path target = fs::read_symlink(out_, ec);
    if (target.is_relative()) target = out_.parent_path() / target;
    const std::string prefix = partial_prefix(out_);
    if (ec || target.parent_path() != out_.parent_path() || target.filename().string().rfind(prefix, 0) != 0) {
      throw std::invalid_argument("--out = " + out_.string() + ": is a symbolic link (results replace the whole "
                                  "directory; give the directory itself)");
    }
    fs::remove(out_, ec);
  }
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
  }
  fs::create_directories(out_.parent_path(), ec);
  if (ec) throw std::runtime_error("cannot create " + out_.parent_path().string() + ": " + ec.message());
  remove_stale_partials(out_);
  work_ = beside(out_, "partial", ::getpid());
  fs::remove_all(work_, ec);
  fs::create_directory(work_, ec);
  if (ec) throw std::runtime_error("cannot create " + work_.string() + ": " + ec.message());
  // An empty `out` (made by the caller) holds nothing to keep: it becomes the link too.
  if (fs::is_directory(out_, ec) && fs::is_empty(out_, ec)) fs::remove(out_, ec);
  if (!fs::exists(out_, ec)) {
    fs::create_directory_symlink(work_.filename(), out_, ec);  // relative: the directory may move
    linked_ = !ec;
  }
}

ResultsDir::~ResultsDir() {
  if (committed_) return;
  std::error_code ec;
  if (linked_) fs::remove(out_, ec);
  fs::remove_all(work_, ec);
}

void ResultsDir::commit() {
  std::error_code ec;
  const auto fail = [this](const std::string& what, const std::error_code& e) {
    throw std::runtime_error(what + " " + out_.string() + ": " + e.message());
  };
  if (fs::exists(fs::symlink_status(out_, ec))) {
    // `out` is our link or the previous run: swap it with work_ in one step and remove
    // what is then at work_. Without RENAME_EXCHANGE (a directory cannot be renamed onto
    // a link or a non-empty directory), move it aside first.
    if (::renameat2(AT_FDCWD, work_.c_str(), AT_FDCWD, out_.c_str(), RENAME_EXCHANGE) == 0) {
      fs::remove_all(work_, ec);  // a link goes as a link: its target is out_ now
    } else {
      const fs::path previous = beside(out_, "previous", ::getpid());
      fs::remove_all(previous, ec);
      fs::rename(out_, previous, ec);
      if (ec) fail("cannot move aside the previous", ec);
      fs::rename(work_, out_, ec);
      if (ec) {
        std::error_code back;
        fs::rename(previous, out_, back);
        fail("cannot rename " + work_.string() + " to", ec);
      }
      fs::remove_all(previous, ec);
    }
  } else {
    fs::rename(work_, out_, ec);
    if (ec) fail("cannot rename " + work_.string() + " to", ec);
  }
  committed_ = true;
}

}  // namespace cefc::io
