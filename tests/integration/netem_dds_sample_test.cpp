// DDS sample level through cefc-netem: a RobotState publisher (dds_sample_probe pub) in
// robot 0's namespace and a subscriber (dds_sample_probe sub) in robot 1's, each with
// its own make_config_xml (own TUN address, multicast off, peers = both addresses),
// domain 98. Both namespaces share CLOCK_MONOTONIC, so the subscriber measures one-way
// sample latency directly from stamp_ns.
//
// Loss counting: discovery (SPDP/SEDP) crosses the same lossy link, and best-effort data
// has no repair, so samples written before the reader has matched the writer are missing
// for reasons other than the link model. The pub waits for a matched reader, and the test
// counts only ticks after a warm-up of kWarmup ticks and after the first tick received:
// each of those is one UDP datagram (well below the MTU) lost independently with p.
// Needs root and /dev/net/tun; otherwise every case skips with the reason.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "dds/config.hpp"
#include "netem/router/netns.hpp"
#include "tests/integration/netns_support.hpp"
#include "netem/router/topology.hpp"

extern char** environ;

namespace {

using cefc::netem::router::Layout;

constexpr int kDomain = 98;
constexpr int kCount = 400;  // samples at kHz
constexpr int kHz = 50;
constexpr int kWarmup = 25;  // first ticks not counted for loss (0.5 s)

using cefc::it::slurp;
using cefc::it::wait_for;

/// A probe child (`ip netns exec` execs it, so the pid is the probe's); SIGKILLed if
/// still running when it goes out of scope.
struct Child {
  pid_t pid = -1;
  ~Child() {
    if (pid > 0) wait_for(pid, 0.0);
  }
  int wait(double timeout_s) {
    const int rc = wait_for(pid, timeout_s);
    pid = -1;
    return rc;
  }
};

using cefc::it::RouterProcess;

struct Sample {
  long tick;
  double latency_ms;
};

struct Result {
  int pub_rc = -1, sub_rc = -1;
  std::vector<Sample> samples;
  std::string pub_log, sub_log;
};

/// pub in r_0, sub in r_1, kCount samples at kHz.
Result run_probes(RouterProcess& r) {
  const auto& L = r.layout();
  std::vector<std::string> cfg(2);
  for (int i = 0; i < 2; ++i) {
    cefc::dds::ConfigOptions o;
    o.domain_id = kDomain;
    o.interface_address = L.address(i);
    o.allow_multicast = false;
    o.peers = {L.address(0), L.address(1)};
    o.participants = 2;
    cfg[static_cast<std::size_t>(i)] = r.dir() + "/cyclone" + std::to_string(i) + ".xml";
    cefc::dds::write_config_file(cfg[static_cast<std::size_t>(i)], o);
  }
  const std::string out = r.dir() + "/samples.txt";
  Result res;
  Child sub{cefc::it::spawn_logged({"ip", "netns", "exec", L.netns(1), DDS_SAMPLE_PROBE, "sub", "--domain",
                   std::to_string(kDomain), "--config", cfg[1], "--count", std::to_string(kCount),
                   "--timeout", "40", "--out", out}, r.dir() + "/sub.log")};
  Child pub{cefc::it::spawn_logged({"ip", "netns", "exec", L.netns(0), DDS_SAMPLE_PROBE, "pub", "--domain",
                   std::to_string(kDomain), "--config", cfg[0], "--count", std::to_string(kCount),
                   "--hz", std::to_string(kHz)}, r.dir() + "/pub.log")};
  res.pub_rc = pub.wait(45.0);
  res.sub_rc = sub.wait(10.0);
  res.pub_log = slurp(r.dir() + "/pub.log");
  res.sub_log = slurp(r.dir() + "/sub.log");
  std::ifstream f(out);
  for (Sample s{}; f >> s.tick >> s.latency_ms;) {
    s.latency_ms *= 1e-6;  // the file holds ns
    res.samples.push_back(s);
  }
  return res;
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(std::lround(p * static_cast<double>(v.size() - 1)))];
}

void expect_no_namespaces_of(const std::string& run) {
  for (const auto& n : cefc::netem::router::list_cefc_netns())
    EXPECT_NE(n.rfind("cefc" + run + "_r", 0), 0u) << n << " left behind";
}


TEST(NetemDdsSample, Delay50msOneWaySampleLatencyWithin1msAtP50) {
  CEFC_SKIP_UNLESS_NETNS();
  std::string run;
  {
    RouterProcess r(2, {"--link", "0->1=delay 50ms"}, 'd');
    run = r.layout().run;
    ASSERT_TRUE(r.ready()) << r.log();
    const Result res = run_probes(r);
    EXPECT_EQ(res.pub_rc, 0) << res.pub_log;
    EXPECT_EQ(res.sub_rc, 0) << res.sub_log;
    std::vector<double> lat;
    for (const auto& s : res.samples) lat.push_back(s.latency_ms);
    ASSERT_GE(lat.size(), static_cast<std::size_t>(kCount * 9 / 10)) << res.sub_log;
    const double p50 = percentile(lat, 0.5);
    std::printf("[ dds ] delay 50ms on 0->1: %zu of %d samples, one-way min %.3f p50 %.3f "
                "p99 %.3f ms\n", lat.size(), kCount, *std::min_element(lat.begin(), lat.end()),
                p50, percentile(lat, 0.99));
    EXPECT_GE(p50, 50.0);
    EXPECT_LE(p50, 51.0);
    EXPECT_GE(*std::min_element(lat.begin(), lat.end()), 50.0);
    EXPECT_EQ(r.stop(), 0) << r.log();
  }
  expect_no_namespaces_of(run);
}

TEST(NetemDdsSample, Loss20PercentSampleLossWithinBinomialInterval) {
  CEFC_SKIP_UNLESS_NETNS();
  std::string run;
  {
    RouterProcess r(2, {"--link", "0->1=loss 20%", "--seed", "5"}, 'd');
    run = r.layout().run;
    ASSERT_TRUE(r.ready()) << r.log();
    const Result res = run_probes(r);
    EXPECT_EQ(res.pub_rc, 0) << res.pub_log;
    EXPECT_EQ(res.sub_rc, 0) << res.sub_log;
    ASSERT_FALSE(res.samples.empty()) << res.sub_log;
    std::set<long> ticks;
    for (const auto& s : res.samples) ticks.insert(s.tick);
    EXPECT_EQ(ticks.size(), res.samples.size()) << "duplicate ticks";
    // Counted: ticks after the warm-up and after the first one received (matching done).
    const long first = std::max<long>(kWarmup, *ticks.begin() + 1);
    ASSERT_LT(first, kCount - 100) << "matching took too long: first tick " << *ticks.begin();
    const int n = static_cast<int>(kCount - first);
    int lost = 0;
    for (long t = first; t < kCount; ++t) lost += ticks.count(t) == 0 ? 1 : 0;
    // 99.9 % two-sided normal approximation of the binomial interval: z = 3.2905.
    const double p = 0.2, half = 3.2905 * std::sqrt(p * (1 - p) / n);
    const double frac = static_cast<double>(lost) / n;
    std::printf("[ dds ] loss 20%% on 0->1: first tick received %ld; %d of %d counted ticks "
                "missing (%.2f %%), interval %.2f-%.2f %%\n", *ticks.begin(), lost, n,
                100 * frac, 100 * (p - half), 100 * (p + half));
    EXPECT_NEAR(frac, p, half);
    EXPECT_EQ(r.stop(), 0) << r.log();
  }
  expect_no_namespaces_of(run);
}

}  // namespace
