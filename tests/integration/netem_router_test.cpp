// cefc-netem as a real process: namespaces, TUNs and real IP traffic through the router.
// Sockets are opened inside a robot's namespace by a helper thread that setns()-es into
// it (a socket stays in the namespace it was created in), so one test process can time
// both ends on the same CLOCK_MONOTONIC and measure one-way latency directly.
// Needs root and /dev/net/tun; otherwise every case skips with the reason.
#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <sched.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <map>
#include <random>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "dds/config.hpp"
#include "netem/router/netns.hpp"
#include "tests/integration/netns_support.hpp"
#include "netem/router/router.hpp"
#include "netem/router/topology.hpp"

extern char** environ;

namespace {

using cefc::netem::router::Layout;
using cefc::netem::router::monotonic_ns;

using cefc::it::slurp;
using cefc::it::wait_for;

using cefc::it::RouterProcess;

/// A UDP socket made inside namespace `ns`, bound to addr:port, with a receive timeout.
int ns_udp_socket(const std::string& ns, const std::string& addr, int port) {
  int fd = -1;
  std::thread t([&] {
    const int nsfd = ::open(("/run/netns/" + ns).c_str(), O_RDONLY | O_CLOEXEC);
    if (nsfd < 0 || ::setns(nsfd, CLONE_NEWNET) != 0) return;
    ::close(nsfd);
    fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_in sa{};
    sa.sin_family = AF_INET;
    sa.sin_port = htons(static_cast<std::uint16_t>(port));
    ::inet_pton(AF_INET, addr.c_str(), &sa.sin_addr);
    if (::bind(fd, reinterpret_cast<sockaddr*>(&sa), sizeof sa) != 0) {
      ::close(fd);
      fd = -1;
      return;
    }
    timeval tv{0, 200000};
    ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
    // 32 MB, past net.core.rmem_max (root): a receiver starved under load does not
    // overflow it (its overflows are counted anyway: udp_rcvbuf_errors).
    int rcvbuf = 32 << 20;
    if (::setsockopt(fd, SOL_SOCKET, SO_RCVBUFFORCE, &rcvbuf, sizeof rcvbuf) != 0)
      ::setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &rcvbuf, sizeof rcvbuf);
  });
  t.join();
  return fd;
}

sockaddr_in sock_addr(const std::string& addr, int port) {
  sockaddr_in sa{};
  sa.sin_family = AF_INET;
  sa.sin_port = htons(static_cast<std::uint16_t>(port));
  ::inet_pton(AF_INET, addr.c_str(), &sa.sin_addr);
  return sa;
}

struct Packet {
  std::uint64_t seq;
  std::int64_t sent_ns;
};

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const auto k = static_cast<std::size_t>(std::lround(p * static_cast<double>(v.size() - 1)));
  return v[k];
}

/// Round trips [us] of `count` ping-pongs from client_fd to server at `to` (an echo
/// thread on server_fd answers).
std::vector<double> ping_pong(int client_fd, int server_fd, const sockaddr_in& to, int count) {
  std::atomic<bool> stop{false};
  std::thread echo([&] {
    char buf[2048];
    while (!stop) {
      sockaddr_in from{};
      socklen_t fl = sizeof from;
      const ssize_t n = ::recvfrom(server_fd, buf, sizeof buf, 0, reinterpret_cast<sockaddr*>(&from), &fl);
      if (n > 0) ::sendto(server_fd, buf, static_cast<std::size_t>(n), 0, reinterpret_cast<sockaddr*>(&from), fl);
    }
  });
  std::vector<double> rtt_us;
  for (int k = 0; k < count; ++k) {
    Packet p{static_cast<std::uint64_t>(k), monotonic_ns()};
    ::sendto(client_fd, &p, sizeof p, 0, reinterpret_cast<const sockaddr*>(&to), sizeof to);
    Packet r{};
    while (::recv(client_fd, &r, sizeof r, 0) == static_cast<ssize_t>(sizeof r)) {
      if (r.seq == p.seq) {
        rtt_us.push_back(static_cast<double>(monotonic_ns() - p.sent_ns) * 1e-3);
        break;
      }
    }
  }
  stop = true;
  echo.join();
  return rtt_us;
}

