// security_probe: one participant for the DDS Security tests
// (tests/integration/security_test.cpp), on the config it is given.
//
//   security_probe endpoint --domain D --config XML --kind writer|reader
//                           --topic state|pose|cmd|tick --partition P
//     Creates the participant and one endpoint; prints "participant: <error>",
//     "endpoint: ok" or "endpoint: <error>" and exits 0 (ok), 3 (the endpoint refused:
//     the error names DDS_RETCODE_NOT_ALLOWED_BY_SECURITY or another code) or 4 (the
//     participant refused).
//   security_probe hostile --domain D --config XML --robots N --seconds S [--listen-only]
//     A participant without (or with any) identity: readers of every topic in robot/0..N
//     and the default partition and, unless --listen-only, writers of forged samples
//     (states, poses, commands for every robot and stop ticks) every 5 ms. Runs S seconds
//     or until SIGTERM/SIGINT, then prints one JSON line {"received", "written",
//     "matched_readers", "matched_writers"} and exits 0. Only what comes from other
//     participants counts: forged samples carry stamp_ns = kForgedStamp and are not
//     counted as received; matches are counted on matched_publications/subscriptions
//     whose GUID prefix is not the probe's own (largest number seen over the run).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <span>
#include <string>
#include <thread>
#include <type_traits>
#include <optional>
#include <vector>

#include "idl/adapter.hpp"
#include "runtime/files.hpp"
#include "runtime/stop_signal.hpp"

