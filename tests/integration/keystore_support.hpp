// Keystores and enclave configs for the secure tests (security_test.cpp, trust_test.cpp):
// `cefc keys all` for 3 robots, and an enclave's Cyclone config from cefc-dds-config
// --keystore. Each throws std::runtime_error with the tool's log when the tool fails.
// Needs CEFC_IT_DDS_CONFIG (the test RUNS cefc-dds-config).
#pragma once

#include <chrono>
#include <filesystem>
#include <stdexcept>
#include <string>

#include "run_test_support.hpp"

namespace cefc::it {

// A keystore of 3 robots (plant, supervisor, robot_1..robot_3) in DIR/keystore.
inline fs::path make_keystore(runtime::ProcessSupervisor& sup, const fs::path& dir) {
  const fs::path ks = dir / "keystore";
  const auto ex = run_to_end(sup, "keys", {kCefc, "keys", "all", ks.string(), "3"}, dir / "keys.log",
                             std::chrono::milliseconds(30000));
  if (!ex.ok()) throw std::runtime_error("cefc keys: " + file_text(dir / "keys.log"));
  return ks;
}

// Enclave `enclave`'s Cyclone config for `domain` and up to `participants` on the host, in
// DIR/<enclave>.xml.
inline fs::path enclave_config(runtime::ProcessSupervisor& sup, const fs::path& dir, const fs::path& ks,
                               const std::string& enclave, int domain, int participants = 8) {
  const fs::path xml = dir / (enclave + ".xml");
  const auto ex = run_to_end(sup, "config", {CEFC_IT_DDS_CONFIG, "--domain", std::to_string(domain), "--participants",
                                             std::to_string(participants), "--keystore", ks.string(), "--enclave", enclave, "--output",
                                             xml.string()},
                             dir / "config.log", std::chrono::milliseconds(10000));
  if (!ex.ok()) throw std::runtime_error("cefc-dds-config: " + file_text(dir / "config.log"));
  return xml;
}

}  // namespace cefc::it
