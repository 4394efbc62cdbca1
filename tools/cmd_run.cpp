// `cefc run SCENARIO.yaml --out DIR [--mode lockstep|realtime]`: the chain distributed,
// one process per robot over Cyclone DDS on loopback, results through the one writer
// (io/) in the same layout as `cefc sim`:
//
//   DIR/scenario.yaml     the scenario after --set, as every child reads it
//   DIR/dds.xml           make_config_xml: 127.0.0.1, no multicast, unicast peer
//   DIR/logs/<name>.log   each child's stdout and stderr; DIR/logs/pids.txt (name pid)
//   DIR/ready/            readiness files the children create (agent_<i>, plant)
//   DIR/robot_<i>.csv     each process's own rows (plant: robot 0; agent i: robot i)
//   DIR/agent_<i>.json, DIR/plant.json   per-process counters
//   DIR/trajectory.csv, summary.json, figures/, report.md   merged, as `cefc sim`
//
// Stages: start (plant + n agents) -> wait until every ready file exists -> run until
// the plant ends (progress of simulated time on stderr) -> stop the agents (SIGTERM,
// SIGKILL after 3 s) -> merge and write. Ctrl-C at any stage stops every child and
// still writes what was recorded.
//
// Metrics are on TRUE errors whenever a network is configured (a network section, or
// --net packet): e_i recomputed from the merged rows' positions (core::with_true_error), as
// `cefc sim` does, so lockstep `cefc run` and `cefc sim` give identical metrics.
// summary.json "network" (io/results.hpp): with --net sample, network_summary of the
// scenario and the union of the agents' agent_<i>.json "network" counters (the links
// into each robot), the layout of `cefc sim`'s.
//
// --net packet (realtime, root): `cefc-netem up --robots n+1` (netem/README.md, "Packet
// router") gives robot r = 0..n the namespace cefc<RUN>_r<r>, a TUN and 10.213.<b>.<r+1>;
// the router applies the scenario's network section per directed link (--default,
// --link, --seed; windows are rejected: the router has none). The plant serves every
// robot and plays robot 0 (the reference), so it runs in robot 0's namespace; its poses
// and commands cross the router on 0->i / i->0, which are left unimpaired except 0->1,
// which is robot 0's state link and so also carries robot 1's poses (a deviation from
// "each robot its own plant": robot 1's pose loop is impaired like 0->1). Each process
// runs under `ip netns exec NS` with its own Cyclone XML (DIR/dds/r<r>.xml: its address,
// no multicast, peers = every robot's address). The children read the scenario WITHOUT
// its network section (the packets carry the impairment). Teardown in every path:
// children, then the router (SIGTERM: counters to DIR/router.json, namespaces removed),
// then `cefc-netem down --run RUN`.
//
// --secure [KEYSTORE] (tools/secure_run.hpp, docs/security.md): every child gets its own
// config with DDS Security, DIR/dds/<enclave>.xml (plant, robot_<i>; supervisor.xml for a
// supervising participant), from KEYSTORE or a fresh temporary keystore. summary.json network: the specs, "level": "packet",
// the router's per-link counters (every pair that exchanged packets) and its raw file.
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "core/formation.hpp"
#include "core/metrics.hpp"
#include "dds/config.hpp"
#include "tools/secure_run.hpp"
#include "io/results.hpp"
#include "io/scenario_io.hpp"
#include "io/trajectory_csv.hpp"
#include "tools/commands.hpp"
#include "runtime/supervisor.hpp"
#include "runtime/stop_signal.hpp"
#include "tools/study.hpp"

namespace cefc::tools {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

struct RunOptions {
  std::string scenario;
  std::string out;
  std::string mode = "lockstep";
  std::string net = "sample";  // sample: the scenario's network in the agents; packet: cefc-netem
  std::vector<std::string> sets;
  int domain = -1;
  double timeout_s = 0.0;         // whole run, wall clock; 0 = none
  double start_timeout_s = 30.0;  // until every process has matched
  double stop_grace_s = 3.0;
  bool no_figures = false;
  bool quiet = false;
  bool secure = false;          // --secure given
  std::string keystore;         // its value; "" = a fresh temporary keystore
};

// Domains cefc run picks by itself: below the ephemeral port range and away from the
// tests' ids (integration 91-199, idl unit tests 215-229).
constexpr int kAutoDomainFirst = 20;
constexpr int kAutoDomainCount = 70;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

std::string fmt(double v, int precision = 4) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", precision, v);
  return buf;
}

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


