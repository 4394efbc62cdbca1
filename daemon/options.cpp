#include "daemon/options.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "dds/config.hpp"

namespace cefc::daemon {

void CommonOptions::validate_common() const {
  if (domain < 0 || domain > dds::kMaxDomainId) {
    throw std::invalid_argument("--domain = " + std::to_string(domain) + " (must be in [0, " +
                                std::to_string(dds::kMaxDomainId) + "])");
  }
  if (!(plant_hz > 0.0) || !std::isfinite(plant_hz) || plant_hz > 100000.0) {
    throw std::invalid_argument("--plant-hz = " + std::to_string(plant_hz) + " (must be in (0, 100000])");
  }
  if (!(control_hz > 0.0) || control_hz > plant_hz) {
    throw std::invalid_argument("--control-hz = " + std::to_string(control_hz) + " (must be in (0, plant-hz])");
  }
  if (out_dir.empty()) throw std::invalid_argument("--out = \"\" (a directory is required)");
}

std::string CommonOptions::config_or_default(int n) const {
  return config_xml.empty() ? default_config_xml(domain, n) : config_xml;
}

std::string default_config_xml(int domain, int n) {
  dds::ConfigOptions c;
  c.domain_id = domain;
  c.participants = std::min(n + 2, dds::kMaxParticipantIndex);
  return dds::make_config_xml(c);
}

dds::Qos state_qos(runtime::Mode mode, std::chrono::nanoseconds control_period) {
  if (mode == runtime::Mode::kLockstep) return dds::Qos::lockstep();
  dds::Qos q = dds::Qos::realtime(control_period);
  q.liveliness(dds::Liveliness::kManualByTopic, kStateLeasePeriods * control_period);
  return q;
}

dds::Qos stream_qos(runtime::Mode mode) {
  if (mode == runtime::Mode::kLockstep) return dds::Qos::lockstep();
  return dds::Qos().best_effort().keep_last(1);
}

dds::Qos bounded(dds::Qos qos, int instances, std::int32_t depth) {
  qos.resource_limits(instances, depth);
  return qos;
}

}  // namespace cefc::daemon
