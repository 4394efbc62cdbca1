#include "io/run_events.hpp"

#include <cmath>
#include <set>

namespace cefc::io {

EventClass classify_event(std::string_view kind) {
  for (const std::string_view word : {"foreign", "implausible", "rejected"}) {
    if (kind.find(word) != std::string_view::npos) return EventClass::kAttack;
  }
  return EventClass::kFault;
}

void add_numeric_counters(const nlohmann::json& obj, EventCounts& counts) {
  if (!obj.is_object()) return;
  for (const auto& [k, v] : obj.items()) {
    if (v.is_number_integer() || v.is_number_unsigned()) {
      counts[k] += v.get<std::int64_t>();
    } else if (v.is_number_float() && std::isfinite(v.get<double>())) {
      counts[k] += static_cast<std::int64_t>(v.get<double>());
    }
  }
}

nlohmann::json events_json(const std::map<std::string, EventCounts>& processes) {
  using json = nlohmann::json;
  EventCounts by_kind;
  json procs = json::object();
  for (const auto& [name, counts] : processes) {
    json p = json::object();
    for (const auto& [k, c] : counts) {
      p[k] = c;
      by_kind[k] += c;
    }
    procs[name] = std::move(p);
  }
  std::set<std::string> attack_kinds, fault_kinds;
  std::int64_t attack = 0, fault = 0;
  json kinds = json::object();
  for (const auto& [k, c] : by_kind) {
    const bool is_attack = classify_event(k) == EventClass::kAttack;
    (is_attack ? attack_kinds : fault_kinds).insert(k);
    (is_attack ? attack : fault) += c;
    kinds[k] = c;
  }
  json j;
  j["attack_kinds"] = attack_kinds;
  j["fault_kinds"] = fault_kinds;
  j["processes"] = std::move(procs);
  j["totals"] = {{"attack", attack}, {"fault", fault}, {"by_kind", std::move(kinds)}};
  return j;
}

std::int64_t attack_events(const nlohmann::json& events) {
  if (!events.is_object() || !events.contains("totals")) return 0;
  const auto& t = events["totals"];
  return t.is_object() && t.contains("attack") && t["attack"].is_number() ? t["attack"].get<std::int64_t>() : 0;
}

}  // namespace cefc::io
