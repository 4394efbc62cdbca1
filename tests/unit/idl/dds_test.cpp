// The DDS layer over loopback. Each test case has its own domain (215-229) and every
// participant runs on the generated loopback config (test_support.hpp).
#include <dds/dds.h>  // dds_get_parent: the lifetime tests look behind the layer
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cstdlib>
#include <memory>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "idl/adapter.hpp"
#include "dds/dds.hpp"
#include "daemon/options.hpp"
#include "runtime/options.hpp"
#include "idl/wire.hpp"
#include "test_support.hpp"

extern char** environ;

namespace cefc::dds {
namespace {

using namespace std::chrono_literals;
using test::bits;
using test::eventually;
using test::loopback_config;
using namespace cefc::idl;
using agent::CommandSample;
using agent::PoseSample;
using agent::StateSample;
using agent::TickSample;

// Takes one valid sample within timeout (polling, bounded).
template <class R, class P>
bool take_within(const R& reader, P& out, std::chrono::milliseconds timeout = 3s) {
  return eventually(
      [&] {
        SampleInfo info;
        return reader.take_one(out, info) == 1 && info.valid_data;
      },
      timeout);
}

// A child process running idl_dds_peer; killed (by its pid) if still running at the end.
class Peer {
 public:
  Peer(const std::string& mode, int domain) {
    const std::string d = std::to_string(domain);
    std::string path = CEFC_IDL_DDS_PEER;
    std::vector<char*> argv = {path.data(), const_cast<char*>(mode.c_str()),
                               const_cast<char*>(d.c_str()), nullptr};
    if (posix_spawn(&pid_, path.c_str(), nullptr, nullptr, argv.data(), environ) != 0) pid_ = -1;
  }
  ~Peer() {
    if (pid_ > 0 && !exited_) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
  }
  bool started() const { return pid_ > 0; }
  /// The exit code, or -1 if it did not exit within timeout.
  int wait_exit(std::chrono::milliseconds timeout) {
    int status = 0;
    const bool done = eventually([&] { return waitpid(pid_, &status, WNOHANG) == pid_; }, timeout);
    if (!done) return -1;
    exited_ = true;
    return WIFEXITED(status) ? WEXITSTATUS(status) : -2;
  }

