#include "tools/run/packet_net.hpp"

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <sstream>
#include <thread>

#include "runtime/stop_signal.hpp"
#include "tools/run/launcher.hpp"
#include "tools/run/merge.hpp"

namespace cefc::tools::run {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

namespace {

// 1-6 chars of [0-9a-z] (netem/router/topology.hpp): 'r' + 5 hex digits, not in use.
std::string pick_run_id() {
  std::uint32_t h = static_cast<std::uint32_t>(::getpid()) * 2654435761u ^
                    static_cast<std::uint32_t>(Clock::now().time_since_epoch().count());
  for (int attempt = 0; attempt < 64; ++attempt, h = h * 1664525u + 1013904223u) {
    char id[8];
    std::snprintf(id, sizeof id, "r%05x", h & 0xfffffu);
    std::error_code ec;
    if (!fs::exists(fs::path("/run/netns") / ("cefc" + std::string(id) + "_r0"), ec) &&
        !fs::exists(fs::path("/run/cefc-netem") / (std::string(id) + ".json"), ec)) {
      return id;
    }
  }
  throw std::runtime_error("--net packet: no free run id (see ip netns list; deploy/netns/cleanup.sh)");
}

// Names and addresses from `cefc-netem layout` (the router's own Layout, one line per
// robot: "i netns tun address").
void read_layout(PacketNet& net, int robots) {
  const fs::path log = net.logs / "netem_layout.log";
  runtime::ProcessSupervisor s;
  const size_t i = s.spawn("netem_layout", {net.netem.string(), "layout", "--robots", std::to_string(robots),
                                            "--run", net.run}, log);
  if (!s.wait(i, milliseconds(10000)) || !s.child(i).exit->ok()) {
    s.stop(i, milliseconds(1000));
    throw std::runtime_error("cefc-netem layout failed; its output:\n" + runtime::log_tail(log, 8));
  }
  net.netns.assign(static_cast<size_t>(robots), "");
  net.address.assign(static_cast<size_t>(robots), "");
  std::ifstream in(log);
  for (std::string line; std::getline(in, line);) {
    std::istringstream ls(line);
    int r = -1;
    std::string ns, tun, addr;
    if (ls >> r >> ns >> tun >> addr && r >= 0 && r < robots) {
      net.netns[static_cast<size_t>(r)] = ns;
      net.address[static_cast<size_t>(r)] = addr.substr(0, addr.find('/'));
    }
  }
  for (int r = 0; r < robots; ++r) {
    if (net.address[static_cast<size_t>(r)].empty()) {
      throw std::runtime_error("cefc-netem layout gave no address for robot " + std::to_string(r) + ":\n" +
                               runtime::log_tail(log, 8));
    }
  }
}

}  // namespace

fs::path find_ip() {
  for (const char* p : {"/usr/sbin/ip", "/sbin/ip", "/usr/bin/ip", "/bin/ip"}) {
    if (::access(p, X_OK) == 0) return p;
  }
  throw std::runtime_error("--net packet: the ip tool (iproute2) was not found in /usr/sbin, /sbin, /usr/bin, /bin");
}

void PacketNet::down() {
  if (!up) return;
  up = false;
  try {
    runtime::ProcessSupervisor s;
    const size_t i = s.spawn("netem_down", {netem.string(), "down", "--run", run}, logs / "netem_down.log");
    if (!s.wait(i, milliseconds(15000))) s.stop(i, milliseconds(2000));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "cefc run: cefc-netem down --run %s failed: %s (run deploy/netns/cleanup.sh %s)\n",
                 run.c_str(), e.what(), run.c_str());
  }
}

PacketLayout PacketNet::prepare(int robots, const fs::path& out) {
  logs = out / "logs";
  netem = find_executable("cefc-netem", "netem/router", "CEFC_NETEM");
  run = pick_run_id();
  read_layout(*this, robots);
  return PacketLayout{netns, address};
}

void PacketNet::start(const core::Scenario& sc, const fs::path& out, runtime::ProcessSupervisor& net_sup) {
  PacketNet& net = *this;
  const int n = sc.n();
  const int robots = n + 1;
  if (net.address.size() != static_cast<size_t>(robots)) prepare(robots, out);
  std::vector<std::string> argv{net.netem.string(), "up", "--robots", std::to_string(robots), "--run",
                                net.run, "--seed", std::to_string(sc.seed), "--counters",
                                (out / "router.json").string()};
  if (!sc.network.default_spec.empty()) argv.insert(argv.end(), {"--default", sc.network.default_spec});
  // The scenario's links are the state links between chain neighbours (0 -> 1 included).
  // The plant's own traffic (poses to robot i, commands back) must not be impaired
  // where the sample model has no link: 0 -> i for i >= 2 and i -> 0 for every i.
  std::map<std::string, std::string> links = sc.network.links;
  for (int i = 1; i <= n; ++i) {
    if (i >= 2) links.emplace("0->" + std::to_string(i), "");
    links.emplace(std::to_string(i) + "->0", "");
  }
  for (const auto& [key, spec] : links) argv.insert(argv.end(), {"--link", key + "=" + spec});
  net.up = true;  // from here on `down` runs in every path
  net_sup.spawn("router", argv, logs / "router.log");
  const fs::path state = fs::path("/run/cefc-netem") / (net.run + ".json");
  const auto t_up = Clock::now();
  for (;;) {
    if (runtime::stop_requested()) throw std::runtime_error("interrupted while cefc-netem was setting up");
    net_sup.poll();
    if (!net_sup.child(0).running()) {
      throw std::runtime_error("cefc-netem up exited (" + net_sup.child(0).exit->describe() +
                               "); its log ends with:\n" + runtime::log_tail(logs / "router.log", 8));
    }
    std::ifstream f(state);
    const std::string text((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    if (text.find("\"routing\"") != std::string::npos) break;
    if (seconds_since(t_up) > 20.0) {
      throw std::runtime_error("cefc-netem not routing after 20 s (see " + (logs / "router.log").string() + ")");
    }
    std::this_thread::sleep_for(milliseconds(20));
  }
}


}  // namespace cefc::tools::run
