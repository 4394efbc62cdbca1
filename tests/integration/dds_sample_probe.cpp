// dds_sample_probe: one RobotState publisher or subscriber, for measuring DDS sample
// latency and loss through cefc-netem (tests/integration/netem_dds_sample_test.cpp).
//
//   dds_sample_probe pub --domain D --config XML --count N --hz R [--match-timeout S]
//   dds_sample_probe sub --domain D --config XML --count N --timeout S --out FILE
//
// pub: StateSample robot_id 1 in partition robot/1, best-effort keep-last 1
// (Qos::realtime(1/R)); waits (up to --match-timeout, default 30 s) for one matched
// reader, then writes ticks 0..N-1 at R Hz, tick = sequence number, stamp_ns =
// dds::monotonic_ns() right before the write. Exit 0, or 3 when no reader matched.
// sub: a best-effort keep-last-64 reader in robot/1 (deep enough that no sample is
// overwritten before it is taken: a miss is a network loss); writes "tick latency_ns"
// per sample (latency = monotonic_ns() at take - stamp_ns: both namespaces of a host
// share CLOCK_MONOTONIC) and exits when tick N-1 arrived, after 2 s without a sample
// once one arrived, or at --timeout. Exit 0 if any sample arrived, else 3.
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "idl/adapter.hpp"
#include "runtime/files.hpp"
#include "runtime/options.hpp"
#include "runtime/time_grid.hpp"

namespace {

using namespace cefc;

struct Args {
  std::string role;
  int domain = -1;
  std::string config;
  long count = 0;
  double hz = 50.0;
  double timeout_s = 30.0;
  double match_timeout_s = 30.0;
  std::string out;
};

Args parse(int argc, char** argv) {
  if (argc < 2) throw std::invalid_argument("usage: dds_sample_probe pub|sub --domain D --config XML ...");
  Args a;
  a.role = argv[1];
  if (a.role != "pub" && a.role != "sub") throw std::invalid_argument("role must be pub or sub");
  for (int k = 2; k < argc; ++k) {
    const std::string opt = argv[k];
    if (k + 1 >= argc) throw std::invalid_argument(opt + " needs a value");
    const std::string v = argv[++k];
    if (opt == "--domain") a.domain = std::stoi(v);
    else if (opt == "--config") a.config = v;
    else if (opt == "--count") a.count = std::stol(v);
    else if (opt == "--hz") a.hz = std::stod(v);
    else if (opt == "--timeout") a.timeout_s = std::stod(v);
    else if (opt == "--match-timeout") a.match_timeout_s = std::stod(v);
    else if (opt == "--out") a.out = v;
    else throw std::invalid_argument("unknown option " + opt);
  }
  if (a.domain < 0 || a.config.empty() || a.count <= 0 || !(a.hz > 0))
    throw std::invalid_argument("--domain, --config, --count > 0 and --hz > 0 are required");
  if (a.role == "sub" && a.out.empty()) throw std::invalid_argument("sub needs --out");
  return a;
}

std::chrono::nanoseconds seconds(double s) {
  return std::chrono::nanoseconds(static_cast<std::int64_t>(s * 1e9));
}

int run_pub(const Args& a) {
  const auto period = runtime::period_from_hz(a.hz);
  dds::Participant p(a.domain, runtime::read_text_file(a.config, "--config"));
  idl::StateTopic topic(p);
  dds::Publisher pub(p, {idl::robot_partition(1)});
  idl::StateWriter w(pub, topic, dds::Qos::realtime(period));
  if (w.wait_for_readers(1, seconds(a.match_timeout_s)) < 1) {
    std::fprintf(stderr, "dds_sample_probe pub: no reader matched\n");
    return 3;
  }
  std::fprintf(stderr, "dds_sample_probe pub: reader matched, writing %ld samples\n", a.count);
  agent::StateSample s;
  s.robot_id = 1;
  const auto t0 = std::chrono::steady_clock::now();
  long failed = 0;
  for (long k = 0; k < a.count; ++k) {
    std::this_thread::sleep_until(t0 + k * period);
    s.tick = k;
    s.stamp_ns = dds::monotonic_ns();
    if (w.write(s) != dds::kRetOk) ++failed;
  }
  // Let the last datagrams leave before the participant goes.
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  std::fprintf(stderr, "dds_sample_probe pub: done, %ld writes failed\n", failed);
  return failed == 0 ? 0 : 1;
}

int run_sub(const Args& a) {
  dds::Participant p(a.domain, runtime::read_text_file(a.config, "--config"));
  idl::StateTopic topic(p);
  dds::Subscriber sub(p, {idl::robot_partition(1)});
  idl::StateReader r(sub, topic, dds::Qos().best_effort().keep_last(64));
  dds::ReadCondition data(r);
  dds::WaitSet ws(p);
  ws.attach(data, 1);
  std::vector<std::pair<std::int64_t, std::int64_t>> got;  // tick, latency [ns]
  const std::int64_t end = dds::monotonic_ns() + seconds(a.timeout_s).count();
  std::int64_t last_rx = 0;
  bool done = false;
  std::vector<agent::StateSample> buf(dds::kMaxBatch);
  std::vector<dds::SampleInfo> infos(dds::kMaxBatch);
  while (!done) {
    const std::int64_t now = dds::monotonic_ns();
    if (now >= end || (last_rx != 0 && now - last_rx > 2'000'000'000)) break;
    if (ws.wait(std::chrono::milliseconds(100)) <= 0) continue;
    const dds::ReturnCode n = r.take(buf, infos);
    const std::int64_t rx = dds::monotonic_ns();
    for (dds::ReturnCode j = 0; j < n; ++j) {
      const auto& info = infos[static_cast<std::size_t>(j)];
      const auto& s = buf[static_cast<std::size_t>(j)];
      if (!info.valid_data || s.robot_id != 1) continue;
      got.emplace_back(s.tick, rx - s.stamp_ns);
      last_rx = rx;
      if (s.tick >= a.count - 1) done = true;
    }
  }
  std::string text;
  for (const auto& [tick, lat] : got) text += std::to_string(tick) + " " + std::to_string(lat) + "\n";
  runtime::write_file_atomic(a.out, text);
  std::fprintf(stderr, "dds_sample_probe sub: %zu samples\n", got.size());
  return got.empty() ? 3 : 0;
}

}  // namespace

int main(int argc, char** argv) {
  return cefc::runtime::run_guarded("dds_sample_probe", [&] {
    const Args a = parse(argc, argv);
    return a.role == "pub" ? run_pub(a) : run_sub(a);
  });
}