 private:
  pid_t pid_ = -1;
  bool exited_ = false;
};

// ---------------------------------------------------------------------------------
TEST(DdsRoundTrip, EveryPlainTypeKeepsItsBits) {
  constexpr int kDomain = 215;
  Participant pw(kDomain, loopback_config(kDomain));
  Participant pr(kDomain, loopback_config(kDomain));
  const Qos qos = Qos::lockstep();

  StateTopic st_w(pw), st_r(pr);
  Publisher pub(pw, {robot_partition(2)});
  Subscriber sub(pr, {robot_partition(2)});
  StateWriter sw(pub, st_w, qos);
  StateReader sr(sub, st_r, qos);
  PoseTopic pt_w(pw), pt_r(pr);
  PoseWriter pwr(pub, pt_w, qos);
  PoseReader prd(sub, pt_r, qos);
  CommandTopic ct_w(pw), ct_r(pr);
  CommandWriter cw(pub, ct_w, qos);
  CommandReader cr(sub, ct_r, qos);
  TickTopic tt_w(pw), tt_r(pr);
  TickWriter tw(pw, tt_w, qos);
  TickReader tr(pr, tt_r, qos);
  ASSERT_EQ(sr.wait_for_writers(1, 3s), 1);
  ASSERT_EQ(prd.wait_for_writers(1, 3s), 1);
  ASSERT_EQ(cr.wait_for_writers(1, 3s), 1);
  ASSERT_EQ(tr.wait_for_writers(1, 3s), 1);

  StateSample s;
  s.robot_id = 2;
  s.tick = 1234567890123LL;
  s.stamp_ns = monotonic_ns();
  s.pose = {-0.0, std::numeric_limits<double>::denorm_min(), 3.141592653589793};
  s.v = {0.1, -1.0 / 3.0};
  s.e = {std::bit_cast<double>(0x7ff8000000000abcULL), 1e300};
  s.E = {-std::numeric_limits<double>::infinity(), 2.5};
  s.q = 5.000000000000001;
  ASSERT_EQ(sw.write(s), kRetOk);
  StateSample s2;
  ASSERT_TRUE(take_within(sr, s2));
  EXPECT_EQ(s2.robot_id, s.robot_id);
  EXPECT_EQ(s2.tick, s.tick);
  EXPECT_EQ(s2.stamp_ns, s.stamp_ns);
  EXPECT_EQ(bits(s2.pose.x), bits(s.pose.x));
  EXPECT_EQ(bits(s2.pose.y), bits(s.pose.y));
  EXPECT_EQ(bits(s2.pose.theta), bits(s.pose.theta));
  EXPECT_EQ(bits(s2.v.x()), bits(s.v.x()));
  EXPECT_EQ(bits(s2.v.y()), bits(s.v.y()));
  EXPECT_EQ(bits(s2.e.x()), bits(s.e.x()));
  EXPECT_EQ(bits(s2.e.y()), bits(s.e.y()));
  EXPECT_EQ(bits(s2.E.x()), bits(s.E.x()));
  EXPECT_EQ(bits(s2.E.y()), bits(s.E.y()));
  EXPECT_EQ(bits(s2.q), bits(s.q));

  PoseSample p;
  p.robot_id = 2;
  p.tick = 9;
  p.stamp_ns = 11;
  p.pose = {1.0 / 7.0, -2.0 / 9.0, 0.7};
  p.v = {1e-310, -0.0};
  ASSERT_EQ(pwr.write(p), kRetOk);
  PoseSample p2;
  ASSERT_TRUE(take_within(prd, p2));
  EXPECT_EQ(p2.tick, 9);
  EXPECT_EQ(p2.stamp_ns, 11);
  EXPECT_EQ(bits(p2.pose.x), bits(p.pose.x));
  EXPECT_EQ(bits(p2.pose.y), bits(p.pose.y));
  EXPECT_EQ(bits(p2.pose.theta), bits(p.pose.theta));
  EXPECT_EQ(bits(p2.v.x()), bits(p.v.x()));
  EXPECT_EQ(bits(p2.v.y()), bits(p.v.y()));

  CommandSample c;
  c.robot_id = 2;
  c.tick = 8;
  c.stamp_ns = 12;
  c.v_world = {0.3, -0.4};
  c.omega = -0.05;
  ASSERT_EQ(cw.write(c), kRetOk);
  CommandSample c2;
  ASSERT_TRUE(take_within(cr, c2));
  EXPECT_EQ(bits(c2.v_world.x()), bits(c.v_world.x()));
  EXPECT_EQ(bits(c2.v_world.y()), bits(c.v_world.y()));
  EXPECT_EQ(bits(c2.omega), bits(c.omega));

  const TickSample t{77, core::step_time(77, 0.02), 13, true};
  ASSERT_EQ(tw.write(t), kRetOk);
  TickSample t2;
  ASSERT_TRUE(take_within(tr, t2));
  EXPECT_EQ(t2.tick, 77);
  EXPECT_EQ(bits(t2.t), bits(t.t));
  EXPECT_EQ(t2.stamp_ns, 13);
  EXPECT_TRUE(t2.stop);
}

TEST(DdsRoundTrip, WireTypesIntoCallerBufferReadThenTake) {
  constexpr int kDomain = 216;
  Participant p(kDomain, loopback_config(kDomain));
  Topic<RobotStateMsg> topic(p);
  const Qos qos = Qos().reliable().keep_all();
  Writer<RobotStateMsg> w(p, topic, qos);
  Reader<RobotStateMsg> r(p, topic, qos);
  ASSERT_EQ(r.wait_for_writers(1, 3s), 1);
  // Keyed by robot_id: 5 instances, one sample each.
  for (int i = 0; i < 5; ++i) {
    RobotStateMsg m{};
    m.robot_id = i;
    m.tick = 100 + i;
    m.q = 0.5 * i;
    ASSERT_EQ(w.write(m, Time{1000000000LL} * (i + 1)), kRetOk);
  }
  std::array<RobotStateMsg, 8> buf{};
  std::array<SampleInfo, 8> infos{};
  ASSERT_TRUE(eventually([&] { return r.read(buf, infos) == 5; }));
  // read leaves them: take gets the same five, with source timestamps as written.
  ASSERT_EQ(r.take(buf, infos), 5);
  std::set<int> ids;
  for (std::size_t j = 0; j < 5; ++j) {
    EXPECT_TRUE(infos[j].valid_data);
    EXPECT_EQ(buf[j].tick, 100 + buf[j].robot_id);
    EXPECT_EQ(infos[j].source_timestamp, 1000000000LL * (buf[j].robot_id + 1));
    ids.insert(buf[j].robot_id);
  }
  EXPECT_EQ(ids.size(), 5u);
  EXPECT_EQ(r.take(buf, infos), 0);
  // A buffer smaller than what is there gets a prefix, never an overrun.
  for (int i = 0; i < 3; ++i) {
    RobotStateMsg m{};
    m.robot_id = 10 + i;
    w.write(m);
  }
  ASSERT_TRUE(eventually([&] { return r.read(buf, infos) == 3; }));
  EXPECT_EQ(r.take(std::span(buf).first(2), infos), 2);
  EXPECT_EQ(r.take(buf, infos), 1);
}

// ---------------------------------------------------------------------------------
// Agent i reads robot/<i-1> and robot/<i+1> and must not match anyone else.
TEST(DdsPartitions, ReaderInRobot1And3MatchesOnlyThoseWritersInProcess) {
  constexpr int kDomain = 217;
  Participant pw(kDomain, loopback_config(kDomain));
  Participant pr(kDomain, loopback_config(kDomain));
  StateTopic tw(pw), tr(pr);
  const Qos qos = Qos::lockstep();
  std::vector<Publisher> pubs;
  std::vector<StateWriter> writers;
  for (int i : {1, 3, 5}) {
    pubs.emplace_back(pw, std::vector<std::string>{robot_partition(i)});
    writers.emplace_back(pubs.back(), tw, qos);
  }
  Subscriber sub13(pr, {robot_partition(1), robot_partition(3)});
  Subscriber sub5(pr, {robot_partition(5)});
  StateReader r13(sub13, tr, qos);
  StateReader probe5(sub5, tr, qos);  // proves the robot/5 writer has been discovered
  ASSERT_TRUE(eventually([&] {
    return r13.matched_publications().size() >= 2 && probe5.matched_publications().size() >= 1;
  }));
  const auto matched = r13.matched_publications();
  ASSERT_EQ(matched.size(), 2u);
  std::set<std::string> parts;
  for (auto ih : matched) {
    const auto info = r13.matched_publication(ih);
    ASSERT_TRUE(info.has_value());
    EXPECT_EQ(info->topic_name, "cefc_RobotState");
    EXPECT_EQ(info->type_name, "cefc_msgs::RobotState");
    ASSERT_EQ(info->partitions.size(), 1u);
    parts.insert(info->partitions[0]);
  }
  EXPECT_EQ(parts, (std::set<std::string>{"robot/1", "robot/3"}));
  EXPECT_FALSE(r13.matched_publication(probe5.matched_publications()[0]).has_value());

  // Data follows the matching: robot 5's sample never reaches r13.
  for (std::size_t k = 0; k < 3; ++k) {
    StateSample s;
    s.robot_id = std::array{1, 3, 5}[k];
    ASSERT_EQ(writers[k].write(s), kRetOk);
  }
  StateSample got5;
  ASSERT_TRUE(take_within(probe5, got5));
  EXPECT_EQ(got5.robot_id, 5);
  std::set<int> ids;
  ASSERT_TRUE(eventually([&] {
    StateSample s;
    SampleInfo info;
    while (r13.take_one(s, info) == 1) ids.insert(s.robot_id);
    return ids.size() >= 2;
  }));
  EXPECT_EQ(ids, (std::set<int>{1, 3}));
}

TEST(DdsPartitions, AcrossProcessesOverLoopbackUnicast) {
  constexpr int kDomain = 218;
  const auto t0 = std::chrono::steady_clock::now();
  Peer peer("partitions", kDomain);
  ASSERT_TRUE(peer.started());
  Participant p(kDomain, loopback_config(kDomain));
  StateTopic topic(p);
  const Qos qos = Qos::lockstep().durability(Durability::kTransientLocal);
  Subscriber sub13(p, {robot_partition(1), robot_partition(3)});
  Subscriber sub5(p, {robot_partition(5)});
  StateReader r13(sub13, topic, qos);
  StateReader probe5(sub5, topic, qos);
  ASSERT_TRUE(eventually([&] {
    return r13.matched_publications().size() >= 2 && probe5.matched_publications().size() >= 1;
  }));
  const double match_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  RecordProperty("discovery_ms", std::to_string(match_ms));
  std::printf("cross-process spawn + discovery + match: %.1f ms\n", match_ms);
  EXPECT_EQ(r13.matched_publications().size(), 2u);
  std::set<int> ids;
  ASSERT_TRUE(eventually([&] {  // transient-local: the samples written before we matched
    StateSample s;
    SampleInfo info;
    while (r13.take_one(s, info) == 1) {
      if (info.valid_data) ids.insert(s.robot_id);
    }
    return ids.size() >= 2;
  }));
  EXPECT_EQ(ids, (std::set<int>{1, 3}));
  for (auto ih : r13.matched_publications()) {
    const auto info = r13.matched_publication(ih);
    ASSERT_TRUE(info.has_value());
    ASSERT_EQ(info->partitions.size(), 1u);
    EXPECT_TRUE(info->partitions[0] == "robot/1" || info->partitions[0] == "robot/3");
  }

  TickTopic ticks(p);
  TickWriter stop(p, ticks, Qos::lockstep());
  ASSERT_EQ(stop.wait_for_readers(1, 3s), 1);
  ASSERT_EQ(stop.write(TickSample{1, 0.0, monotonic_ns(), true}), kRetOk);
  EXPECT_EQ(peer.wait_exit(3s), 0);  // a clean shutdown, not a timeout or a crash
}

TEST(DdsLatency, CrossProcessRoundTripOnLoopback) {
  constexpr int kDomain = 226;
  Peer peer("pong", kDomain);
  ASSERT_TRUE(peer.started());
  Participant p(kDomain, loopback_config(kDomain));
  TickTopic ping(p, {}, "cefc_test_ping");
  TickTopic pong(p, {}, "cefc_test_pong");
  TickWriter w(p, ping, Qos::lockstep());
  TickReader r(p, pong, Qos::lockstep());
  ASSERT_EQ(w.wait_for_readers(1, 4s), 1);
  ASSERT_EQ(r.wait_for_writers(1, 4s), 1);
  ReadCondition data(r);
  WaitSet ws(p);
  ws.attach(data, 1);
  constexpr int kRounds = 500;
  std::vector<double> rtt_us;
  for (int k = 0; k < kRounds; ++k) {
    const auto t0 = std::chrono::steady_clock::now();
    ASSERT_EQ(w.write(TickSample{k, 0.0, monotonic_ns(), false}), kRetOk);
    bool got = false;
    while (!got) {
      ASSERT_GT(ws.wait(1s), 0) << "no pong for round " << k;
      TickSample t;
      SampleInfo info;
      while (r.take_one(t, info) == 1) got = got || (info.valid_data && t.tick == k);
    }
    rtt_us.push_back(
        std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
  }
  // The first round can wait for the peer's writer to finish matching our reader
  // (discovery completes on each side independently): report it apart.
  const double first = rtt_us.front();
  rtt_us.erase(rtt_us.begin());
  std::sort(rtt_us.begin(), rtt_us.end());
  const std::size_t n = rtt_us.size();
  const double median = rtt_us[n / 2], p99 = rtt_us[n * 99 / 100];
  std::printf("round trip over loopback: first %.1f us; next %zu: median %.1f us, p99 %.1f us, "
              "max %.1f us\n", first, n, median, p99, rtt_us.back());
  RecordProperty("rtt_median_us", std::to_string(median));
  RecordProperty("rtt_p99_us", std::to_string(p99));
  EXPECT_LT(median, 5000.0);  // a lockstep step costs a few of these
  ASSERT_EQ(w.write(TickSample{-1, 0.0, 0, true}), kRetOk);
  EXPECT_EQ(peer.wait_exit(3s), 0);
}

// ---------------------------------------------------------------------------------
std::string what_of(const auto& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "no exception";
}

TEST(DdsErrors, BadConfigThrowsWithWhatAndRetcodeText) {
  constexpr int kDomain = 219;
  // The rejected config is the loopback one plus an unknown element, so that even a
  // Cyclone that accepted it would stay on 127.0.0.1 without multicast.
  const std::string bad = [] {
    std::string x = loopback_config(kDomain);
    const auto at = x.find("<General>");
    return x.insert(at + 9, "<NoSuchOption>1</NoSuchOption>");
  }();
  ASSERT_NE(bad.find("<General><NoSuchOption>1</NoSuchOption>"), std::string::npos) << bad;
  ASSERT_NE(bad.find("<AllowMulticast>false</AllowMulticast>"), std::string::npos) << bad;
  const std::string msg = what_of([&bad] { Participant p(kDomain, bad); });
  EXPECT_NE(msg.find("cannot create domain 219"), std::string::npos) << msg;
  EXPECT_NE(msg.find(retcode_text(kRetError)), std::string::npos) << msg;
  EXPECT_THROW(Participant(kDomain, "<CycloneDDS><Domain"), std::runtime_error);
  // Cyclone would ignore a config for another domain and run on its defaults.
  const std::string other = what_of([] { Participant p(kDomain, loopback_config(42)); });
  EXPECT_NE(other.find("Domain Id \"42\""), std::string::npos) << other;
  EXPECT_THROW(Participant(231), std::invalid_argument);
  EXPECT_THROW(Participant(-1), std::invalid_argument);
  // After the failures the domain id is still free for a good config.
  Participant ok(kDomain, loopback_config(kDomain));
  EXPECT_GT(ok.handle(), 0);
}

TEST(DdsErrors, OneConfigPerDomainPerProcess) {
  constexpr int kDomain = 220;
  Participant a(kDomain, loopback_config(kDomain, 4));
  Participant b(kDomain, loopback_config(kDomain, 4));  // same XML: shares the domain
  const std::string msg = what_of([] { Participant c(kDomain, loopback_config(kDomain, 9)); });
  EXPECT_NE(msg.find("different config"), std::string::npos) << msg;
  // An empty config means the generated default for that domain, never Cyclone's.
  constexpr int kOther = 228;
  Participant d(kOther);
  ConfigOptions o;
  o.domain_id = kOther;
  Participant e(kOther, make_config_xml(o));
  EXPECT_GT(e.handle(), 0);
}

TEST(DdsErrors, EntityCreationErrorsNameTheEntity) {
  constexpr int kDomain = 221;
  Participant p(kDomain, loopback_config(kDomain));
  const std::string msg = what_of([&] { TickTopic bad(p, {}, "bad*name"); });
  EXPECT_NE(msg.find("cannot create topic \"bad*name\""), std::string::npos) << msg;
  EXPECT_NE(msg.find(retcode_text(kRetBadParameter)), std::string::npos) << msg;
  EXPECT_THROW(Qos().keep_last(0), std::invalid_argument);
}

// ---------------------------------------------------------------------------------
TEST(DdsLoans, ReturnedAutomaticallyAndNeverExhausted) {
  constexpr int kDomain = 222;
  Participant p(kDomain, loopback_config(kDomain));
  Topic<TickMsg> topic(p);
  const Qos qos = Qos().reliable().keep_all();
  Writer<TickMsg> w(p, topic, qos);
  auto r = std::make_unique<Reader<TickMsg>>(p, topic, qos);
  ASSERT_EQ(r->wait_for_writers(1, 3s), 1);
  const auto write = [&](std::int64_t k) {
    TickMsg m{};
    m.tick = k;
    m.t = 0.02 * static_cast<double>(k);
    return w.write(m);
  };
  for (int k = 0; k < 5; ++k) ASSERT_EQ(write(k), kRetOk);
  {
    Loan<TickMsg> loan = r->take_loan();
    ASSERT_TRUE(eventually([&] {
      if (loan.size() < 5) loan = r->take_loan();  // move-assign returns the old loan
      return loan.size() == 5;
    }));
    std::int64_t k = 0;
    for (const auto& [sample, info] : loan) {
      EXPECT_TRUE(info.valid_data);
      EXPECT_EQ(sample.tick, k++);
    }
  }
  // Many loans, one at a time and several held at once: none may leak or run out.
  for (int k = 0; k < 5000; ++k) {
    ASSERT_EQ(write(k), kRetOk);
    Loan<TickMsg> l = r->take_loan(1);
    ASSERT_EQ(l.status(), 1) << "iteration " << k;
    ASSERT_EQ(l[0].tick, k);
  }
  for (int k = 0; k < 3; ++k) ASSERT_EQ(write(k), kRetOk);
  Loan<TickMsg> a = r->read_loan(1);
  Loan<TickMsg> b = r->read_loan();
  Loan<TickMsg> c = r->take_loan(2);
  EXPECT_EQ(a.size(), 1u);
  EXPECT_EQ(b.size(), 3u);
  EXPECT_EQ(c.size(), 2u);
  EXPECT_EQ(a[0].tick, 0);
  EXPECT_EQ(c[1].tick, 1);
  // A loan may outlive its Reader object: the reader entity lives until it is returned.
  r.reset();
  EXPECT_EQ(b[2].tick, 2);
}

// ---------------------------------------------------------------------------------
TEST(DdsWaitSet, WakesOnDataOnGuardAndTimesOut) {
  constexpr int kDomain = 223;
  Participant p(kDomain, loopback_config(kDomain));
  TickTopic topic(p);
  TickWriter w(p, topic, Qos::lockstep());
  TickReader r(p, topic, Qos::lockstep());
  ASSERT_EQ(r.wait_for_writers(1, 3s), 1);
  ReadCondition data(r);
  GuardCondition stop(p);
  WaitSet ws(p);
  ws.attach(data, 1);
  ws.attach(stop, 2);
  std::array<AttachToken, 4> fired{};

  auto t0 = std::chrono::steady_clock::now();
  EXPECT_EQ(ws.wait(fired, 30ms), 0);
  EXPECT_GE(std::chrono::steady_clock::now() - t0, 25ms);

  std::thread writer([&] {
    std::this_thread::sleep_for(20ms);
    w.write(TickSample{5, 0.1, monotonic_ns(), false});
  });
  t0 = std::chrono::steady_clock::now();
  ASSERT_EQ(ws.wait(fired, 2s), 1);
  EXPECT_EQ(fired[0], 1);
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 1s);
  writer.join();
  TickSample t;
  SampleInfo info;
  ASSERT_EQ(r.take_one(t, info), 1);
  EXPECT_EQ(t.tick, 5);
  EXPECT_EQ(ws.wait(fired, 10ms), 0);  // taken: the read condition no longer triggers

  // Ctrl-C path: another thread (a sigwait thread) triggers the guard.
  std::thread waker([&] {
    std::this_thread::sleep_for(20ms);
    stop.trigger();
  });
  t0 = std::chrono::steady_clock::now();
  ASSERT_EQ(ws.wait(fired, 2s), 1);
  EXPECT_EQ(fired[0], 2);
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 1s);
  waker.join();
  EXPECT_TRUE(stop.triggered());
  stop.reset();
  EXPECT_FALSE(stop.triggered());
  ws.detach(stop);
  stop.trigger();
  EXPECT_EQ(ws.wait(fired, 10ms), 0);
}

// ---------------------------------------------------------------------------------
TEST(DdsLifetime, ChildrenOutliveTheirParentObjectsWithoutDoubleDelete) {
  constexpr int kDomain = 224;
  EntityHandle participant_handle = 0;
  std::unique_ptr<StateWriter> w;
  std::unique_ptr<StateReader> r;
  {
    Participant p(kDomain, loopback_config(kDomain));
    participant_handle = p.handle();
    StateTopic topic(p);
    Publisher pub(p, {robot_partition(1)});
    Subscriber sub(p, {robot_partition(1)});
    w = std::make_unique<StateWriter>(pub, topic, Qos::lockstep());
    r = std::make_unique<StateReader>(sub, topic, Qos::lockstep());
  }  // participant, topic, publisher, subscriber objects gone; entities alive
  EXPECT_EQ(dds_get_parent(w->handle()) > 0, true);
  ASSERT_EQ(r->wait_for_writers(1, 3s), 1);
  StateSample s;
  s.robot_id = 1;
  s.tick = 3;
  ASSERT_EQ(w->write(s), kRetOk);
  StateSample got;
  ASSERT_TRUE(take_within(*r, got));
  EXPECT_EQ(got.tick, 3);

  // Moves leave an empty owner that deletes nothing.
  StateWriter moved = std::move(*w);
  EXPECT_EQ(w->handle(), 0);
  EXPECT_FALSE(static_cast<bool>(*w));
  EXPECT_EQ(moved.write(s), kRetOk);
  w.reset();
  r.reset();
  EXPECT_GT(dds_get_parent(moved.handle()), 0);
  { StateWriter gone = std::move(moved); }
  // The last child went: the participant (and its domain) are deleted, exactly once.
  EXPECT_LT(dds_get_parent(participant_handle), 0);
  // And the domain id can be created again.
  Participant again(kDomain, loopback_config(kDomain));
  EXPECT_GT(again.handle(), 0);
}

TEST(DdsLifetime, IgnoresCycloneddsUriEnvironment) {
  constexpr int kDomain = 227;
  // If the layer ever fell back to Cyclone's environment config, this would break it.
  setenv("CYCLONEDDS_URI", "<CycloneDDS><Domain><General><NoSuchOption/>", 1);
  Participant p(kDomain, loopback_config(kDomain));
  TickTopic topic(p);
  TickWriter w(p, topic, Qos::lockstep());
  TickReader r(p, topic, Qos::lockstep());
  ASSERT_EQ(r.wait_for_writers(1, 3s), 1);
  ASSERT_EQ(w.write(TickSample{1, 0.0, 0, false}), kRetOk);
  TickSample t;
  EXPECT_TRUE(take_within(r, t));
  unsetenv("CYCLONEDDS_URI");
}

// ---------------------------------------------------------------------------------
TEST(DdsStatus, MatchedDeadlineAndLiveliness) {
  constexpr int kDomain = 225;
  Participant p(kDomain, loopback_config(kDomain));
  StateTopic topic(p);
  const Qos wq = Qos::realtime(10ms).liveliness(Liveliness::kAutomatic, 200ms);  // deadline 20 ms
  const Qos rq = Qos::realtime(25ms).liveliness(Liveliness::kAutomatic, 500ms);  // deadline 50 ms
  StateReader r(p, topic, rq);
  auto w = std::make_unique<StateWriter>(p, topic, wq);
  ASSERT_EQ(r.wait_for_writers(1, 3s), 1);
  EXPECT_EQ(w->wait_for_readers(1, 3s), 1);
  EXPECT_EQ(r.subscription_matched().current_count, 1u);
  EXPECT_EQ(w->matched_subscriptions().size(), 1u);
  StateSample s;
  s.robot_id = 4;
  ASSERT_EQ(w->write(s), kRetOk);
  EXPECT_TRUE(eventually([&] { return r.liveliness_changed().alive_count == 1; }));
  // No more writes: the 50 ms requested deadline is missed within a few periods.
  EXPECT_TRUE(eventually([&] { return r.requested_deadline_missed().total_count >= 1; }, 2s));
  EXPECT_TRUE(eventually([&] { return w->offered_deadline_missed().total_count >= 1; }, 2s));
  w.reset();  // the writer goes: matched and alive counts drop
  EXPECT_TRUE(eventually([&] { return r.subscription_matched().current_count == 0; }, 2s));
  EXPECT_TRUE(eventually([&] { return r.liveliness_changed().alive_count == 0; }, 2s));
}

// The agents' realtime state QoS: liveliness MANUAL_BY_TOPIC with a lease of 10 control
// periods, asserted by every write. (AUTOMATIC with that lease made every participant
// send a reliable ParticipantMessageData to every other participant every 48 ms: N^2
// datagrams, 2/3 of a 50-agent run's traffic.) Alive while written, not alive within
// a few leases of silence though the writer still exists, alive again on the next write.
TEST(DdsStatus, RealtimeStateLivelinessFollowsTheWrites) {
  constexpr int kDomain = 229;
  Participant p(kDomain, loopback_config(kDomain));
  StateTopic topic(p);
  const Qos q = daemon::state_qos(runtime::Mode::kRealtime, 20ms);  // lease 200 ms
  StateReader r(p, topic, q);
  StateWriter w(p, topic, q);
  ASSERT_EQ(r.wait_for_writers(1, 3s), 1);
  StateSample s;
  s.robot_id = 4;
  const auto write_for = [&](std::chrono::milliseconds d) {
    const auto end = std::chrono::steady_clock::now() + d;
    while (std::chrono::steady_clock::now() < end) {
      ASSERT_EQ(w.write(s), kRetOk);
      std::this_thread::sleep_for(10ms);
    }
  };
  write_for(100ms);
  EXPECT_EQ(r.liveliness_changed().alive_count, 1u);
  write_for(300ms);  // 30 writes spanning 5 leases: never lost meanwhile
  EXPECT_EQ(r.liveliness_changed().alive_count, 1u);
  EXPECT_EQ(r.liveliness_changed().not_alive_count, 0u);
  // Silence with the writer still there: lost (automatic liveliness would stay alive).
  EXPECT_TRUE(eventually([&] { return r.liveliness_changed().not_alive_count == 1; }, 2s));
  EXPECT_EQ(r.liveliness_changed().alive_count, 0u);
  write_for(50ms);
  EXPECT_TRUE(eventually([&] { return r.liveliness_changed().alive_count == 1; }, 2s));
}

}  // namespace
}  // namespace cefc::dds
