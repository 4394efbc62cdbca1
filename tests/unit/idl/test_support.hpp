// Helpers shared by the idl tests: the loopback config and bounded polling.
#pragma once

#include <bit>
#include <chrono>
#include <cstdint>
#include <string>
#include <thread>

#include "dds/config.hpp"

namespace cefc::dds::test {

/// The generated config pinned to loopback, unicast, for a test's own domain.
inline std::string loopback_config(int domain_id, int participants = 4) {
  ConfigOptions o;
  o.domain_id = domain_id;
  o.participants = participants;
  return make_config_xml(o);
}

/// Polls pred every millisecond until it holds or timeout passes; returns pred().
template <class Pred>
bool eventually(Pred pred, std::chrono::milliseconds timeout = std::chrono::seconds(4)) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (!pred()) {
    if (std::chrono::steady_clock::now() >= end) return pred();
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return true;
}

inline std::uint64_t bits(double x) { return std::bit_cast<std::uint64_t>(x); }

}  // namespace cefc::dds::test