namespace {

using namespace cefc;
using Clock = std::chrono::steady_clock;
constexpr std::int64_t kForgedStamp = -4242;

// Matched endpoints of `e` (a reader: its writers; a writer: its readers) whose GUID
// prefix (12 bytes: the participant) is not `own`'s.
template <class Endpoint>
std::uint32_t foreign_matches(const Endpoint& e, const dds::Guid& own) {
  std::uint32_t count = 0;
  auto count_foreign = [&](const std::optional<dds::PublicationInfo>& d) {
    if (d && std::memcmp(d->participant_guid.data(), own.data(), 12) != 0) ++count;
  };
  if constexpr (std::is_base_of_v<dds::ReaderBase, Endpoint>) {
    for (const auto ih : e.matched_publications()) count_foreign(e.matched_publication(ih));
  } else {
    for (const auto ih : e.matched_subscriptions()) count_foreign(e.matched_subscription(ih));
  }
  return count;
}

struct Args {
  std::string mode, config, kind, topic, partition;
  int domain = -1, robots = 1;
  double seconds = 10;
  bool listen_only = false;
};

Args parse(int argc, char** argv) {
  Args a;
  if (argc < 2) throw std::invalid_argument("usage: security_probe endpoint|hostile ...");
  a.mode = argv[1];
  for (int i = 2; i < argc; ++i) {
    const std::string f = argv[i];
    if (f == "--listen-only") {
      a.listen_only = true;
      continue;
    }
    if (i + 1 >= argc) throw std::invalid_argument(f + ": missing value");
    const std::string v = argv[++i];
    if (f == "--domain") a.domain = std::stoi(v);
    else if (f == "--config") a.config = v;
    else if (f == "--kind") a.kind = v;
    else if (f == "--topic") a.topic = v;
    else if (f == "--partition") a.partition = v;
    else if (f == "--robots") a.robots = std::stoi(v);
    else if (f == "--seconds") a.seconds = std::stod(v);
    else throw std::invalid_argument("unknown flag " + f);
  }
  return a;
}

template <class T>
void make_endpoint(const dds::Participant& p, const Args& a) {
  dds::Topic<T> topic(p);
  const std::vector<std::string> parts{a.partition};
  if (a.kind == "writer") {
    dds::Publisher pub(p, parts);
    idl::SampleWriter<T> w(pub, topic, dds::Qos::lockstep());
  } else {
    dds::Subscriber sub(p, parts);
    idl::SampleReader<T> r(sub, topic, dds::Qos::lockstep());
  }
}

int endpoint(const Args& a, const std::string& xml) {
  std::unique_ptr<dds::Participant> p;
  try {
    p = std::make_unique<dds::Participant>(a.domain, xml);
  } catch (const std::exception& e) {
    std::printf("participant: %s\n", e.what());
    return 4;
  }
  try {
    if (a.topic == "state") make_endpoint<agent::StateSample>(*p, a);
    else if (a.topic == "pose") make_endpoint<agent::PoseSample>(*p, a);
    else if (a.topic == "cmd") make_endpoint<agent::CommandSample>(*p, a);
    else if (a.topic == "tick") make_endpoint<agent::TickSample>(*p, a);
    else throw std::invalid_argument("--topic " + a.topic);
  } catch (const std::runtime_error& e) {
    std::printf("endpoint: %s\n", e.what());
    return 3;
  }
  std::printf("endpoint: ok\n");
  return 0;
}

int hostile(const Args& a, const std::string& xml) {
  runtime::install_stop_handlers();
  dds::Participant p(a.domain, xml);
  const dds::Guid own = p.guid();
  idl::Topics t(p);
  std::vector<dds::Publisher> pubs;
  std::vector<dds::Subscriber> subs;
  std::vector<idl::StateReader> state_r;
  std::vector<idl::PoseReader> pose_r;
  std::vector<idl::CommandReader> cmd_r;
  std::vector<idl::StateWriter> state_w;
  std::vector<idl::PoseWriter> pose_w;
  std::vector<idl::CommandWriter> cmd_w;
  pubs.reserve(static_cast<size_t>(a.robots) + 1);
  subs.reserve(static_cast<size_t>(a.robots) + 1);
  for (int r = 0; r <= a.robots; ++r) {
    subs.emplace_back(p, std::vector<std::string>{idl::robot_partition(r)});
    state_r.emplace_back(subs.back(), t.state, dds::Qos::lockstep());
    pose_r.emplace_back(subs.back(), t.pose, dds::Qos::lockstep());
    cmd_r.emplace_back(subs.back(), t.cmd, dds::Qos::lockstep());
    if (!a.listen_only) {
      pubs.emplace_back(p, std::vector<std::string>{idl::robot_partition(r)});
      state_w.emplace_back(pubs.back(), t.state, dds::Qos::lockstep());
      pose_w.emplace_back(pubs.back(), t.pose, dds::Qos::lockstep());
      cmd_w.emplace_back(pubs.back(), t.cmd, dds::Qos::lockstep());
    }
  }
  idl::TickReader tick_r(p, t.tick, dds::Qos::lockstep());
  std::unique_ptr<idl::TickWriter> tick_w;
  if (!a.listen_only) tick_w = std::make_unique<idl::TickWriter>(p, t.tick, dds::Qos::lockstep());

  long received = 0, written = 0;
  std::uint32_t matched_r = 0, matched_w = 0;
  auto drain = [&received](const auto& readers) {
    for (const auto& r : readers) {
      r.take_each([&](const auto& s, const dds::SampleInfo& info) {
        received += info.valid_data && s.stamp_ns != kForgedStamp ? 1 : 0;
      });
    }
  };
  const auto end = Clock::now() + std::chrono::duration<double>(a.seconds);
  std::int64_t k = 0;
  while (Clock::now() < end && !runtime::stop_requested()) {
    drain(state_r);
    drain(pose_r);
    drain(cmd_r);
    drain(std::span(&tick_r, 1));
    std::uint32_t mr = foreign_matches(tick_r, own), mw = 0;
    for (const auto& r : state_r) mr += foreign_matches(r, own);
    for (const auto& r : cmd_r) mr += foreign_matches(r, own);
    for (const auto& r : pose_r) mr += foreign_matches(r, own);
    if (!a.listen_only) {
      for (int r = 0; r <= a.robots; ++r) {
        const auto i = static_cast<size_t>(r);
        agent::StateSample s;
        s.robot_id = r;
        s.tick = k;
        s.stamp_ns = kForgedStamp;
        s.pose.x = 100.0;  // far from any formation
        agent::PoseSample ps;
        ps.robot_id = r;
        ps.tick = k;
        ps.stamp_ns = kForgedStamp;
        ps.pose.x = -100.0;
        agent::CommandSample c;
        c.robot_id = r;
        c.tick = k;
        c.stamp_ns = kForgedStamp;
        c.v_world = core::Vec2(5.0, 5.0);
        written += (state_w[i].write(s) == dds::kRetOk) + (pose_w[i].write(ps) == dds::kRetOk) +
                   (cmd_w[i].write(c) == dds::kRetOk);
        mw += foreign_matches(state_w[i], own) + foreign_matches(pose_w[i], own) +
              foreign_matches(cmd_w[i], own);
      }
      agent::TickSample stop;
      stop.tick = k;
      stop.stamp_ns = kForgedStamp;
      stop.stop = true;
      written += tick_w->write(stop) == dds::kRetOk;
      mw += foreign_matches(*tick_w, own);
    }
    matched_r = std::max(matched_r, mr);
    matched_w = std::max(matched_w, mw);
    ++k;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  std::printf("{\"received\": %ld, \"written\": %ld, \"matched_readers\": %u, \"matched_writers\": %u}\n",
              received, written, matched_r, matched_w);
  std::fflush(stdout);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const Args a = parse(argc, argv);
    const std::string xml = runtime::read_text_file(a.config, "--config");
    if (a.mode == "endpoint") return endpoint(a, xml);
    if (a.mode == "hostile") return hostile(a, xml);
    throw std::invalid_argument("mode " + a.mode + " (allowed: endpoint, hostile)");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "security_probe: %s\n", e.what());
    return 2;
  }
}
