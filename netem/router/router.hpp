// The star router: one thread, epoll over every robot's TUN fd, a signalfd and two
// timerfds (CLOCK_MONOTONIC, TFD_TIMER_ABSTIME: the release timer at the earliest queued
// packet with ns resolution, and the periodic counters dump). Per IPv4 packet read from
// robot i's TUN: destination address -> robot j (unknown or own address: dropped and
// counted), decide(i, j, now, length) on the directed link i -> j, each delivery queued
// in a min-heap on (release time, arrival order), written unchanged to j's TUN when due.
//
// Links: chain neighbours (|i - j| == 1) use netem::Network; any other pair (DDS
// discovery talks to every peer) gets its own LinkModel keyed by the pair with the same
// seed derivation, spec = --link "i->j" if given, else the default spec.
// The model enforces the queue limit per link (packets still queued >= limit: drop);
// the router also caps its whole heap at max_queued packets (counted as router drops).
#pragma once

#include <cstdint>
#include <cstdio>
#include <map>
#include <memory>
#include <queue>
#include <string>
#include <vector>

#include "netem/network.hpp"
#include "netem/router/topology.hpp"

namespace cefc::netem::router {

struct RouterOptions {
  std::string default_spec;
  std::map<std::string, std::string> links;  ///< "i->j" -> spec, any pair of robots
  std::uint64_t seed = 0;
  std::string counters_path;                 ///< "" = none
  double counters_interval_s = 1.0;
  std::string log_packets_path;              ///< "" = none
  std::size_t max_queued = 1u << 18;
};

/// Parses "i->j" for 0 <= i, j < robots, i != j. Throws std::invalid_argument.
std::pair<int, int> parse_any_link_key(const std::string& key, int robots);

class Router {
 public:
  /// tun_fds[i] is robot i's TUN (non-blocking). Throws std::invalid_argument on bad
  /// specs or keys.
  Router(const Layout& layout, std::vector<int> tun_fds, const RouterOptions& options);
  ~Router();
  Router(const Router&) = delete;
  Router& operator=(const Router&) = delete;

  /// Routes until signal_fd (a signalfd) is readable. Returns the signal number.
  int run(int signal_fd);

  /// {"run": .., "uptime_s": .., "links": {"0->1": {sent, delivered, dropped, ...,
  /// "written": .., "write_errors": ..}}, "unknown_destination": .., ...}
  std::string counters_json() const;
  /// Writes counters_json() to options.counters_path atomically (no-op without a path).
  void dump_counters() const;

 private:
  struct Queued {
    std::int64_t release_ns;  // CLOCK_MONOTONIC
    std::uint64_t seq;
    int to;
    int from;
    std::vector<std::uint8_t> data;
  };
  struct Later {
    bool operator()(const Queued& a, const Queued& b) const {
      return a.release_ns != b.release_ns ? a.release_ns > b.release_ns : a.seq > b.seq;
    }
  };

  LinkModel& model(int from, int to);
  void read_tun(int i, std::int64_t now_ns);
  void handle_packet(int from, const std::uint8_t* p, std::size_t len, std::int64_t now_ns);
  void flush_due(std::int64_t now_ns);
  void arm_release_timer();

  Layout layout_;
  std::vector<int> fds_;
  RouterOptions opt_;
  Network net_;
  Spec default_spec_;
  std::map<std::pair<int, int>, Spec> other_specs_;
  std::map<std::pair<int, int>, std::unique_ptr<LinkModel>> others_;
  std::vector<LinkModel*> table_;        // [from * robots + to], lazily filled
  std::vector<std::uint64_t> written_, write_errors_;
  std::uint64_t unknown_dst_ = 0, non_ipv4_ = 0, router_drops_ = 0, read_errors_ = 0;
  std::priority_queue<Queued, std::vector<Queued>, Later> heap_;
  std::uint64_t seq_ = 0;
  std::int64_t t0_ns_ = 0;
  std::int64_t armed_ns_ = -1;
  int epfd_ = -1, release_tfd_ = -1, dump_tfd_ = -1;
  std::FILE* log_ = nullptr;
  std::vector<std::uint8_t> buf_;
};

/// CLOCK_MONOTONIC [ns].
std::int64_t monotonic_ns();

}  // namespace cefc::netem::router
