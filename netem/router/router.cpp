#include "netem/router/router.hpp"
#include "runtime/files.hpp"

#include <sys/epoll.h>
#include <sys/signalfd.h>
#include <sys/timerfd.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <system_error>

namespace cefc::netem::router {

namespace {

constexpr std::uint64_t kTagRelease = 1ull << 32, kTagDump = 2ull << 32, kTagSignal = 3ull << 32;
constexpr std::size_t kReadBatch = 64;  // packets per TUN per wake-up, for fairness

[[noreturn]] void fail(const char* what) {
  throw std::system_error(errno, std::generic_category(), what);
}

itimerspec abs_time(std::int64_t ns) {
  itimerspec its{};
  its.it_value.tv_sec = static_cast<time_t>(ns / 1000000000);
  its.it_value.tv_nsec = static_cast<long>(ns % 1000000000);
  return its;
}

// Network takes chain links only; the rest of the --link keys the router keeps.
NetworkConfig chain_config(const RouterOptions& o, int robots) {
  NetworkConfig c;
  c.default_spec = o.default_spec;
  c.seed = o.seed;
  for (const auto& [key, spec] : o.links) {
    const auto [i, j] = parse_any_link_key(key, robots);
    if (i - j == 1 || j - i == 1) c.links[link_key(i, j)] = spec;
  }
  return c;
}

}  // namespace

std::int64_t monotonic_ns() {
  timespec ts{};
  ::clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

std::pair<int, int> parse_any_link_key(const std::string& key, int robots) {
  const auto bad = [&] {
    return std::invalid_argument("--link key \"" + key + "\": expected \"i->j\" with 0 <= i, j < " +
                                 std::to_string(robots) + " and i != j");
  };
  const auto arrow = key.find("->");
  if (arrow == std::string::npos || arrow == 0 || arrow + 2 >= key.size()) throw bad();
  int v[2] = {0, 0};
  const std::string part[2] = {key.substr(0, arrow), key.substr(arrow + 2)};
  for (int k = 0; k < 2; ++k) {
    if (part[k].size() > 3) throw bad();
    for (char c : part[k]) {
      if (c < '0' || c > '9') throw bad();
      v[k] = v[k] * 10 + (c - '0');
    }
  }
  if (v[0] >= robots || v[1] >= robots || v[0] == v[1]) throw bad();
  return {v[0], v[1]};
}

Router::Router(const Layout& layout, std::vector<int> tun_fds, const RouterOptions& options)
    : layout_(layout),
      fds_(std::move(tun_fds)),
      opt_(options),
      net_(chain_config(options, layout.robots), layout.robots - 1),
      default_spec_(parse_spec(options.default_spec)),
      table_(static_cast<std::size_t>(layout.robots * layout.robots), nullptr),
      written_(table_.size(), 0),
      write_errors_(table_.size(), 0),
      buf_(65536) {
  for (const auto& [key, spec] : opt_.links) {
    const auto ij = parse_any_link_key(key, layout_.robots);
    if (ij.first - ij.second != 1 && ij.second - ij.first != 1) {
      try {
        other_specs_[ij] = parse_spec(spec);
      } catch (const std::invalid_argument& e) {
        throw std::invalid_argument("--link \"" + key + "\": " + e.what());
      }
    }
  }
  if (!opt_.log_packets_path.empty()) {
    log_ = std::fopen(opt_.log_packets_path.c_str(), "w");
    if (!log_) fail(("open " + opt_.log_packets_path).c_str());
    std::fputs("# t_ns from to bytes proto ip_id copies release_delay_ns...\n", log_);
  }
  epfd_ = ::epoll_create1(EPOLL_CLOEXEC);
  release_tfd_ = ::timerfd_create(CLOCK_MONOTONIC, TFD_NONBLOCK | TFD_CLOEXEC);
  dump_tfd_ = ::timerfd_create(CLOCK_MONOTONIC, TFD_NONBLOCK | TFD_CLOEXEC);
  if (epfd_ < 0 || release_tfd_ < 0 || dump_tfd_ < 0) fail("epoll/timerfd");
  for (std::size_t i = 0; i < fds_.size(); ++i) {
    epoll_event ev{};
    ev.events = EPOLLIN;
    ev.data.u64 = i;
    if (::epoll_ctl(epfd_, EPOLL_CTL_ADD, fds_[i], &ev) < 0) fail("epoll_ctl tun");
  }
  epoll_event ev{};
  ev.events = EPOLLIN;
  ev.data.u64 = kTagRelease;
  if (::epoll_ctl(epfd_, EPOLL_CTL_ADD, release_tfd_, &ev) < 0) fail("epoll_ctl timer");
  ev.data.u64 = kTagDump;
  if (::epoll_ctl(epfd_, EPOLL_CTL_ADD, dump_tfd_, &ev) < 0) fail("epoll_ctl timer");
  t0_ns_ = monotonic_ns();
  if (opt_.counters_interval_s > 0) {
    const auto period = static_cast<std::int64_t>(opt_.counters_interval_s * 1e9);
    itimerspec its{};
    its.it_value.tv_sec = static_cast<time_t>(period / 1000000000);
    its.it_value.tv_nsec = static_cast<long>(period % 1000000000);
    its.it_interval = its.it_value;
    ::timerfd_settime(dump_tfd_, 0, &its, nullptr);
  }
}

Router::~Router() {
  if (log_) std::fclose(log_);
  for (int fd : {epfd_, release_tfd_, dump_tfd_})
    if (fd >= 0) ::close(fd);
}

LinkModel& Router::model(int from, int to) {
  LinkModel*& slot = table_[static_cast<std::size_t>(from * layout_.robots + to)];
  if (slot) return *slot;
  if (from - to == 1 || to - from == 1) {
    slot = &net_.link(from, to);
  } else {
    const auto it = other_specs_.find({from, to});
    auto m = std::make_unique<LinkModel>(it != other_specs_.end() ? it->second : default_spec_,
                                         opt_.seed, from, to);
    slot = m.get();
    others_[{from, to}] = std::move(m);
  }
  return *slot;
}

int Router::run(int signal_fd) {
  epoll_event sev{};
  sev.events = EPOLLIN;
  sev.data.u64 = kTagSignal;
  if (::epoll_ctl(epfd_, EPOLL_CTL_ADD, signal_fd, &sev) < 0) fail("epoll_ctl signalfd");
  epoll_event evs[64];
  for (;;) {
    const int n = ::epoll_wait(epfd_, evs, 64, -1);
    if (n < 0) {
      if (errno == EINTR) continue;
      fail("epoll_wait");
    }
    for (int k = 0; k < n; ++k) {
      const std::uint64_t tag = evs[k].data.u64;
      if (tag == kTagSignal) {
        signalfd_siginfo si{};
        if (::read(signal_fd, &si, sizeof si) != static_cast<ssize_t>(sizeof si)) continue;
        ::epoll_ctl(epfd_, EPOLL_CTL_DEL, signal_fd, nullptr);
        return static_cast<int>(si.ssi_signo);
      }
      if (tag == kTagRelease) {
        std::uint64_t expirations = 0;
        if (::read(release_tfd_, &expirations, sizeof expirations) < 0) {
        }
        armed_ns_ = -1;
      } else if (tag == kTagDump) {
        std::uint64_t expirations = 0;
        if (::read(dump_tfd_, &expirations, sizeof expirations) < 0) {
        }
        dump_counters();
        if (log_) std::fflush(log_);
      } else {
        read_tun(static_cast<int>(tag), monotonic_ns());
      }
    }
    flush_due(monotonic_ns());
    arm_release_timer();
  }
}

void Router::read_tun(int i, std::int64_t now_ns) {
  for (std::size_t k = 0; k < kReadBatch; ++k) {
    const ssize_t len = ::read(fds_[static_cast<std::size_t>(i)], buf_.data(), buf_.size());
    if (len < 0) {
      if (errno != EAGAIN && errno != EINTR) ++read_errors_;
      return;
    }
    handle_packet(i, buf_.data(), static_cast<std::size_t>(len), now_ns);
  }
}

void Router::handle_packet(int from, const std::uint8_t* p, std::size_t len, std::int64_t now_ns) {
  if (len < 20 || (p[0] >> 4) != 4) {
    ++non_ipv4_;
    return;
  }
  const auto to = layout_.robot_of(p + 16);
  if (!to || *to == from) {
    ++unknown_dst_;  // broadcast, multicast, outside the subnet, or itself
    return;
  }
  const double now_s = static_cast<double>(now_ns - t0_ns_) * 1e-9;
  const Decision d = (from - *to == 1 || *to - from == 1)
                         ? net_.decide(from, *to, now_s, len)
                         : model(from, *to).decide(now_s, len);
  if (log_) {
    std::fprintf(log_, "%lld %d %d %zu %u %u %zu", static_cast<long long>(now_ns), from, *to,
                 len, static_cast<unsigned>(p[9]),
                 static_cast<unsigned>(p[4] << 8 | p[5]), d.size());
    for (const auto& c : d) std::fprintf(log_, " %lld", static_cast<long long>(c.delay_s * 1e9 + 0.5));
    std::fputc('\n', log_);
  }
  for (const auto& c : d) {
    if (heap_.size() >= opt_.max_queued) {
      ++router_drops_;
      continue;
    }
    // release_ns is relative to t0 (decide's time origin); the heap is CLOCK_MONOTONIC.
    const std::int64_t release = t0_ns_ + c.release_ns;
    heap_.push(Queued{release < now_ns ? now_ns : release, seq_++, *to, from,
                      std::vector<std::uint8_t>(p, p + len)});
  }
}

void Router::flush_due(std::int64_t now_ns) {
  while (!heap_.empty() && heap_.top().release_ns <= now_ns) {
    const Queued& q = heap_.top();
    const auto slot = static_cast<std::size_t>(q.from * layout_.robots + q.to);
    if (::write(fds_[static_cast<std::size_t>(q.to)], q.data.data(), q.data.size()) ==
        static_cast<ssize_t>(q.data.size()))
      ++written_[slot];
    else
      ++write_errors_[slot];
    heap_.pop();
  }
}

void Router::arm_release_timer() {
  if (heap_.empty()) return;  // a stale expiry only causes one empty flush
  const std::int64_t next = heap_.top().release_ns;
  if (next == armed_ns_) return;
  const itimerspec its = abs_time(next);
  ::timerfd_settime(release_tfd_, TFD_TIMER_ABSTIME, &its, nullptr);
  armed_ns_ = next;
}

std::string Router::counters_json() const {
  std::map<std::string, LinkCounters> all = net_.counters();
  for (const auto& [ij, m] : others_) all[link_key(ij.first, ij.second)] = m->counters();
  std::ostringstream os;
  os << "{\"run\": \"" << layout_.run << "\", \"uptime_s\": "
     << static_cast<double>(monotonic_ns() - t0_ns_) * 1e-9 << ", \"robots\": " << layout_.robots
     << ", \"default_spec\": \"" << opt_.default_spec << "\", \"links\": {";
  bool first = true;
  for (const auto& [key, c] : all) {
    const auto [i, j] = parse_any_link_key(key, layout_.robots);
    const auto slot = static_cast<std::size_t>(i * layout_.robots + j);
    const LinkModel* m = table_[slot];
    if (!m && (i - j == 1 || j - i == 1)) m = &net_.link(i, j);
    os << (first ? "" : ", ") << "\"" << key << "\": {\"spec\": \""
       << (m ? m->spec().text : std::string()) << "\", \"sent\": " << c.sent
       << ", \"delivered\": " << c.delivered << ", \"dropped\": " << c.dropped
       << ", \"limit_drops\": " << c.limit_drops << ", \"duplicated\": " << c.duplicated
       << ", \"reordered\": " << c.reordered << ", \"delayed\": " << c.delayed
       << ", \"corrupted\": " << c.corrupted << ", \"written\": " << written_[slot]
       << ", \"write_errors\": " << write_errors_[slot] << "}";
    first = false;
  }
  os << "}, \"queued\": " << heap_.size() << ", \"unknown_destination\": " << unknown_dst_
     << ", \"non_ipv4\": " << non_ipv4_ << ", \"router_queue_drops\": " << router_drops_
     << ", \"read_errors\": " << read_errors_ << "}\n";
  return os.str();
}

void Router::dump_counters() const {
  if (opt_.counters_path.empty()) return;
  try {
    runtime::write_file_atomic(opt_.counters_path, counters_json());
  } catch (const std::exception&) {
    // the next flush tries again; the run does not depend on this file
  }
}

}  // namespace cefc::netem::router