/// Sends `count` datagrams of `size` bytes (>= sizeof(Packet)) every `period_us`; the
/// receiver records one-way latency [ms] per datagram received.
std::vector<double> one_way(int tx_fd, int rx_fd, const sockaddr_in& to, int count,
                            std::size_t size, int period_us) {
  std::vector<double> lat_ms;
  std::atomic<bool> done{false};
  std::thread rx([&] {
    std::vector<char> buf(size + 16);
    int idle = 0;
    while (idle < 3) {  // three 200 ms timeouts after the sender finished
      const ssize_t n = ::recv(rx_fd, buf.data(), buf.size(), 0);
      const std::int64_t now = monotonic_ns();
      if (n >= static_cast<ssize_t>(sizeof(Packet))) {
        Packet p{};
        std::memcpy(&p, buf.data(), sizeof p);
        lat_ms.push_back(static_cast<double>(now - p.sent_ns) * 1e-6);
      } else if (done) {
        ++idle;
      }
    }
  });
  std::vector<char> out(size, 'x');
  const std::int64_t t0 = monotonic_ns();
  for (int k = 0; k < count; ++k) {
    const std::int64_t due = t0 + static_cast<std::int64_t>(k) * period_us * 1000;
    while (monotonic_ns() < due) {
      const std::int64_t left_us = (due - monotonic_ns()) / 1000;
      if (left_us > 200) std::this_thread::sleep_for(std::chrono::microseconds(left_us - 100));
    }
    Packet p{static_cast<std::uint64_t>(k), monotonic_ns()};
    std::memcpy(out.data(), &p, sizeof p);
    ::sendto(tx_fd, out.data(), out.size(), 0, reinterpret_cast<const sockaddr*>(&to), sizeof to);
  }
  done = true;
  rx.join();
  return lat_ms;
}

/// The stdout of a shell command line (the test's own `ip`/`tc` queries).
std::string capture(const std::string& cmd) {
  std::string out;
  if (FILE* f = ::popen(cmd.c_str(), "r")) {
    char buf[4096];
    for (size_t n; (n = std::fread(buf, 1, sizeof buf, f)) > 0;) out.append(buf, n);
    ::pclose(f);
  }
  return out;
}

/// What the kernel dropped in front of the router and behind it, in robots' namespaces
/// (fresh per router, so every count starts at 0). Sender side: the TUN's tx_dropped
/// and its queueing discipline's drops (under load the router reads late and the TUN's
/// queue of txqueuelen packets overflows; the router's `sent` counts only what it read).
/// Receiver side: UDP receive-buffer overflows and failed reassemblies.
struct KernelDrops {
  long long tun_tx_dropped = 0, qdisc_drops = 0, udp_rcvbuf_errors = 0, reasm_fails = 0;
  long long before_router() const { return tun_tx_dropped + qdisc_drops; }
};

/// Field `name` of the `proto` lines ("Udp:", "Ip:") of `ns`'s /proc/net/snmp.
long long snmp(const std::string& ns, const std::string& proto, const std::string& name) {
  std::istringstream in(capture("ip netns exec " + ns + " cat /proc/net/snmp"));
  for (std::string head, values; std::getline(in, head) && std::getline(in, values);) {
    if (head.rfind(proto + ":", 0) != 0) continue;
    std::istringstream h(head), v(values);
    for (std::string key, val; h >> key && v >> val;) {
      if (key == name) return std::stoll(val);
    }
  }
  return -1;
}

/// Sender side in robot `from`'s namespace, receiver side in robot `to`'s.
KernelDrops kernel_drops(const Layout& L, int from, int to) {
  KernelDrops d;
  const std::string at = " -n " + L.netns(from) + " -s -j ";
  const auto link = nlohmann::json::parse(capture("ip" + at + "link show dev " + L.tun(from)), nullptr, false);
  if (link.is_array() && !link.empty()) d.tun_tx_dropped = link[0]["stats64"]["tx"].value("dropped", 0LL);
  const auto q = nlohmann::json::parse(capture("tc" + at + "qdisc show dev " + L.tun(from)), nullptr, false);
  if (q.is_array()) {
    for (const auto& e : q) d.qdisc_drops += e.value("drops", 0LL);
  }
  d.udp_rcvbuf_errors = snmp(L.netns(to), "Udp", "RcvbufErrors");
  d.reasm_fails = snmp(L.netns(to), "Ip", "ReasmFails");
  return d;
}

