#include "plant/plant.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "plant/node.hpp"

namespace cefc::plant {

std::vector<int> parse_robot_list(const std::string& list, int n) {
  std::vector<int> out;
  if (list == "all") {
    for (int i = 0; i <= n; ++i) out.push_back(i);
    return out;
  }
  std::stringstream ss(list);
  std::string item;
  while (std::getline(ss, item, ',')) {
    std::size_t pos = 0;
    int r = -1;
    try {
      r = std::stoi(item, &pos);
    } catch (const std::exception&) {
      pos = 0;
    }
    if (pos != item.size() || item.empty() || r < 0 || r > n) {
      throw std::invalid_argument("--robots = \"" + list + "\": item \"" + item +
                                  "\" (expected all or robot indexes in [0, " + std::to_string(n) +
                                  "], comma-separated)");
    }
    out.push_back(r);
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  if (out.empty()) throw std::invalid_argument("--robots = \"" + list + "\" (no robot given)");
  return out;
}

void PlantOptions::validate(const core::Scenario& sc) const {
  validate_common();
  for (int r : robots) {
    if (r < 0 || r > sc.n()) throw std::invalid_argument("--robots: robot " + std::to_string(r) + " out of range");
  }
  if (command_timeout_ms <= 0) {
    throw std::invalid_argument("--command-timeout-ms = " + std::to_string(command_timeout_ms) + " (must be > 0)");
  }
  if (!(watchdog_periods > 0.0) || !std::isfinite(watchdog_periods)) {
    throw std::invalid_argument("--watchdog-periods = " + std::to_string(watchdog_periods) +
                                " (must be a finite number > 0)");
  }
  if (start_timeout_ms <= 0) {
    throw std::invalid_argument("--start-timeout-ms = " + std::to_string(start_timeout_ms) + " (must be > 0)");
  }
}

int run_plant(const core::Scenario& sc, const PlantOptions& opt) {
  opt.validate(sc);
  sc.validate();
  PlantOptions o = opt;
  o.config_xml = o.config_or_default(sc.n());
  detail::Plant plant(sc, o);
  return plant.run();
}

}  // namespace cefc::plant
