#include "io/run_events.hpp"

#include <cmath>
#include <set>

namespace cefc::io {

// The table is indexed by kind: each entry must sit at its own EventKind's place.
static_assert([] {
  for (std::size_t i = 0; i < kEventKinds.size(); ++i) {
    if (static_cast<std::size_t>(kEventKinds[i].kind) != i) return false;
  }
  return kEventKinds.back().kind == EventKind::kAgentRestarts;
}(), "kEventKinds must list every EventKind once, in order");

std::optional<EventKind> find_event(std::string_view name) {
  for (const EventKindInfo& e : kEventKinds) {
    if (e.name == name) return e.kind;
  }
  return std::nullopt;
}

EventClass classify_event(std::string_view name) {
  const auto k = find_event(name);
  return k ? event_class(*k) : EventClass::kAttack;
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
  std::set<std::string> attack_kinds, fault_kinds, unknown_kinds;
  std::int64_t attack = 0, fault = 0;
  json kinds = json::object();
  for (const auto& [k, c] : by_kind) {
    if (!find_event(k)) unknown_kinds.insert(k);
    const bool is_attack = classify_event(k) == EventClass::kAttack;
    (is_attack ? attack_kinds : fault_kinds).insert(k);
    (is_attack ? attack : fault) += c;
    kinds[k] = c;
  }
  json j;
  j["attack_kinds"] = attack_kinds;
  j["fault_kinds"] = fault_kinds;
  j["unknown_kinds"] = unknown_kinds;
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