std::optional<nlohmann::json> read_json(const fs::path& file) {
  std::ifstream in(file);
  if (!in) return std::nullopt;
  try {
    return nlohmann::json::parse(in);
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

// Counts the rows of a growing CSV incrementally (newlines after the header).
class RowCounter {
 public:
  explicit RowCounter(fs::path file) : file_(std::move(file)) {}
  std::int64_t rows() {
    std::FILE* f = std::fopen(file_.c_str(), "rb");
    if (f == nullptr) return 0;
    if (std::fseek(f, offset_, SEEK_SET) == 0) {
      char buf[65536];
      size_t got = 0;
      while ((got = std::fread(buf, 1, sizeof buf, f)) > 0) {
        lines_ += std::count(buf, buf + got, '\n');
        offset_ += static_cast<long>(got);
      }
    }
    std::fclose(f);
    return lines_ > 0 ? lines_ - 1 : 0;
  }

 private:
  fs::path file_;
  long offset_ = 0;
  std::int64_t lines_ = 0;
};

class ProgressBar {
 public:
  ProgressBar(bool enabled, double total_s) : enabled_(enabled), total_(total_s) {}
  void show(double t_s) {
    if (!enabled_) return;
    const double f = total_ > 0 ? std::clamp(t_s / total_, 0.0, 1.0) : 0.0;
    const int width = 40;
    const int filled = static_cast<int>(f * width);
    std::fprintf(stderr, "\r[%s%s] %5.1f%%  t = %.2f / %.2f s", std::string(static_cast<size_t>(filled), '#').c_str(),
                 std::string(static_cast<size_t>(width - filled), ' ').c_str(), 100.0 * f, t_s, total_);
    std::fflush(stderr);
    shown_ = true;
  }
  void done() {
    if (shown_) std::fprintf(stderr, "\n");
    shown_ = false;
  }

 private:
  bool enabled_;
  double total_;
  bool shown_ = false;
};

struct Merged {
  std::vector<io::TrajectoryRow> rows;
  std::vector<std::string> problems;  // robot files missing or unreadable
  std::int64_t recorded_steps = 0;
};

// Every robot_<i>.csv, rows ordered by step then robot (the `cefc sim` order).
Merged merge_rows(const fs::path& out, int n) {
  Merged m;
  for (int i = 0; i <= n; ++i) {
    const fs::path f = out / ("robot_" + std::to_string(i) + ".csv");
    std::error_code ec;
    if (!fs::exists(f, ec)) {
      m.problems.push_back(f.filename().string() + " missing");
      continue;
    }
    try {
      auto rows = io::read_trajectory_csv(f);
      m.rows.insert(m.rows.end(), rows.begin(), rows.end());
    } catch (const std::exception& e) {
      m.problems.push_back(e.what());
    }
  }
  std::stable_sort(m.rows.begin(), m.rows.end(), [](const auto& a, const auto& b) {
    return a.t < b.t || (a.t == b.t && a.robot < b.robot);
  });
  return m;
}

core::LawOutput law_of(const io::TrajectoryRow& r) {
  core::LawOutput o;
  o.e = r.e;
  o.E = r.E;
  o.q = r.q;
  // eq. (14), in the law's own order of operations (core/laws.hpp) for the same bits.
  o.V = r.q == 0.0 ? 0.5 * r.E.squaredNorm() : 0.5 * (1.0 / (1.0 + r.q)) * r.E.squaredNorm();
  return o;
}

// Metrics over the recorded steps: rows grouped by step (t / (dt * every)), a robot
// missing from a step keeps its last row (realtime rows are not aligned in time).
// `true_errors`: e of every robot is recomputed from the rows' positions,
// core::with_true_error(law, p_{i-1}, offset_i, p_i), as the simulator does in networked
// runs (sim/simulator.cpp step_networked): the rows' e is each robot's own view, taken
// from stale samples when a network delays them. In realtime the neighbours' rows of one
// bucket may be up to a control period apart: that skew is part of the true error.
// Without a network in lockstep the rows' e already is the true error (bit for bit).
std::optional<core::Metrics> metrics_of(const core::Scenario& sc, double dt_rec, bool true_errors,
                                        Merged& m) {
  const int n = sc.n();
  if (sc.record_every <= 0 || m.rows.empty()) return std::nullopt;
  const core::FormationChain chain(n, sc.formation);
  core::MetricsAccumulator acc(n, dt_rec, sc.threshold);
  std::vector<core::LawOutput> held(static_cast<size_t>(n) + 1), truth(static_cast<size_t>(n) + 1);
  std::vector<core::Vec2> pos(static_cast<size_t>(n) + 1, core::Vec2::Zero());
  std::vector<bool> seen(static_cast<size_t>(n) + 1, false);
  const int first = true_errors ? 0 : 1;  // true errors need robot 0's positions too
  int seen_count = 0;  // robots first..n with a row so far
  std::int64_t k = 0;
  size_t j = 0;
  while (j < m.rows.size()) {
    const auto bucket = std::llround(m.rows[j].t / dt_rec);
    for (; j < m.rows.size() && std::llround(m.rows[j].t / dt_rec) == bucket; ++j) {
      const auto& r = m.rows[j];
      if (r.robot < first || r.robot > n) continue;
      const auto i = static_cast<size_t>(r.robot);
      if (r.robot > 0) held[i] = law_of(r);
      pos[i] = core::Vec2(r.pose.x, r.pose.y);
      if (!seen[i]) {
        seen[i] = true;
        ++seen_count;
      }
    }
    if (seen_count != n + 1 - first) continue;
    if (true_errors) {
      for (int i = 1; i <= n; ++i) {
        const auto u = static_cast<size_t>(i);
        truth[u] = core::with_true_error(held[u], pos[u - 1], chain.offset(i), pos[u]);
      }
      acc.add(k++, truth.data());
    } else {
      acc.add(k++, held.data());
    }
  }
  m.recorded_steps = k;
  if (k == 0) return std::nullopt;
  return acc.finish();
}

// One link's counters from its JSON object (agent_<i>.json "network" or the router's
// counters file); missing fields are 0.
netem::LinkCounters counters_from_json(const nlohmann::json& c) {
  auto get = [&c](const char* f) { return c.value(f, std::uint64_t{0}); };
  netem::LinkCounters l;
  l.sent = get("sent");
  l.delivered = get("delivered");
  l.dropped = get("dropped");
  l.limit_drops = get("limit_drops");
  l.duplicated = get("duplicated");
  l.reordered = get("reordered");
  l.delayed = get("delayed");
  l.corrupted = get("corrupted");
  return l;
}

// The union of the agents' agent_<i>.json "network" objects (the links into each robot),
// as the simulator's counters map (sim::NetemSampleNetwork::counters()).
std::map<std::string, netem::LinkCounters> agent_link_counters(const fs::path& out, int n) {
  std::map<std::string, netem::LinkCounters> links;
  for (int i = 1; i <= n; ++i) {
    const auto j = read_json(out / ("agent_" + std::to_string(i) + ".json"));
    if (!j || !j->is_object() || !j->contains("network") || !(*j)["network"].is_object()) continue;
    for (const auto& [key, c] : (*j)["network"].items()) {
      if (!c.is_object()) continue;
      const netem::LinkCounters l = counters_from_json(c);
      links[key] = l;
    }
  }
  return links;
}

// --net packet: the packet router (netem/router, `cefc-netem`). Robot r = 0..n lives in
// namespace cefc<RUN>_r<r> at 10.213.<b>.<r+1>; the plant (which also plays robot 0, the
// reference) runs in robot 0's namespace and serves every robot. `down` runs in every
// path once `up` was started (idempotent; removes what a crashed router left).
struct PacketNet {
  fs::path netem;
  std::string run;
  fs::path logs;
  std::vector<std::string> netns, address;  // by robot 0..n
  bool up = false;
  void down() {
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
  ~PacketNet() { down(); }
};

fs::path find_ip() {
  for (const char* p : {"/usr/sbin/ip", "/sbin/ip", "/usr/bin/ip", "/bin/ip"}) {
    if (::access(p, X_OK) == 0) return p;
  }
  throw std::runtime_error("--net packet: the ip tool (iproute2) was not found in /usr/sbin, /sbin, /usr/bin, /bin");
}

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

// The router's per-link counters file (Router::dump_counters): {"links": {"i->j": {...}}}.
std::map<std::string, netem::LinkCounters> router_link_counters(const nlohmann::json& j) {
  std::map<std::string, netem::LinkCounters> links;
  if (!j.is_object() || !j.contains("links") || !j["links"].is_object()) return links;
  for (const auto& [key, c] : j["links"].items()) {
    if (!c.is_object()) continue;
    const netem::LinkCounters l = counters_from_json(c);
    links[key] = l;
  }
  return links;
}

struct Stage {
  bool interrupted = false;
  bool failed = false;
  std::string error;  // the first failure, one line
};

int run_distributed(const RunOptions& o) {
  const auto t0 = Clock::now();
  if (o.mode != "lockstep" && o.mode != "realtime") {
    throw std::invalid_argument("--mode = \"" + o.mode + "\" (allowed: lockstep, realtime)");
  }
  if (!(o.start_timeout_s > 0)) {
    throw std::invalid_argument("--start-timeout = " + fmt(o.start_timeout_s) + " (must be > 0)");
  }
  const core::Scenario sc = io::load_scenario(o.scenario, o.sets);
  sc.validate();
  const int n = sc.n();
  const bool packet = o.net == "packet";
  if (o.net != "sample" && !packet) {
    throw std::invalid_argument("--net = \"" + o.net + "\" (allowed: sample, packet)");
  }
  if (packet) {
    if (o.mode != "realtime") {
      throw std::invalid_argument("--net packet needs --mode realtime (the router delays and drops real "
                                  "packets in wall time; lockstep has the sample-level model)");
    }
    if (!sc.network.windows.empty()) {
      throw std::invalid_argument("--net packet: network.windows are not supported by the packet router "
                                  "(cefc-netem up has no window option); remove them or use --net sample");
    }
    if (::geteuid() != 0) {
      throw std::runtime_error("--net packet needs root: cefc-netem creates network namespaces and TUN "
                               "devices (run it with sudo)");
    }
    if (::access("/dev/net/tun", R_OK | W_OK) != 0) {
      throw std::runtime_error("--net packet needs /dev/net/tun (load the tun module; in a container, "
                               "pass the device through)");
    }
  }
  const fs::path out = fs::absolute(o.out);
  const fs::path logs = out / "logs", ready = out / "ready";
  std::error_code ec;
  fs::create_directories(logs, ec);
  if (ec) throw std::runtime_error("cannot create " + logs.string() + ": " + ec.message());
  fs::remove_all(ready, ec);
  fs::create_directories(ready, ec);
  for (int i = 0; i <= n; ++i) fs::remove(out / ("robot_" + std::to_string(i) + ".csv"), ec);
  fs::remove(out / "trajectory.csv", ec);
  fs::remove(out / "router.json", ec);

  const fs::path agent_exe = find_executable("cefc-agent", "agent", "CEFC_AGENT");
  const fs::path plant_exe = find_executable("cefc-plant", "plant", "CEFC_PLANT");

  // One scenario file for every child: the loaded one, overrides applied (exact
  // round trip, io/scenario_io.hpp). In packet mode without its network section: the
  // packets carry the impairment, so the agents' sample-level model is off.
  core::Scenario child_sc = sc;
  if (packet) child_sc.network = core::NetworkSection{};
  const fs::path scenario_file = out / "scenario.yaml";
  {
    std::ofstream f(scenario_file);
    f << io::scenario_to_yaml(child_sc);
    if (!f) throw std::runtime_error("cannot write " + scenario_file.string());
  }
  const int domain = pick_domain(o.domain);
  dds::ConfigOptions cfg;
  cfg.domain_id = domain;
  cfg.participants = std::min(n + 2, dds::kMaxParticipantIndex);  // plant + n agents + a probe
  const fs::path dds_xml = out / "dds.xml";
  dds::write_config_file(dds_xml.string(), cfg);

  runtime::install_stop_handlers();
  // Destroyed in reverse order: the children first (sup), then the router (net_sup),
  // then `cefc-netem down` (pnet), whatever way this function is left.
  PacketNet pnet;
  runtime::ProcessSupervisor net_sup;
  std::vector<fs::path> child_xml(static_cast<size_t>(n) + 1, dds_xml);  // by robot 0..n
  std::vector<dds::ConfigOptions> child_cfg(static_cast<size_t>(n) + 1, cfg);
  std::vector<std::string> prefix_of_robot;                             // "ip netns exec NS"
  if (packet) {
    pnet.netem = find_executable("cefc-netem", "netem/router", "CEFC_NETEM");
    pnet.run = pick_run_id();
    pnet.logs = logs;
    const int robots = n + 1;
    read_layout(pnet, robots);
    std::vector<std::string> argv{pnet.netem.string(), "up", "--robots", std::to_string(robots), "--run",
                                  pnet.run, "--seed", std::to_string(sc.seed), "--counters",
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
    pnet.up = true;  // from here on `down` runs in every path
    net_sup.spawn("router", argv, logs / "router.log");
    const fs::path state = fs::path("/run/cefc-netem") / (pnet.run + ".json");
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
    // Each process its own Cyclone config: its namespace's address, unicast peers = every
    // robot's address (the plant's is robot 0's).
    const fs::path dds_dir = out / "dds";
    fs::create_directories(dds_dir, ec);
    for (int r = 0; r <= n; ++r) {
      dds::ConfigOptions c = cfg;
      c.interface_address = pnet.address[static_cast<size_t>(r)];
      c.allow_multicast = false;
      c.peers = pnet.address;
      c.participants = 2;  // one process per namespace, plus a probe
      child_cfg[static_cast<size_t>(r)] = c;
      child_xml[static_cast<size_t>(r)] = dds_dir / ("r" + std::to_string(r) + ".xml");
      dds::write_config_file(child_xml[static_cast<size_t>(r)].string(), c);
    }
  }
  std::optional<SecureRun> secure;
  if (o.secure) {
    secure.emplace(o.keystore, n);
    for (int r = 0; r <= n; ++r) {
      child_xml[static_cast<size_t>(r)] =
          secure->write_config(child_cfg[static_cast<size_t>(r)], SecureRun::enclave_of_robot(r), out / "dds");
    }
    secure->write_config(cfg, "supervisor", out / "dds");
  }
  const fs::path ip_exe = packet ? find_ip() : fs::path{};
  auto child_argv = [&](int robot, const fs::path& exe) {
    std::vector<std::string> argv;
    if (packet) argv = {ip_exe.string(), "netns", "exec", pnet.netns[static_cast<size_t>(robot)]};
    argv.insert(argv.end(), {exe.string(), "--scenario", scenario_file.string(), "--out", out.string(), "--mode",
                             o.mode, "--domain", std::to_string(domain), "--dds-config",
                             child_xml[static_cast<size_t>(robot)].string(), "--ready-dir", ready.string()});
    return argv;
  };

  runtime::ProcessSupervisor sup;
  {
    std::vector<std::string> argv = child_argv(0, plant_exe);
    argv.insert(argv.end(), {"--robots", "all", "--start-timeout-ms",
                             std::to_string(static_cast<long>(o.start_timeout_s * 1000.0) + 5000)});
    sup.spawn("plant", argv, logs / "plant.log");
  }
  for (int i = 1; i <= n; ++i) {
    std::vector<std::string> argv = child_argv(i, agent_exe);
    argv.insert(argv.end(), {"--id", std::to_string(i)});
    sup.spawn("agent_" + std::to_string(i), argv, logs / ("agent_" + std::to_string(i) + ".log"));
  }
  {
    std::ofstream pids(logs / "pids.txt");
    for (const auto& c : sup.children()) pids << c.name << ' ' << c.pid << '\n';
    for (const auto& c : net_sup.children()) pids << c.name << ' ' << c.pid << '\n';
  }
  const size_t plant = 0;

  Stage st;
  auto check_children = [&](bool plant_may_end) {
    sup.poll();
    for (size_t c = 0; c < sup.children().size(); ++c) {
      const runtime::Child& ch = sup.child(c);
      if (ch.running() || ch.signalled_by_us) continue;
      // Once the plant may end, a clean exit is a normal end (the run is over).
      if (plant_may_end && ch.exit->ok()) continue;
      if (!st.failed) {
        st.failed = true;
        st.error = ch.name + " ended early (" + ch.exit->describe() + "); its log " +
                   ch.log.string() + " ends with:\n" + runtime::log_tail(ch.log, 8);
      }
    }
    if (packet) {
      net_sup.poll();
      if (!net_sup.child(0).running() && !st.failed) {
        st.failed = true;
        st.error = "cefc-netem (the packet router) ended early (" + net_sup.child(0).exit->describe() +
                   "); its log ends with:\n" + runtime::log_tail(logs / "router.log", 8);
      }
    }
  };

  // Stage 1: every agent matched its neighbours and the plant, and the plant started.
  const auto t_start = Clock::now();
  double ready_s = -1.0;
  for (;;) {
    if (runtime::stop_requested()) {
      st.interrupted = true;
      break;
    }
    check_children(false);
    if (st.failed) break;
    std::vector<int> missing;
    for (int i = 1; i <= n; ++i) {
      if (!fs::exists(ready / ("agent_" + std::to_string(i)), ec)) missing.push_back(i);
    }
    const bool plant_ready = fs::exists(ready / "plant", ec);
    if (missing.empty() && plant_ready) {
      ready_s = seconds_since(t_start);
      break;
    }
    if (seconds_since(t_start) > o.start_timeout_s) {
      std::string who;
      for (int i : missing) who += (who.empty() ? "" : ", ") + std::to_string(i);
      st.failed = true;
      st.error = missing.empty()
                     ? "the plant did not start step 0 within " + fmt(o.start_timeout_s) +
                           " s (see " + (logs / "plant.log").string() + ")"
                     : "robot" + std::string(missing.size() > 1 ? "s " : " ") + who +
                           " did not match their neighbours and the plant within " +
                           fmt(o.start_timeout_s) + " s (domain " + std::to_string(domain) +
                           "; see " + logs.string() + "/agent_<i>.log)";
      break;
    }
    std::this_thread::sleep_for(milliseconds(10));
  }

  // Stage 2: run until the plant ends.
  const auto t_run = Clock::now();
  const double t_total = static_cast<double>(sc.steps()) * sc.dt;
  ProgressBar bar(!o.quiet && ::isatty(2) != 0, t_total);
  RowCounter plant_rows(out / "robot_0.csv");
  const bool realtime = o.mode == "realtime";
  // Realtime rows are recorded on the agents' control grid, lockstep rows on dt.
  const double dt_rec = (realtime ? 1.0 / sc.realtime.control_hz : sc.dt) * std::max(sc.record_every, 1);
  // Simulated time: the plant's recorded rows in lockstep; the wall clock in realtime.
  auto sim_time = [&] {
    return realtime ? seconds_since(t_run) : static_cast<double>(plant_rows.rows()) * dt_rec;
  };
  if (!st.failed && !st.interrupted) {
    auto last_bar = Clock::now() - milliseconds(1000);
    for (;;) {
      if (runtime::stop_requested()) {
        st.interrupted = true;
        break;
      }
      check_children(true);
      if (st.failed) break;
      if (!sup.child(plant).running()) {
        if (!sup.child(plant).exit->ok()) {
          st.failed = true;
          st.error = "plant failed (" + sup.child(plant).exit->describe() + "); its log ends with:\n" +
                     runtime::log_tail(sup.child(plant).log, 8);
        }
        break;
      }
      if (o.timeout_s > 0 && seconds_since(t0) > o.timeout_s) {
        st.failed = true;
        st.error = "run timed out after " + fmt(o.timeout_s) + " s (--timeout)";
        break;
      }
      if (Clock::now() - last_bar >= milliseconds(200)) {
        if (sc.record_every > 0 || realtime) bar.show(sim_time());
        last_bar = Clock::now();
      }
      std::this_thread::sleep_for(milliseconds(10));
    }
    if (!st.failed && !st.interrupted && (sc.record_every > 0 || realtime)) bar.show(sim_time());
  }
  bar.done();
  const double run_s = seconds_since(t_run);

  // Stage 3: stop everyone (the plant first, so no agent waits on a step that will not
  // come while we are stopping it).
  const auto grace = milliseconds(static_cast<long>(o.stop_grace_s * 1000.0));
  if (sup.child(plant).running()) sup.stop(plant, grace);
  sup.stop_all(grace);
  // Then the router (SIGTERM: it writes its counters and removes the namespaces), then
  // `cefc-netem down` for whatever a crashed router left.
  std::optional<nlohmann::json> router_counters;
  if (packet) {
    if (net_sup.child(0).running()) net_sup.stop(0, milliseconds(10000));
    pnet.down();
    router_counters = read_json(out / "router.json");
    const runtime::ChildExit rx = net_sup.child(0).exit.value_or(runtime::ChildExit{});
    if (!rx.ok() && !st.failed && !st.interrupted) {
      st.failed = true;
      st.error = "cefc-netem did not exit cleanly (" + rx.describe() + "; see " + (logs / "router.log").string() + ")";
    }
  }
  if (runtime::stop_requested()) st.interrupted = true;

  // Stage 4: merge and write, whatever happened.
  Merged merged = merge_rows(out, n);
  {
    io::TrajectoryCsvWriter csv(out / "trajectory.csv");
    for (const auto& r : merged.rows) {
      core::LawOutput law;
      law.e = r.e;
      law.E = r.E;
      law.q = r.q;
      csv.write_row(r.t, r.robot, r.pose, r.v, law);
    }
    csv.flush();
  }
  // Realtime without a network keeps the robots' own e: rows of neighbours are up to one
  // control period apart in time there, and that skew (v * 20 ms) would count as error.
  const bool true_errors = !sc.network.empty() || packet;
  std::optional<core::Metrics> metrics = metrics_of(sc, dt_rec, true_errors, merged);

  nlohmann::json procs = nlohmann::json::array();
  bool child_failed = false;
  std::int64_t plant_steps = -1;
  for (size_t c = 0; c < sup.children().size(); ++c) {
    const runtime::Child& ch = sup.child(c);
    const runtime::ChildExit ex = ch.exit.value_or(runtime::ChildExit{});
    // Stopped at our request: a clean exit (0) is expected; a SIGKILL after the grace
    // period means it did not stop by itself.
    if (!ex.ok()) child_failed = true;
    nlohmann::json p{{"name", ch.name}, {"pid", ch.pid}, {"exit", ex.describe()},
                     {"exit_code", ex.code}, {"signal", ex.signal},
                     {"stopped_by_run", ch.signalled_by_us}, {"log", ch.log.string()}};
    const fs::path counters = out / (c == plant ? "plant.json" : ch.name + ".json");
    if (auto j = read_json(counters)) {
      p["counters"] = *j;
      if (c == plant && j->is_object()) {
        for (const char* key : {"steps", "steps_completed", "ticks"}) {
          if (j->contains(key) && (*j)[key].is_number_integer()) {
            plant_steps = (*j)[key].get<std::int64_t>();
            break;
          }
        }
      }
    } else {
      p["counters"] = nullptr;
    }
    procs.push_back(std::move(p));
  }
  for (const auto& ch : net_sup.children()) {
    const runtime::ChildExit ex = ch.exit.value_or(runtime::ChildExit{});
    procs.push_back({{"name", ch.name}, {"pid", ch.pid}, {"exit", ex.describe()}, {"exit_code", ex.code},
                     {"signal", ex.signal}, {"stopped_by_run", ch.signalled_by_us}, {"log", ch.log.string()}});
  }
  if (child_failed && !st.failed && !st.interrupted) {
    st.failed = true;
    for (const auto& c : sup.children()) {
      if (c.exit && !c.exit->ok()) {
        st.error = c.name + " did not exit cleanly (" + c.exit->describe() + "; see " + c.log.string() + ")";
        break;
      }
    }
  }
  if (!merged.problems.empty() && !st.failed && !st.interrupted) {
    st.failed = true;
    st.error = "records incomplete: " + merged.problems.front();
  }

  io::RunInfo info;
  info.command = "run";
  info.wall_time_s = seconds_since(t0);
  info.interrupted = st.interrupted;
  const std::int64_t steps_recorded = merged.recorded_steps * std::max(sc.record_every, 1);
  if (st.interrupted || st.failed) {
    info.steps_completed = plant_steps >= 0 ? plant_steps : steps_recorded;
  }
  if (metrics && !metrics->finite) info.nonfinite_steps = 1;
  const double steps_run = static_cast<double>(plant_steps >= 0 ? plant_steps : steps_recorded);
  // The sample-level model ran in the agents' receive paths: the union of their links
  // (i-1 -> i, i+1 -> i) is exactly the simulator's set, same layout as `cefc sim`'s.
  if (packet) {
    // Packet level: the router's counters per directed link (packets in = sent; every
    // pair that exchanged packets, DDS discovery between non-neighbours included), the
    // scenario's specs as given to the router, and the router's whole counters file.
    nlohmann::json net = network_summary(sc, router_counters ? router_link_counters(*router_counters)
                                                             : std::map<std::string, netem::LinkCounters>{});
    net["level"] = "packet";
    net["run"] = pnet.run;
    net["netns"] = pnet.netns;
    net["addresses"] = pnet.address;
    net["plant_links_unimpaired"] = "0->i (i >= 2) and i->0: the plant's poses and commands";
    net["router"] = router_counters ? *router_counters : nlohmann::json(nullptr);
    info.network = std::move(net);
  } else if (!sc.network.empty()) {
    info.network = network_summary(sc, agent_link_counters(out, n));
  }
  info.extra["distributed"] = {
      {"mode", o.mode},
      {"net", o.net},
      {"domain", domain},
      {"dds_config", secure ? (out / "dds").string() : dds_xml.string()},
      {"secure", secure ? nlohmann::json(secure->temporary() ? "temporary keystore"
                                                             : secure->keystore().string())
                        : nlohmann::json(false)},
      {"processes", procs},
      {"start_to_ready_s", ready_s >= 0 ? nlohmann::json(ready_s) : nlohmann::json(nullptr)},
      {"run_s", run_s},
      {"steps_per_s", run_s > 0 ? steps_run / run_s : 0.0},
      {"rows", merged.rows.size()},
      // The metrics are computed from the merged rows, on this grid (the recorded steps).
      {"metrics_dt_s", dt_rec},
      // e recomputed from the rows' positions (true errors), not the robots' own view.
      {"metrics_true_errors", true_errors},
      {"problems", merged.problems},
      {"error", st.error.empty() ? nlohmann::json(nullptr) : nlohmann::json(st.error)}};
  const std::string figures = io::write_results(out, sc, metrics, info, !o.no_figures && !merged.rows.empty());

  if (st.failed) std::fprintf(stderr, "cefc run: %s\n", st.error.c_str());
  if (!o.quiet) {
    std::string p = "cefc run: " + std::string(core::to_string(sc.law.kind)) + " law, n = " +
                    std::to_string(n) + ", " + o.mode + " over DDS (domain " + std::to_string(domain) +
                    ", " + std::to_string(n + 1) + " processes): ";
    p += ready_s >= 0 ? "matched in " + fmt(ready_s, 3) + " s, " : "";
    p += fmt(steps_run, 6) + " steps in " + fmt(run_s, 3) + " s";
    if (run_s > 0 && o.mode == "lockstep") p += " (" + fmt(steps_run / run_s, 4) + " steps/s)";
    p += ", " + fmt(info.wall_time_s, 3) + " s wall. ";
    if (st.interrupted) p += "Interrupted. ";
    if (metrics) {
      const core::Metrics& m = *metrics;
      p += m.formation_time_s ? "Formation completed at t = " + fmt(*m.formation_time_s) + " s; "
                              : "Formation never completed (threshold " + fmt(sc.threshold) + " m); ";
      p += "leader IAE " + fmt(m.leader_iae) + " m s; converged: " + (m.converged ? "yes" : "no") + ".";
    }
    std::printf("%s\nResults in %s (trajectory.csv, summary.json, report.md, %s, logs/).\n",
                p.c_str(), out.string().c_str(), figures.c_str());
  }
  if (st.failed) return kExitRunFailed;
  return st.interrupted ? kExitInterrupted : kExitOk;
}

}  // namespace

Command add_run_command(CLI::App& app) {
  auto o = std::make_shared<RunOptions>();
  CLI::App* sub = app.add_subcommand(
      "run", "Run a chain distributed: a plant process and one agent process per robot over Cyclone DDS "
             "on loopback; writes the same results directory as sim");
  sub->add_option("scenario", o->scenario, "Scenario YAML file (see scenarios/paper.yaml)")->required();
  sub->add_option("--out,-o", o->out, "Results directory (created; files in it are replaced)")->required();
  sub->add_option("--mode", o->mode, "lockstep (deterministic, equals cefc sim) or realtime")
      ->check(CLI::IsMember({"lockstep", "realtime"}));
  sub->add_option("--net", o->net,
                  "sample: the scenario's network section in each agent's receive path (default); packet "
                  "(realtime, root): every robot in its own network namespace behind cefc-netem, which "
                  "applies the network section to the real DDS packets")
      ->check(CLI::IsMember({"sample", "packet"}));
  sub->add_option("--set", o->sets,
                  "Override one scenario value, key.path=value with a YAML value; repeatable")
      ->allow_extra_args(false)
      ->take_all();
  sub->add_option("--domain", o->domain,
                  "DDS domain id (default: a free one in 20..89 derived from the pid)");
  sub->add_option("--timeout", o->timeout_s, "Stop everything after S seconds of wall time (0: no limit)");
  sub->add_option("--start-timeout", o->start_timeout_s,
                  "Seconds to wait until every agent has matched its neighbours (default 30)");
  sub->add_flag("--no-figures", o->no_figures, "Do not run tools/plot_run.py");
  sub->add_flag("--quiet,-q", o->quiet, "Print nothing but errors and warnings");
  CLI::Option* secure = sub->add_option("--secure", o->keystore,
                                        "DDS Security: each process its own identity and permissions from "
                                        "KEYSTORE (cefc keys), or a fresh temporary keystore without a value "
                                        "(docs/security.md)")
                            ->expected(0, 1);
  return {sub, [o, secure] {
            o->secure = secure->count() > 0;
            return run_distributed(*o);
          }};
}

}  // namespace cefc::tools