std::string describe(const KernelDrops& d) {
  return "kernel drops: before the router (TUN tx_dropped " + std::to_string(d.tun_tx_dropped) + ", qdisc " +
         std::to_string(d.qdisc_drops) + "), behind it (UDP RcvbufErrors " + std::to_string(d.udp_rcvbuf_errors) +
         ", ReasmFails " + std::to_string(d.reasm_fails) + ")";
}

/// One line of --log-packets: a decision of the router.
struct LoggedPacket {
  int from = 0, to = 0, bytes = 0, ip_id = 0, copies = 0;
};
std::vector<LoggedPacket> read_packet_log(const std::string& path) {
  std::vector<LoggedPacket> out;
  std::ifstream log(path);
  for (std::string line; std::getline(log, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream is(line);
    long long t = 0;
    int proto = 0;
    LoggedPacket p;
    is >> t >> p.from >> p.to >> p.bytes >> proto >> p.ip_id >> p.copies;
    out.push_back(p);
  }
  return out;
}

// 99.9 % two-sided normal approximation of the binomial interval: z = 3.2905.
void expect_binomial(int n, double p, int observed, const char* what) {
  const double mean = n * p, sd = std::sqrt(n * p * (1 - p));
  EXPECT_NEAR(observed, mean, 3.2905 * sd) << what << ": " << observed << " of " << n
                                           << ", expected " << mean << " +- " << 3.2905 * sd;
}

/// one_way() from robot 0's namespace (UDP port 9001) to robot 1's (port 9000) through
/// router `r`: the one-way latencies [ms] of the datagrams received.
std::vector<double> one_way_0_to_1(const RouterProcess& r, int count, std::size_t size, int period_us) {
  const auto& L = r.layout();
  const int rx = ns_udp_socket(L.netns(1), L.address(1), 9000);
  const int tx = ns_udp_socket(L.netns(0), L.address(0), 9001);
  auto lat = one_way(tx, rx, sock_addr(L.address(1), 9000), count, size, period_us);
  ::close(rx);
  ::close(tx);
  return lat;
}

TEST(NetemRouter, UpAndDownLeaveNothingBehind) {
  CEFC_SKIP_UNLESS_NETNS();
  std::string run;
  {
    RouterProcess r(3, {});
    ASSERT_TRUE(r.ready()) << r.log();
    run = r.layout().run;
    const auto ns = cefc::netem::router::list_cefc_netns();
    for (int i = 0; i < 3; ++i)
      EXPECT_NE(std::find(ns.begin(), ns.end(), r.layout().netns(i)), ns.end());
    EXPECT_EQ(r.stop(), 0) << r.log();
  }
  for (const auto& n : cefc::netem::router::list_cefc_netns())
    EXPECT_NE(n.rfind("cefc" + run + "_r", 0), 0u) << n << " left behind";
  struct stat st {};
  EXPECT_NE(::stat(cefc::netem::router::state_path(run).c_str(), &st), 0);
  // `down` of a finished run is a no-op.
  EXPECT_EQ(cefc::netem::router::down_run(run), 0);
}

TEST(NetemRouter, CrashLeavesStateThatDownRemoves) {
  CEFC_SKIP_UNLESS_NETNS();
  const Layout layout(cefc::it::unique_run('z'), 2);
  const pid_t pid = cefc::it::spawn_logged({CEFC_NETEM_EXE, "up", "--robots", "2", "--run", layout.run},
                          "/dev/null");
  const std::string state = cefc::netem::router::state_path(layout.run);
  for (int k = 0; k < 500 && slurp(state).find("\"routing\"") == std::string::npos; ++k)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ::kill(pid, SIGKILL);  // cannot be caught: namespaces and state file stay
  wait_for(pid, 5.0);
  EXPECT_EQ(cefc::netem::router::read_state(state).netns.size(), 2u);
  EXPECT_EQ(cefc::netem::router::down_run(layout.run), 2);
  EXPECT_EQ(cefc::netem::router::down_run(layout.run), 0);
}

TEST(NetemRouter, NoImpairmentAddsLittleLatency) {
  CEFC_SKIP_UNLESS_NETNS();
  RouterProcess r(2, {});
  ASSERT_TRUE(r.ready()) << r.log();
  const auto& L = r.layout();
  const int server = ns_udp_socket(L.netns(1), L.address(1), 9000);
  const int client = ns_udp_socket(L.netns(0), L.address(0), 9001);
  ASSERT_GE(server, 0);
  ASSERT_GE(client, 0);
  const auto routed = ping_pong(client, server, sock_addr(L.address(1), 9000), 2000);
  // Baseline: the same ping-pong over loopback inside robot 0's namespace.
  const int lserver = ns_udp_socket(L.netns(0), "127.0.0.1", 9000);
  const int lclient = ns_udp_socket(L.netns(0), "127.0.0.1", 9001);
  const auto loop = ping_pong(lclient, lserver, sock_addr("127.0.0.1", 9000), 2000);
  for (int fd : {server, client, lserver, lclient}) ::close(fd);
  ASSERT_GE(routed.size(), 1990u);
  const double r50 = percentile(routed, 0.5), r99 = percentile(routed, 0.99);
  const double l50 = percentile(loop, 0.5), l99 = percentile(loop, 0.99);
  std::printf("[ router ] round trip p50 %.1f us p99 %.1f us; loopback p50 %.1f us p99 %.1f us;"
              " added one-way p50 %.1f us\n", r50, r99, l50, l99, (r50 - l50) / 2);
  EXPECT_LT((r50 - l50) / 2, 200.0) << "added one-way latency at p50 [us]";
  EXPECT_EQ(r.stop(), 0);
  const auto c = r.counters();
  EXPECT_GE(c["links"]["0->1"]["written"].get<int>(), 1990);
  EXPECT_EQ(c["links"]["0->1"]["dropped"].get<int>(), 0);
}

TEST(NetemRouter, Delay50msOneWayWithin1msAtP50) {
  CEFC_SKIP_UNLESS_NETNS();
  RouterProcess r(2, {"--default", "delay 50ms"});
  ASSERT_TRUE(r.ready()) << r.log();
  const auto lat = one_way_0_to_1(r, 300, 64, 5000);
  ASSERT_EQ(lat.size(), 300u);
  const double p50 = percentile(lat, 0.5), p99 = percentile(lat, 0.99);
  std::printf("[ router ] delay 50ms: one-way min %.3f p50 %.3f p99 %.3f ms\n",
              *std::min_element(lat.begin(), lat.end()), p50, p99);
  EXPECT_NEAR(p50, 50.0, 1.0);
  EXPECT_GE(*std::min_element(lat.begin(), lat.end()), 50.0);  // never released early
}

// The loss model's decisions are binomial, and the receiver sees exactly what the router
// decided. Counted on what reached the router: under load the kernel drops some datagrams
// in front of it (the TUN's queue overflows while the router waits for a core), which is
// no decision of the model; every datagram is accounted for (sent + those = kN).
TEST(NetemRouter, Loss20PercentWithinBinomialInterval) {
  CEFC_SKIP_UNLESS_NETNS();
  RouterProcess r(2, {"--link", "0->1=loss 20%", "--seed", "7", "--log-packets", "@DIR@/packets.log"});
  ASSERT_TRUE(r.ready()) << r.log();
  const std::string packets = r.dir() + "/packets.log";
  constexpr int kN = 5000;
  const auto lat = one_way_0_to_1(r, kN, 64, 100);
  const KernelDrops kd = kernel_drops(r.layout(), 0, 1);
  EXPECT_EQ(r.stop(), 0);
  const int received = static_cast<int>(lat.size());
  const auto c = r.counters()["links"]["0->1"];
  const int sent = c["sent"].get<int>(), dropped = c["dropped"].get<int>();
  std::printf("[ router ] loss 20%%: %d of %d that reached the router dropped (%.2f %%); %s\n", dropped, sent,
              100.0 * dropped / std::max(sent, 1), describe(kd).c_str());
  EXPECT_EQ(sent + kd.before_router(), kN) << describe(kd);
  ASSERT_GE(sent, kN / 2) << "too few datagrams reached the router to test the model; " << describe(kd);
  expect_binomial(sent, 0.2, dropped, "datagrams dropped by the router");
  // Ground truth: the router's decisions are exactly what the receiver saw.
  EXPECT_EQ(c["written"].get<int>(), sent - dropped);
  EXPECT_EQ(received + kd.udp_rcvbuf_errors, sent - dropped) << describe(kd);
  int lines = 0, zero_copies = 0;
  for (const auto& p : read_packet_log(packets)) {
    if (p.from != 0 || p.to != 1) continue;
    ++lines;
    zero_copies += p.copies == 0;
  }
  EXPECT_EQ(lines, sent);
  EXPECT_EQ(zero_copies, dropped);
}

// A datagram of 3 fragments is delivered exactly when the router passed all 3 (a lost
// fragment loses the datagram): 0.8^3 = 51.2 % of those whose fragments all reached the
// router. Per fragment the decisions are binomial (p = 0.2). The kernel's drops in front
// of the router under load are accounted for, as in Loss20PercentWithinBinomialInterval.
TEST(NetemRouter, Mtu1500LostFragmentLosesTheDatagram) {
  CEFC_SKIP_UNLESS_NETNS();
  RouterProcess r(2, {"--mtu", "1500", "--link", "0->1=loss 20%", "--seed", "11", "--log-packets",
                      "@DIR@/packets.log"});
  ASSERT_TRUE(r.ready()) << r.log();
  const std::string packets = r.dir() + "/packets.log";
  // 4000 B of UDP payload + 8 B header = 3 fragments at MTU 1500 (1480 + 1480 + 1048).
  constexpr int kN = 2000;
  // The ~1000 datagrams with a lost fragment wait in the receiver's reassembly queue
  // (30 s); past net.ipv4.ipfrag_high_thresh (4 MB) the kernel drops fragments of
  // complete ones too (ReasmFails). 256 MB in robot 1's own namespace keeps them all.
  ASSERT_EQ(cefc::netem::router::run_command({"ip", "netns", "exec", r.layout().netns(1), "sysctl", "-q", "-w",
                                              "net.ipv4.ipfrag_high_thresh=268435456"}),
            0);
  const auto lat = one_way_0_to_1(r, kN, 4000, 200);
  const KernelDrops kd = kernel_drops(r.layout(), 0, 1);
  EXPECT_EQ(r.stop(), 0);
  const int received = static_cast<int>(lat.size());
  const auto c = r.counters()["links"]["0->1"];
  const int sent = c["sent"].get<int>(), dropped = c["dropped"].get<int>();
  EXPECT_EQ(sent + kd.before_router(), 3 * kN) << describe(kd);
  // Per datagram (IP id): fragments the router saw, fragments it passed.
  std::map<int, std::pair<int, int>> by_id;
  for (const auto& p : read_packet_log(packets)) {
    if (p.from != 0 || p.to != 1) continue;
    auto& [seen, passed] = by_id[p.ip_id];
    ++seen;
    passed += p.copies > 0;
  }
  int whole = 0, complete = 0;  // all 3 fragments reached the router / and all 3 passed
  for (const auto& [id, f] : by_id) {
    EXPECT_LE(f.first, 3) << "ip id " << id;
    whole += f.first == 3;
    complete += f.second == 3;
  }
  std::printf("[ router ] mtu 1500, loss 20%% per packet: %d of %d fragments dropped; %d of %d datagrams whose "
              "3 fragments reached the router delivered (expected 0.8^3 = 51.2 %%); %s\n",
              dropped, sent, received, whole, describe(kd).c_str());
  ASSERT_GE(whole, kN / 2) << "too few whole datagrams reached the router; " << describe(kd);
  expect_binomial(sent, 0.2, dropped, "fragments dropped by the router");
  expect_binomial(whole, 0.512, complete, "datagrams with all 3 fragments passed");
  // Exactly those were delivered: none with a lost fragment, none of them lost.
  EXPECT_EQ(received + kd.udp_rcvbuf_errors, complete) << describe(kd);
}

TEST(NetemRouter, NonNeighbourPairsHaveTheirOwnLink) {
  CEFC_SKIP_UNLESS_NETNS();
  // 0 and 2 are not chain neighbours: the pair still gets a model, keyed "0->2".
  RouterProcess r(3, {"--link", "0->2=loss 100%"});
  ASSERT_TRUE(r.ready()) << r.log();
  const auto& L = r.layout();
  const int tx = ns_udp_socket(L.netns(0), L.address(0), 9001);
  const int rx1 = ns_udp_socket(L.netns(1), L.address(1), 9000);
  const int rx2 = ns_udp_socket(L.netns(2), L.address(2), 9000);
  const auto to1 = one_way(tx, rx1, sock_addr(L.address(1), 9000), 50, 64, 1000);
  const auto to2 = one_way(tx, rx2, sock_addr(L.address(2), 9000), 50, 64, 1000);
  for (int fd : {tx, rx1, rx2}) ::close(fd);
  EXPECT_EQ(to1.size(), 50u);
  EXPECT_EQ(to2.size(), 0u);
  EXPECT_EQ(r.stop(), 0);
  const auto c = r.counters()["links"];
  EXPECT_EQ(c["0->2"]["sent"].get<int>(), 50);
  EXPECT_EQ(c["0->2"]["dropped"].get<int>(), 50);
  EXPECT_EQ(c["0->2"]["spec"].get<std::string>(), "loss 100%");
}

// ---- real DDS: Debian's ddsperf ping/pong, one per namespace --------------------------

struct DdsPerf {
  double p50_us = NAN;
  int reports = 0;
  bool matched = false;
};

double to_us(double v, const std::string& unit) {
  return unit == "ms" ? v * 1e3 : unit == "s" ? v * 1e6 : unit == "ns" ? v * 1e-3 : v;
}

DdsPerf run_ddsperf(RouterProcess& r, int domain, const std::string& tag) {
  const auto& L = r.layout();
  std::vector<std::string> cfg(2);
  for (int i = 0; i < 2; ++i) {
    cefc::dds::ConfigOptions o;
    o.domain_id = domain;
    o.interface_address = L.address(i);
    o.allow_multicast = false;
    o.peers = {L.address(1 - i)};
    o.participants = 2;
    cfg[static_cast<std::size_t>(i)] = r.dir() + "/cyclone" + std::to_string(i) + "-" + tag + ".xml";
    cefc::dds::write_config_file(cfg[static_cast<std::size_t>(i)], o);
  }
  const std::string pong_out = r.dir() + "/pong-" + tag + ".out";
  const std::string ping_out = r.dir() + "/ping-" + tag + ".out";
  // ddsperf reports once a second "size S mean .. 50% X .." where X is round trip / 2.
  const pid_t pong = cefc::it::spawn_logged({"ip", "netns", "exec", L.netns(1), "env",
                            "CYCLONEDDS_URI=file://" + cfg[1], "ddsperf", "-i",
                            std::to_string(domain), "-D", "7", "pong"}, pong_out);
  const pid_t ping = cefc::it::spawn_logged({"ip", "netns", "exec", L.netns(0), "env",
                            "CYCLONEDDS_URI=file://" + cfg[0], "ddsperf", "-i",
                            std::to_string(domain), "-D", "5", "ping", "20Hz"}, ping_out);
  wait_for(ping, 15.0);
  wait_for(pong, 10.0);
  DdsPerf out;
  const std::string text = slurp(ping_out);
  out.matched = text.find(": new\n") != std::string::npos;  // the peer, not "(self)"
  // "1.000  vm:123 size 12 mean 199.3us min .. 50% 166.756us 90% ..."
  const std::regex line("size \\d+ mean [0-9.]+[a-z]+ min [0-9.]+[a-z]+ 50% ([0-9.]+)([a-z]+)");
  std::vector<double> p50s;
  for (auto it = std::sregex_iterator(text.begin(), text.end(), line); it != std::sregex_iterator(); ++it)
    p50s.push_back(to_us(std::stod((*it)[1]), (*it)[2]));
  out.reports = static_cast<int>(p50s.size());
  if (!p50s.empty()) out.p50_us = percentile(p50s, 0.5);
  return out;
}

TEST(NetemRouter, DdsPerfRoundTripsAndDelay50msAdds100ms) {
  CEFC_SKIP_UNLESS_NETNS();
  if (cefc::netem::router::run_command({"sh", "-c", "command -v ddsperf"}) != 0)
    GTEST_SKIP() << "ddsperf (cyclonedds-tools) is not installed";
  DdsPerf plain, delayed;
  {
    RouterProcess r(2, {});
    ASSERT_TRUE(r.ready()) << r.log();
    plain = run_ddsperf(r, 151, "plain");
  }
  {
    RouterProcess r(2, {"--default", "delay 50ms"});
    ASSERT_TRUE(r.ready()) << r.log();
    delayed = run_ddsperf(r, 152, "delay");
    EXPECT_EQ(r.stop(), 0);
    const auto c = r.counters()["links"];
    EXPECT_GT(c["0->1"]["delayed"].get<int>(), 0);
    EXPECT_GT(c["1->0"]["delayed"].get<int>(), 0);
  }
  std::printf("[ router ] ddsperf ping/pong through the router: RTT/2 p50 %.1f us (%d reports);"
              " with delay 50ms both ways: %.1f us (%d reports)\n", plain.p50_us, plain.reports,
              delayed.p50_us, delayed.reports);
  EXPECT_TRUE(plain.matched);
  EXPECT_TRUE(delayed.matched);
  EXPECT_GE(plain.reports, 2);
  EXPECT_GE(delayed.reports, 2);
  // ddsperf prints half the round trip (a one-way estimate): +100 ms of round trip shows
  // as +50 ms (measured: 0.21 ms -> 51.8 ms quiet; up to 56 ms beside two busy loops,
  // where ddsperf itself waits for a core). The router never releases early
  // (Delay50msOneWayWithin1msAtP50), so the half round trip is at least the 50 ms each
  // way; what a loaded host adds is only more, so the upper bound separates "once each
  // way" from the next wrong answer (twice, or both ways on one link: +100 ms) halfway.
  EXPECT_GE(delayed.p50_us, 50000.0);
  EXPECT_LT(delayed.p50_us - plain.p50_us, 75000.0);
}

// Throughput and added latency for bench/router_bench.sh (not run by ctest).
TEST(NetemRouter, DISABLED_Bench) {
  CEFC_SKIP_UNLESS_NETNS();
  RouterProcess r(2, {});
  ASSERT_TRUE(r.ready()) << r.log();
  const auto& L = r.layout();
  const int server = ns_udp_socket(L.netns(1), L.address(1), 9000);
  const int client = ns_udp_socket(L.netns(0), L.address(0), 9001);
  const auto routed = ping_pong(client, server, sock_addr(L.address(1), 9000), 20000);
  const int lserver = ns_udp_socket(L.netns(0), "127.0.0.1", 9000);
  const int lclient = ns_udp_socket(L.netns(0), "127.0.0.1", 9001);
  const auto loop = ping_pong(lclient, lserver, sock_addr("127.0.0.1", 9000), 20000);
  std::printf("BENCH rtt_router_p50_us %.1f rtt_router_p99_us %.1f rtt_loopback_p50_us %.1f "
              "rtt_loopback_p99_us %.1f\n", percentile(routed, 0.5), percentile(routed, 0.99),
              percentile(loop, 0.5), percentile(loop, 0.99));
  for (std::size_t size : {64u, 1200u}) {
    // Offered as fast as one sender thread goes; delivered rate is what the router moves.
    constexpr int kN = 200000;
    const std::int64_t t0 = monotonic_ns();
    const auto lat = one_way(client, server, sock_addr(L.address(1), 9000), kN, size, 0);
    const double secs = static_cast<double>(monotonic_ns() - t0) * 1e-9 - 0.6;  // idle tail
    std::printf("BENCH size %zu offered %d delivered %zu in %.3f s: %.0f packets/s\n", size, kN,
                lat.size(), secs, static_cast<double>(lat.size()) / secs);
  }
  for (int fd : {server, client, lserver, lclient}) ::close(fd);
}

}  // namespace
