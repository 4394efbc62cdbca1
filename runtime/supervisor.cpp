#include "runtime/supervisor.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

extern char** environ;

namespace cefc::runtime {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

std::string ChildExit::describe() const {
  if (signal != 0) return "signal " + std::to_string(signal) + " (" + strsignal(signal) + ")";
  return "exit " + std::to_string(code);
}

ProcessSupervisor::~ProcessSupervisor() { stop_all(std::chrono::milliseconds(1000)); }

size_t ProcessSupervisor::spawn(const std::string& name, const std::vector<std::string>& argv,
                                const fs::path& log) {
  const pid_t pid = start(name, argv, log, /*truncate=*/true);
  Child c;
  c.name = name;
  c.argv = argv;
  c.log = log;
  c.pid = pid;
  children_.push_back(std::move(c));
  return children_.size() - 1;
}

void ProcessSupervisor::respawn(size_t i, const std::string& why) {
  Child& c = children_.at(i);
  if (c.running()) throw std::logic_error("respawn " + c.name + ": still running (pid " + std::to_string(c.pid) + ")");
  {
    std::ofstream log(c.log, std::ios::app);
    log << "--- " << why << " ---\n";
  }
  const pid_t pid = start(c.name, c.argv, c.log, /*truncate=*/false);
  if (c.exit) c.earlier.push_back(*c.exit);
  c.exit.reset();
  c.pid = pid;
  c.signalled_by_us = false;
}

pid_t ProcessSupervisor::start(const std::string& name, const std::vector<std::string>& argv, const fs::path& log,
                               bool truncate) {
  if (argv.empty()) throw std::invalid_argument("spawn " + name + ": empty argv");
  // Everything the child needs is prepared before fork: between fork and exec it calls
  // only async-signal-safe functions (this process may have threads).
  std::vector<char*> cargv;
  cargv.reserve(argv.size() + 1);
  for (const auto& a : argv) cargv.push_back(const_cast<char*>(a.c_str()));
  cargv.push_back(nullptr);
  const std::string log_path = log.string();
  const pid_t parent = ::getpid();
  int err_pipe[2];  // CLOEXEC: closed by a successful exec, else carries the errno
  if (::pipe2(err_pipe, O_CLOEXEC) != 0) {
    throw std::runtime_error("cannot start " + name + ": pipe: " + std::strerror(errno));
  }
  const pid_t pid = ::fork();
  if (pid < 0) {
    const int e = errno;
    ::close(err_pipe[0]);
    ::close(err_pipe[1]);
    throw std::runtime_error("cannot start " + name + " (" + argv[0] + "): fork: " + std::strerror(e));
  }
  if (pid == 0) {
    // The child dies with the thread that spawned it (kill -9 of `cefc run` included);
    // a parent already gone before prctl took effect is caught by getppid.
    int e = 0;
    if (::prctl(PR_SET_PDEATHSIG, SIGTERM) != 0 || ::getppid() != parent) e = ESRCH;
    // The children stay in our process group: a terminal's Ctrl-C reaches them too.
    struct sigaction dfl {};
    dfl.sa_handler = SIG_DFL;
    for (const int sig : {SIGINT, SIGTERM, SIGPIPE}) ::sigaction(sig, &dfl, nullptr);
    sigset_t none;
    sigemptyset(&none);
    ::sigprocmask(SIG_SETMASK, &none, nullptr);
    if (e == 0) {
      const int in = ::open("/dev/null", O_RDONLY);
      const int out = ::open(log_path.c_str(), O_WRONLY | O_CREAT | (truncate ? O_TRUNC : 0) | O_APPEND, 0644);
      if (in < 0 || out < 0 || ::dup2(in, 0) < 0 || ::dup2(out, 1) < 0 || ::dup2(out, 2) < 0) {
        e = errno;
      } else {
        if (in > 2) ::close(in);
        if (out > 2) ::close(out);
        ::execve(cargv[0], cargv.data(), environ);
        e = errno;
      }
    }
    [[maybe_unused]] const ssize_t w = ::write(err_pipe[1], &e, sizeof e);
    ::_exit(127);
  }
  ::close(err_pipe[1]);
  int child_errno = 0;
  ssize_t r = -1;
  do {
    r = ::read(err_pipe[0], &child_errno, sizeof child_errno);
  } while (r < 0 && errno == EINTR);
  ::close(err_pipe[0]);
  if (r == static_cast<ssize_t>(sizeof child_errno)) {
    int status = 0;
    while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
    throw std::runtime_error("cannot start " + name + " (" + argv[0] + "): " + std::strerror(child_errno));
  }
  return pid;
}

void ProcessSupervisor::reap(size_t i, int status) {
  ChildExit e;
  if (WIFEXITED(status)) e.code = WEXITSTATUS(status);
  if (WIFSIGNALED(status)) e.signal = WTERMSIG(status);
  children_[i].exit = e;
}

std::vector<size_t> ProcessSupervisor::poll() {
  std::vector<size_t> reaped;
  for (size_t i = 0; i < children_.size(); ++i) {
    if (!children_[i].running()) continue;
    int status = 0;
    const pid_t r = waitpid(children_[i].pid, &status, WNOHANG);
    if (r == children_[i].pid) {
      reap(i, status);
      reaped.push_back(i);
    } else if (r < 0 && errno == ECHILD) {  // not ours any more: never signal it again
      children_[i].exit = ChildExit{};
      reaped.push_back(i);
    }
  }
  return reaped;
}

void ProcessSupervisor::signal(size_t i, int sig) {
  poll();  // never signal a pid that has already been reaped
  if (!children_[i].running()) return;
  children_[i].signalled_by_us = true;
  ::kill(children_[i].pid, sig);
}

bool ProcessSupervisor::wait(size_t i, std::chrono::milliseconds timeout) {
  const auto deadline = Clock::now() + timeout;
  for (;;) {
    poll();
    if (!children_.at(i).running()) return true;
    if (Clock::now() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

void ProcessSupervisor::stop(size_t i, std::chrono::milliseconds grace) {
  signal(i, SIGTERM);
  if (wait(i, grace)) return;
  signal(i, SIGKILL);
  reap_blocking(i);
}

void ProcessSupervisor::reap_blocking(size_t i) {
  if (!children_[i].running()) return;
  int status = 0;
  pid_t r = -1;
  do {
    r = waitpid(children_[i].pid, &status, 0);
  } while (r < 0 && errno == EINTR);
  if (r == children_[i].pid) {
    reap(i, status);
  } else {
    children_[i].exit = ChildExit{};  // not ours any more: never signal it again
  }
}

void ProcessSupervisor::stop_all(std::chrono::milliseconds grace) {
  for (size_t i = 0; i < children_.size(); ++i) signal(i, SIGTERM);
  const auto deadline = Clock::now() + grace;
  while (any_running() && Clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    poll();
  }
  for (size_t i = 0; i < children_.size(); ++i) {
    if (!children_[i].running()) continue;
    signal(i, SIGKILL);
    reap_blocking(i);
  }
}

bool ProcessSupervisor::any_running() const {
  for (const auto& c : children_) {
    if (c.running()) return true;
  }
  return false;
}

ChildExit run_child(const std::string& name, const std::vector<std::string>& argv,
                    const fs::path& log) {
  ProcessSupervisor s;
  const size_t i = s.spawn(name, argv, log);
  while (!s.wait(i, std::chrono::hours(1))) {
  }
  return s.child(i).exit.value_or(ChildExit{});
}

fs::path self_exe_dir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (ec) return {};
  return exe.parent_path();
}

std::string log_tail(const fs::path& file, size_t max_lines) {
  std::ifstream in(file);
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) {
    lines.push_back(l);
    if (lines.size() > max_lines) lines.erase(lines.begin());
  }
  std::string s;
  for (const auto& l : lines) s += "    " + l + "\n";
  return s;
}

}  // namespace cefc::runtime
