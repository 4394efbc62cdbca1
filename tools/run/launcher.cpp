#include "tools/run/launcher.hpp"

#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <stdexcept>
#include <thread>

#include "dds/config.hpp"
#include "runtime/format.hpp"
#include "runtime/progress.hpp"
#include "runtime/stop_signal.hpp"

namespace cefc::tools::run {

namespace fs = std::filesystem;
using std::chrono::milliseconds;

namespace {

// Domains cefc run picks by itself: below the ephemeral port range and away from the
// tests' ids (integration 91-199, idl unit tests 215-229).
constexpr int kAutoDomainFirst = 20;
constexpr int kAutoDomainCount = 70;

// A domain's first unicast discovery port (participant index 0) is free on 127.0.0.1:
// no other run on this host uses the domain yet.
bool domain_port_free(int domain) {
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  if (fd < 0) return true;
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = htons(static_cast<std::uint16_t>(7400 + 250 * domain + 10));
  const bool ok = ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0;
  ::close(fd);
  return ok;
}

}  // namespace

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

std::string fmt(double v, int precision) { return runtime::format_g(v, precision); }

int pick_domain(int requested) {
  if (requested >= 0) {
    if (requested > dds::kMaxDomainId) {
      throw std::invalid_argument("--domain = " + std::to_string(requested) + " (allowed: 0.." +
                                  std::to_string(dds::kMaxDomainId) + ")");
    }
    return requested;
  }
  const int start = static_cast<int>(::getpid() % kAutoDomainCount);
  for (int j = 0; j < kAutoDomainCount; ++j) {
    const int d = kAutoDomainFirst + (start + j) % kAutoDomainCount;
    if (domain_port_free(d)) return d;
  }
  return kAutoDomainFirst + start;
}

// The executables live next to cefc when installed, or in the build tree's agent/ and
// plant/ beside tools/. CEFC_AGENT / CEFC_PLANT override.
fs::path find_executable(const std::string& name, const std::string& subdir, const char* env) {
  std::vector<fs::path> candidates;
  if (const char* e = std::getenv(env); e != nullptr && *e != '\0') candidates.emplace_back(e);
  const fs::path self = runtime::self_exe_dir();
  if (!self.empty()) {
    candidates.push_back(self / name);
    candidates.push_back(self / ".." / subdir / name);
    candidates.push_back(self / ".." / "bin" / name);
  }
  std::string tried;
  for (const auto& c : candidates) {
    std::error_code ec;
    if (fs::is_regular_file(c, ec) && ::access(c.c_str(), X_OK) == 0) {
      return fs::weakly_canonical(c, ec);
    }
    tried += (tried.empty() ? "" : ", ") + c.lexically_normal().string();
  }
  throw std::runtime_error(name + " not found (looked in: " + tried + "; set " + env +
                           " or build the target " + name + ")");
}



Supervision supervision_from_string(const std::string& s) {
  if (s == "abort") return Supervision::kAbort;
  if (s == "restart") return Supervision::kRestart;
  throw std::invalid_argument("--supervise = \"" + s + "\" (allowed: abort, restart)");
}

const char* to_string(Supervision s) { return s == Supervision::kRestart ? "restart" : "abort"; }

size_t Launcher::spawn(const std::string& name, const std::vector<std::string>& argv, const fs::path& log,
                       bool restartable) {
  const size_t i = sup_.spawn(name, argv, log);
  restartable_.resize(i + 1, false);
  restartable_[i] = restartable;
  return i;
}

std::map<std::string, int> Launcher::restarts() const {
  std::map<std::string, int> r;
  for (const auto& c : sup_.children()) {
    if (!c.earlier.empty()) r[c.name] = static_cast<int>(c.earlier.size());
  }
  return r;
}

bool Launcher::restart_later(size_t i, std::string& why_not) {
  const runtime::Child& ch = sup_.child(i);
  if (o_.supervision != Supervision::kRestart || i >= restartable_.size() || !restartable_[i]) return false;
  if (static_cast<int>(ch.earlier.size()) >= o_.max_restarts) {
    why_not = " (restarted " + std::to_string(ch.earlier.size()) + " times already: the limit)";
    return false;
  }
  const auto now = Clock::now();
  auto [it, fresh] = dead_since_.try_emplace(i, now);
  if (fresh) {
    std::fprintf(stderr, "cefc run: %s ended (%s) while the plant runs; restarting it in %s s (supervise: restart)\n",
                 ch.name.c_str(), ch.exit->describe().c_str(), fmt(o_.restart_delay_s).c_str());
  }
  if (std::chrono::duration<double>(now - it->second).count() < o_.restart_delay_s) return true;
  dead_since_.erase(it);
  const int k = static_cast<int>(ch.earlier.size()) + 1;
  sup_.respawn(i, "restart " + std::to_string(k) + " by cefc run after " + ch.exit->describe());
  std::fprintf(stderr, "cefc run: %s restarted (restart %d of at most %d, pid %d)\n", sup_.child(i).name.c_str(), k,
               o_.max_restarts, static_cast<int>(sup_.child(i).pid));
  if (!pids_file_.empty()) write_pids(pids_file_);
  return true;
}

void Launcher::spawn_ready_waiter(const std::vector<std::string>& argv, const fs::path& log) {
  waiter_.spawn("wait_ready", argv, log);
}

void Launcher::watch(runtime::ProcessSupervisor& sup, std::string what, fs::path log) {
  helper_ = &sup;
  helper_what_ = std::move(what);
  helper_log_ = std::move(log);
}

void Launcher::write_pids(const fs::path& file) {
  pids_file_ = file;
  std::ofstream pids(file);
  for (const auto& c : sup_.children()) pids << c.name << ' ' << c.pid << '\n';
  for (const auto& c : waiter_.children()) pids << c.name << ' ' << c.pid << '\n';
  if (helper_ != nullptr) {
    for (const auto& c : helper_->children()) pids << c.name << ' ' << c.pid << '\n';
  }
}

void Launcher::check(bool plant_may_end, LaunchOutcome& r) {
  sup_.poll();
  for (size_t i = 0; i < sup_.children().size(); ++i) {
    const runtime::Child& ch = sup_.child(i);
    if (ch.running() || ch.signalled_by_us) continue;
    // Once the plant may end, a clean exit is a normal end (the run is over).
    if (plant_may_end && ch.exit->ok()) continue;
    std::string why;
    if (plant_may_end && i != kPlant && sup_.child(kPlant).running() && restart_later(i, why)) continue;
    if (!r.failed) {
      r.failed = true;
      r.error = ch.name + " ended early (" + ch.exit->describe() + ")" + why + "; its log " + ch.log.string() +
                " ends with:\n" + runtime::log_tail(ch.log, 8);
    }
  }
  if (helper_ != nullptr) {
    helper_->poll();
    if (!helper_->child(0).running() && !r.failed) {
      r.failed = true;
      r.error = helper_what_ + " ended early (" + helper_->child(0).exit->describe() + "); its log ends with:\n" +
                runtime::log_tail(helper_log_, 8);
    }
  }
}

LaunchOutcome Launcher::run(const std::function<double(double)>& sim_time) {
  LaunchOutcome r;
  // Stage 1: the ready waiter exits 0 once the plant and every agent announced.
  const auto t_start = Clock::now();
  for (;;) {
    if (runtime::stop_requested()) {
      r.interrupted = true;
      break;
    }
    // The plant steps only after every agent announced readiness, and an agent exits 0
    // only at the plant's stop tick (or our SIGTERM): a process that already ended
    // cleanly (a short run, or a waiter slower than the run) means the run was ready.
    sup_.poll();
    const bool one_ended_cleanly = std::any_of(sup_.children().begin(), sup_.children().end(), [](const runtime::Child& c) {
      return !c.running() && !c.signalled_by_us && c.exit && c.exit->ok();
    });
    if (one_ended_cleanly) {
      r.ready_s = seconds_since(t_start);
      break;
    }
    check(false, r);
    if (r.failed) break;
    waiter_.poll();
    if (!waiter_.children().empty() && !waiter_.child(0).running()) {
      const runtime::Child& w = waiter_.child(0);
      if (w.exit->ok()) {
        r.ready_s = seconds_since(t_start);
        break;
      }
      r.failed = true;
      r.error = "the processes did not all announce readiness within " + fmt(o_.start_timeout_s) +
                " s (cefc wait-ready " + w.exit->describe() + "; see " + w.log.parent_path().string() +
                "/agent_<i>.log and plant.log):\n" + runtime::log_tail(w.log, 4);
      break;
    }
    if (seconds_since(t_start) > o_.start_timeout_s + 5.0) {  // the waiter has its own timeout
      r.failed = true;
      r.error = "cefc wait-ready did not end within " + fmt(o_.start_timeout_s + 5.0) + " s";
      break;
    }
    std::this_thread::sleep_for(milliseconds(10));
  }
  waiter_.stop_all(milliseconds(1000));

  // Stage 2: until the plant ends.
  const auto t_run = Clock::now();
  runtime::ProgressBar bar(o_.progress, /*lines_if_not_tty=*/false);
  auto show = [&](bool force) {
    const double t = sim_time(seconds_since(t_run));
    bar.show(o_.total_s > 0 ? t / o_.total_s : 0.0, "t = " + fmt(t, 4) + " / " + fmt(o_.total_s, 4) + " s", force);
  };
  if (!r.failed && !r.interrupted) {
    show(true);  // the bar starts with the run, at the plant's t (0 in lockstep)
    for (;;) {
      if (runtime::stop_requested()) {
        r.interrupted = true;
        break;
      }
      check(true, r);
      if (r.failed) break;
      const runtime::Child& plant = sup_.child(kPlant);
      if (!plant.running()) {
        if (!plant.exit->ok()) {
          r.failed = true;
          r.error = "plant failed (" + plant.exit->describe() + "); its log ends with:\n" +
                    runtime::log_tail(plant.log, 8);
        }
        break;
      }
      if (o_.timeout_s > 0 && seconds_since(o_.t0) > o_.timeout_s) {
        r.failed = true;
        r.error = "run timed out after " + fmt(o_.timeout_s) + " s (--timeout)";
        break;
      }
      show(false);
      std::this_thread::sleep_for(milliseconds(10));
    }
    if (!r.failed && !r.interrupted) show(true);
  }
  bar.done();
  r.run_s = seconds_since(t_run);
  return r;
}

void Launcher::stop() {
  // The plant first, so no agent waits on a step that will not come while we stop it.
  const auto grace = milliseconds(static_cast<long>(o_.stop_grace_s * 1000.0));
  if (!sup_.children().empty() && sup_.child(kPlant).running()) sup_.stop(kPlant, grace);
  sup_.stop_all(grace);
  waiter_.stop_all(milliseconds(1000));
}

}  // namespace cefc::tools::run
