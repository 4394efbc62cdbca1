// The other process of the loopback tests in dds_test.cpp. Runs on the same generated
// config as the test, so matching it proves discovery works over 127.0.0.1 unicast.
//   idl_dds_peer partitions D : writers of RobotState in robot/1, robot/3 and robot/5
//                               (transient-local, one sample each with robot_id = the
//                               partition's index), until a Tick with stop arrives
//   idl_dds_peer pong D       : echoes every TickSample on cefc_test_ping to cefc_test_pong
//                               until one with stop arrives
// Exits 0 on stop, 3 when 10 s pass without it, 2 on bad usage or a DDS error.
#include <array>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <vector>

#include "idl/adapter.hpp"
#include "dds/config.hpp"
#include "dds/dds.hpp"

using namespace cefc::dds;
using namespace cefc::idl;
using cefc::agent::StateSample;
using cefc::agent::TickSample;

namespace {

constexpr auto kLifetime = std::chrono::seconds(10);

int run_partitions(const Participant& p) {
  StateTopic topic(p);
  const Qos qos = Qos::lockstep().durability(Durability::kTransientLocal);
  std::vector<Publisher> pubs;
  std::vector<StateWriter> writers;
  for (int i : {1, 3, 5}) {
    pubs.emplace_back(p, std::vector<std::string>{robot_partition(i)});
    writers.emplace_back(pubs.back(), topic, qos);
    StateSample s;
    s.robot_id = i;
    s.tick = 10 * i;
    if (writers.back().write(s) != kRetOk) return 2;
  }
  TickTopic ticks(p);
  TickReader stop_reader(p, ticks, Qos::lockstep());
  ReadCondition data(stop_reader);
  WaitSet ws(p);
  ws.attach(data, 1);
  const auto end = std::chrono::steady_clock::now() + kLifetime;
  while (std::chrono::steady_clock::now() < end) {
    ws.wait(std::chrono::milliseconds(100));
    TickSample t;
    SampleInfo info;
    while (stop_reader.take_one(t, info) == 1) {
      if (info.valid_data && t.stop) return 0;
    }
  }
  return 3;
}

int run_pong(const Participant& p) {
  TickTopic ping(p, {}, "cefc_test_ping");
  TickTopic pong(p, {}, "cefc_test_pong");
  TickReader reader(p, ping, Qos::lockstep());
  TickWriter writer(p, pong, Qos::lockstep());
  ReadCondition data(reader);
  WaitSet ws(p);
  ws.attach(data, 1);
  const auto end = std::chrono::steady_clock::now() + kLifetime;
  while (std::chrono::steady_clock::now() < end) {
    ws.wait(std::chrono::milliseconds(100));
    std::array<TickSample, kMaxBatch> buf;
    std::array<SampleInfo, kMaxBatch> infos;
    const ReturnCode n = reader.take(buf, infos);
    for (ReturnCode j = 0; j < n; ++j) {
      const auto k = static_cast<std::size_t>(j);
      if (!infos[k].valid_data) continue;
      if (buf[k].stop) return 0;
      writer.write(buf[k]);
    }
  }
  return 3;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: idl_dds_peer partitions|pong DOMAIN\n");
    return 2;
  }
  try {
    const std::string mode = argv[1];
    const int domain = std::atoi(argv[2]);
    ConfigOptions o;
    o.domain_id = domain;
    o.participants = 4;
    const Participant p(domain, make_config_xml(o));
    if (mode == "partitions") return run_partitions(p);
    if (mode == "pong") return run_pong(p);
    std::fprintf(stderr, "idl_dds_peer: unknown mode %s\n", mode.c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "idl_dds_peer: %s\n", e.what());
  }
  return 2;
}
