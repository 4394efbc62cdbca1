#include "io/network_summary.hpp"

namespace cefc::io {

using json = nlohmann::json;

json network_summary(const core::Scenario& sc,
                     const std::map<std::string, netem::LinkCounters>& counters) {
  json windows = json::array();
  for (const auto& w : sc.network.windows) {
    windows.push_back({{"from", w.from},
                       {"to", w.to},
                       {"links", w.links.empty() ? json("all") : json(w.links)},
                       {"spec", w.spec}});
  }
  json links = json::object();
  for (const auto& [key, c] : counters) {
    links[key] = {{"sent", c.sent},           {"delivered", c.delivered},
                  {"dropped", c.dropped},     {"duplicated", c.duplicated},
                  {"reordered", c.reordered}, {"delayed", c.delayed}};
  }
  return {{"default", sc.network.default_spec},
          {"links", sc.network.links},
          {"windows", windows},
          {"seed", sc.seed},
          {"fallback_silent_after", sc.fallback.silent_after},
          {"fallback_predict_horizon", sc.fallback.predict_horizon},
          {"fallback_alive_lease", sc.fallback.alive_lease},
          {"fallback_predict", core::to_string(sc.fallback.predict)},
          {"counters", links}};
}

}  // namespace cefc::io
