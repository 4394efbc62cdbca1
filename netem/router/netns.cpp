#include "netem/router/netns.hpp"
#include "runtime/files.hpp"

#include <dirent.h>
#include <fcntl.h>
#include <linux/if.h>
#include <linux/if_tun.h>
#include <signal.h>
#include <spawn.h>
#include <sys/ioctl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <stdexcept>
#include <system_error>
#include <thread>

extern char** environ;

namespace cefc::netem::router {

int run_command(const std::vector<std::string>& argv, bool quiet) {
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
  if (quiet) posix_spawn_file_actions_addopen(&fa, 2, "/dev/null", O_WRONLY, 0);
  pid_t pid = 0;
  const int rc = posix_spawnp(&pid, args[0], &fa, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) return 127;
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  return 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
}

int open_tun(const std::string& name) {
  const int fd = ::open("/dev/net/tun", O_RDWR | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) throw std::system_error(errno, std::generic_category(), "open /dev/net/tun");
  ifreq ifr{};
  ifr.ifr_flags = IFF_TUN | IFF_NO_PI;
  std::strncpy(ifr.ifr_name, name.c_str(), IFNAMSIZ - 1);
  if (::ioctl(fd, TUNSETIFF, &ifr) < 0) {
    const int e = errno;
    ::close(fd);
    throw std::system_error(e, std::generic_category(), "TUNSETIFF " + name);
  }
  return fd;
}

std::vector<std::string> list_cefc_netns() {
  std::vector<std::string> out;
  DIR* d = ::opendir("/run/netns");
  if (!d) return out;
  while (dirent* e = ::readdir(d))
    if (is_cefc_netns_name(e->d_name)) out.emplace_back(e->d_name);
  ::closedir(d);
  std::sort(out.begin(), out.end());
  return out;
}

std::string state_path(const std::string& run) {
  return std::string(kStateDir) + "/" + run + ".json";
}

void write_state(const RunState& s) {
  ::mkdir(kStateDir, 0755);
  nlohmann::json j = {{"run", s.run},       {"pid", s.pid},       {"robots", s.robots},
                      {"mtu", s.mtu},       {"subnet", s.subnet}, {"status", s.status},
                      {"netns", s.netns},   {"tuns", s.tuns},     {"addresses", s.addresses}};
  const std::string path = state_path(s.run);
  runtime::write_file_atomic(path, j.dump(2) + "\n");
}

RunState read_state(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw std::runtime_error("cannot read " + path);
  try {
    const auto j = nlohmann::json::parse(f);
    RunState s;
    s.run = j.at("run").get<std::string>();
    s.pid = j.value("pid", 0);
    s.robots = j.value("robots", 0);
    s.mtu = j.value("mtu", 0);
    s.subnet = j.value("subnet", "");
    s.status = j.value("status", "");
    s.netns = j.value("netns", std::vector<std::string>{});
    s.tuns = j.value("tuns", std::vector<std::string>{});
    s.addresses = j.value("addresses", std::vector<std::string>{});
    return s;
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(path + ": " + e.what());
  }
}

namespace {

void must(const std::vector<std::string>& argv) {
  if (run_command(argv, false) != 0) {
    std::string cmd;
    for (const auto& a : argv) cmd += (cmd.empty() ? "" : " ") + a;
    throw std::runtime_error("failed: " + cmd);
  }
}

bool netns_exists(const std::string& name) {
  struct stat st {};
  return ::stat(("/run/netns/" + name).c_str(), &st) == 0;
}

void delete_netns(const std::string& name) {
  if (netns_exists(name)) run_command({"ip", "netns", "delete", name});
}

bool is_router_pid(int pid) {
  if (pid <= 0 || pid == ::getpid()) return false;
  std::ifstream f("/proc/" + std::to_string(pid) + "/comm");
  std::string comm;
  std::getline(f, comm);
  return comm == "cefc-netem";
}

}  // namespace

NetnsSetup::NetnsSetup(const Layout& layout, int mtu) : layout_(layout), mtu_(mtu) {
  if (mtu < 576 || mtu > 65535)
    throw std::invalid_argument("--mtu " + std::to_string(mtu) + ": expected 576..65535");
  for (int i = 0; i < layout_.robots; ++i)
    if (netns_exists(layout_.netns(i)))
      throw std::runtime_error("namespace " + layout_.netns(i) +
                               " exists: run `cefc-netem down --run " + layout_.run + "`");
  state_.run = layout_.run;
  state_.pid = static_cast<int>(::getpid());
  state_.robots = layout_.robots;
  state_.mtu = mtu_;
  state_.subnet = layout_.subnet();
  state_.status = "setting-up";
  write_state(state_);
  try {
    for (int i = 0; i < layout_.robots; ++i) create_robot(i);
  } catch (...) {
    teardown();
    throw;
  }
}

void NetnsSetup::create_robot(int i) {
  const std::string ns = layout_.netns(i), dev = layout_.tun(i);
  // Listed before it exists: a crash between the two still leaves it for `down`.
  state_.netns.push_back(ns);
  write_state(state_);
  must({"ip", "netns", "add", ns});
  must({"ip", "-n", ns, "link", "set", "lo", "up"});
  // rp_filter: replies from a peer arrive on the TUN the route points to anyway, but a
  // strict filter would drop anything else (and hosts may default to 1). IPv6 off: no
  // router solicitations or MLD reports through the router.
  must({"ip", "netns", "exec", ns, "sysctl", "-q", "-w", "net.ipv4.conf.all.rp_filter=0",
        "net.ipv4.conf.default.rp_filter=0", "net.ipv6.conf.all.disable_ipv6=1",
        "net.ipv6.conf.default.disable_ipv6=1"});
  const int fd = open_tun(dev);
  fds_.push_back(fd);
  state_.tuns.push_back(dev);
  must({"ip", "link", "set", "dev", dev, "netns", ns});
  must({"ip", "-n", ns, "addr", "add", layout_.address(i) + "/24", "dev", dev});
  must({"ip", "-n", ns, "link", "set", "dev", dev, "mtu", std::to_string(mtu_), "up"});
  state_.addresses.push_back(layout_.address(i));
  write_state(state_);
}

NetnsSetup::~NetnsSetup() { teardown(); }

void NetnsSetup::teardown() {
  if (torn_down_) return;
  torn_down_ = true;
  for (int fd : fds_) ::close(fd);
  fds_.clear();
  for (const auto& ns : state_.netns) delete_netns(ns);
  std::remove(state_path(state_.run).c_str());
}

int down_run(const std::string& run) {
  validate_run_id(run);
  std::set<std::string> names;
  const std::string path = state_path(run);
  try {
    const RunState s = read_state(path);
    if (is_router_pid(s.pid)) {
      // The router tears down itself; give it a moment, then remove what is left.
      ::kill(s.pid, SIGTERM);
      for (int k = 0; k < 50 && is_router_pid(s.pid); ++k)
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    names.insert(s.netns.begin(), s.netns.end());
  } catch (const std::runtime_error&) {
    // No (or a broken) state file: the name pattern still finds the namespaces.
  }
  const std::string prefix = "cefc" + run + "_r";
  for (const auto& ns : list_cefc_netns())
    if (ns.rfind(prefix, 0) == 0) names.insert(ns);
  int deleted = 0;
  for (const auto& ns : names)
    if (netns_exists(ns)) {
      delete_netns(ns);
      ++deleted;
    }
  std::remove(path.c_str());
  return deleted;
}

int down_all() {
  std::set<std::string> runs;
  if (DIR* d = ::opendir(kStateDir)) {
    while (dirent* e = ::readdir(d)) {
      std::string n = e->d_name;
      if (n.size() > 5 && n.substr(n.size() - 5) == ".json") runs.insert(n.substr(0, n.size() - 5));
    }
    ::closedir(d);
  }
  int deleted = 0;
  for (const auto& r : runs) {
    try {
      deleted += down_run(r);
    } catch (const std::invalid_argument&) {
      std::remove(state_path(r).c_str());
    }
  }
  for (const auto& ns : list_cefc_netns()) {
    delete_netns(ns);
    ++deleted;
  }
  return deleted;
}

}  // namespace cefc::netem::router
